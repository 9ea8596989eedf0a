#include "eqbench/stats/clustering.hpp"

#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>

#include "validate.hpp"

namespace eqbench::stats {

std::vector<double> SilhouetteSamples(std::span<const double> points, std::size_t dim, std::span<const int> labels) {
  const std::size_t n = labels.size();
  if (dim == 0 || points.size() != n * dim) {
    throw std::invalid_argument("Silhouette: " + std::to_string(points.size()) + " coordinates do not make " +
                                std::to_string(n) + " points of dimension " + std::to_string(dim));
  }
  detail::RequireSample("Silhouette", points, 1);
  std::map<int, std::size_t> cluster_of_label;
  for (int label : labels) cluster_of_label.emplace(label, cluster_of_label.size());
  const std::size_t k = cluster_of_label.size();
  if (k < 2 || k >= n) {
    throw std::invalid_argument("Silhouette: needs 2 to n - 1 = " + std::to_string(n == 0 ? 0 : n - 1) +
                                " distinct labels, got " + std::to_string(k));
  }
  std::vector<std::size_t> cluster(n);
  std::vector<std::size_t> size(k, 0);
  for (std::size_t i = 0; i < n; ++i) ++size[cluster[i] = cluster_of_label.at(labels[i])];

  std::vector<double> s(n, 0.0);
  std::vector<double> distance_sum(k);
  for (std::size_t i = 0; i < n; ++i) {
    if (size[cluster[i]] == 1) continue;  // a point alone in its cluster: s = 0 (scikit-learn)
    std::fill(distance_sum.begin(), distance_sum.end(), 0.0);
    for (std::size_t j = 0; j < n; ++j) {
      double ss = 0.0;
      for (std::size_t c = 0; c < dim; ++c) {
        const double delta = points[i * dim + c] - points[j * dim + c];
        ss += delta * delta;
      }
      distance_sum[cluster[j]] += std::sqrt(ss);
    }
    const double a = distance_sum[cluster[i]] / static_cast<double>(size[cluster[i]] - 1);
    double b = INFINITY;
    for (std::size_t c = 0; c < k; ++c) {
      if (c != cluster[i]) b = std::min(b, distance_sum[c] / static_cast<double>(size[c]));
    }
    const double denominator = std::max(a, b);
    s[i] = denominator > 0.0 ? (b - a) / denominator : 0.0;  // coincident points: 0/0 -> 0
  }
  return s;
}

double Silhouette(std::span<const double> points, std::size_t dim, std::span<const int> labels) {
  const std::vector<double> s = SilhouetteSamples(points, dim, labels);
  return std::accumulate(s.begin(), s.end(), 0.0) / static_cast<double>(s.size());
}

}  // namespace eqbench::stats
