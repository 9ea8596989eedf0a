#include "eqbench/stats/p_adjust.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

namespace eqbench::stats {

namespace {

void RequireProbabilities(std::string_view what, std::span<const double> p) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(p[i] >= 0.0 && p[i] <= 1.0)) {
      throw std::invalid_argument(std::string(what) + ": p[" + std::to_string(i) + "] = " + std::to_string(p[i]) +
                                  " is not a probability in [0, 1]");
    }
  }
}

}  // namespace

std::vector<double> BonferroniAdjust(std::span<const double> p) {
  RequireProbabilities("BonferroniAdjust", p);
  const auto m = static_cast<double>(p.size());
  std::vector<double> q(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) q[i] = std::min(1.0, m * p[i]);
  return q;
}

std::vector<double> HolmAdjust(std::span<const double> p) {
  RequireProbabilities("HolmAdjust", p);
  const std::size_t m = p.size();
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return p[i] < p[j]; });
  std::vector<double> q(m);
  double running_max = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    running_max = std::max(running_max, static_cast<double>(m - j) * p[order[j]]);
    q[order[j]] = std::min(1.0, running_max);
  }
  return q;
}

}  // namespace eqbench::stats
