#include "eqbench/stats/divergence.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace eqbench::stats {

namespace {

// The histogram's total after smoothing; throws for a negative or non-finite count.
double Total(std::span<const double> h, const char* name, double epsilon) {
  double total = 0.0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (!std::isfinite(h[i]) || h[i] < 0.0) {
      throw std::invalid_argument(std::string("KlDivergence: ") + name + "[" + std::to_string(i) +
                                  "] = " + std::to_string(h[i]) + " is not a finite non-negative count");
    }
    total += h[i] + epsilon;
  }
  if (total == 0.0) throw std::invalid_argument(std::string("KlDivergence: ") + name + " sums to 0");
  return total;
}

}  // namespace

double KlDivergence(std::span<const double> p_hist, std::span<const double> q_hist, double epsilon) {
  if (p_hist.size() != q_hist.size() || p_hist.empty()) {
    throw std::invalid_argument("KlDivergence: the histograms need the same, non-zero number of bins (p has " +
                                std::to_string(p_hist.size()) + ", q has " + std::to_string(q_hist.size()) + ")");
  }
  if (!(epsilon >= 0.0) || !std::isfinite(epsilon)) {
    throw std::invalid_argument("KlDivergence: epsilon must be finite and >= 0, got " + std::to_string(epsilon));
  }
  const double p_total = Total(p_hist, "p", epsilon);
  const double q_total = Total(q_hist, "q", epsilon);
  double divergence = 0.0;
  for (std::size_t i = 0; i < p_hist.size(); ++i) {
    const double p = (p_hist[i] + epsilon) / p_total;
    const double q = (q_hist[i] + epsilon) / q_total;
    if (p == 0.0) continue;  // 0 ln 0 = 0
    if (q == 0.0) return std::numeric_limits<double>::infinity();
    divergence += p * std::log(p / q);
  }
  return std::max(0.0, divergence);  // rounding can leave -1e-17 for p == q
}

}  // namespace eqbench::stats
