"""Optuna's TPE sampler as an eqbench search method, through the ask/tell protocol.

A new study per window, seeded from the window's stream; `batch` trials are asked at a time and
evaluated in one objective call; the window ends after `max_evaluations` trials (or when the
objective's budget is spent), and the answer is the study's best trial. Needs python3-optuna.
"""
import numpy as np
import optuna

optuna.logging.set_verbosity(optuna.logging.WARNING)


class OptunaTpe:
    def __init__(self, max_evaluations=200, batch=1, n_startup_trials=10, multivariate=True):
        self.max_evaluations = max_evaluations
        self.batch = batch
        self.n_startup_trials = n_startup_trials
        self.multivariate = multivariate

    def start(self, dim, budget, rng):
        sampler = optuna.samplers.TPESampler(seed=int(rng.integers(2**31)), n_startup_trials=self.n_startup_trials,
                                             multivariate=self.multivariate)
        self.study = optuna.create_study(direction="maximize", sampler=sampler)
        self.names = [f"p{k}" for k in range(dim)]
        self.left = min(self.max_evaluations, budget)
        self.pending = []

    def ask(self):
        count = min(self.batch, self.left)
        self.pending = [self.study.ask() for _ in range(count)]
        self.left -= count
        return np.array([[trial.suggest_float(name, 0.0, 1.0) for name in self.names] for trial in self.pending])

    def tell(self, points, values):
        for trial, value in zip(self.pending, values):
            self.study.tell(trial, float(value))

    def answer(self):
        return [self.study.best_params[name] for name in self.names]
