"""Uniform random search in numpy: the smallest Python optimizer (docs/plugins.md)."""
import numpy as np


class RandomSearch:
    """The best of uniform random points in [0, 1]^d, `batch` per objective call."""

    def __init__(self, batch=20):
        self.batch = batch

    def optimize(self, objective, budget, rng):
        best_point, best_value = np.full(objective.dim, 0.5), -np.inf
        while not objective.budget_spent:
            points = rng.uniform(size=(self.batch, objective.dim))
            values = objective(points)  # one value per point the budget allowed
            i = int(np.argmax(values))
            if values[i] > best_value:
                best_point, best_value = points[i], values[i]
        return best_point
