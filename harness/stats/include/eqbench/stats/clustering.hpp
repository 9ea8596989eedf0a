// Mean silhouette score of a clustering (scikit-learn silhouette_score, Euclidean metric).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace eqbench::stats {

// s(i) = (b - a) / max(a, b) for every point: a = mean distance to the other members of its
// cluster, b = the smallest mean distance to another cluster; s(i) = 0 for a point alone in its
// cluster (scikit-learn). `points` is row-major n x dim. Throws std::invalid_argument when
// points.size() != n * dim, a value is not finite, or the number of distinct labels is not in
// [2, n - 1].
std::vector<double> SilhouetteSamples(std::span<const double> points, std::size_t dim, std::span<const int> labels);

// The mean of SilhouetteSamples.
double Silhouette(std::span<const double> points, std::size_t dim, std::span<const int> labels);

}  // namespace eqbench::stats
