#include "unit_bootstrap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "eqbench/stats/bootstrap.hpp"

namespace eqbench::report::internal {

namespace {

// The unit position a resampled value stands for.
std::size_t Pick(double value) { return static_cast<std::size_t>(value); }

// alpha * n within 8 ulp of an integer is that integer, as in stats::LowerTailCvar: 0.1 * 30
// is 3 windows, not a fraction above 3.
double SnapToInteger(double a) {
  const double nearest = std::round(a);
  const double tolerance = 8 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::fabs(a));
  return std::fabs(a - nearest) <= tolerance ? nearest : a;
}

}  // namespace

UnitClusters::UnitClusters(const std::map<int, std::vector<double>>& by_unit) {
  if (by_unit.empty()) throw std::invalid_argument("UnitClusters: no unit");
  for (const auto& [unit, values] : by_unit) {
    if (values.empty()) throw std::invalid_argument("UnitClusters: unit " + std::to_string(unit) + " has no value");
    std::vector<double> sorted = values;
    std::sort(sorted.begin(), sorted.end());
    std::vector<double> prefix(sorted.size() + 1, 0.0);
    for (std::size_t i = 0; i < sorted.size(); ++i) prefix[i + 1] = prefix[i] + sorted[i];
    values_.insert(values_.end(), sorted.begin(), sorted.end());
    sorted_.push_back(std::move(sorted));
    prefix_.push_back(std::move(prefix));
  }
  std::sort(values_.begin(), values_.end());
}

double UnitClusters::Mean(std::span<const double> picks) const {
  double sum = 0.0;
  double count = 0.0;
  for (double pick : picks) {
    sum += prefix_[Pick(pick)].back();
    count += static_cast<double>(sorted_[Pick(pick)].size());
  }
  return sum / count;
}

double UnitClusters::Cvar(std::span<const double> picks, double alpha) const {
  double n = 0.0;
  for (double pick : picks) n += static_cast<double>(sorted_[Pick(pick)].size());
  const double a = SnapToInteger(alpha * n);
  const double k = std::ceil(a);
  // Pooled windows at most / below v, counted through each picked unit's sorted values.
  auto count_at_most = [&](double v) {
    double count = 0.0;
    for (double pick : picks) {
      const std::vector<double>& s = sorted_[Pick(pick)];
      count += static_cast<double>(std::upper_bound(s.begin(), s.end(), v) - s.begin());
    }
    return count;
  };
  // VaR: the smallest value whose pooled count reaches k (the k-th smallest pooled window).
  const auto var = std::partition_point(values_.begin(), values_.end(), [&](double v) { return count_at_most(v) < k; });
  const double x_k = var != values_.end() ? *var : values_.back();
  double below = 0.0;
  double sum_below = 0.0;
  for (double pick : picks) {
    const std::size_t u = Pick(pick);
    const std::size_t l =
        static_cast<std::size_t>(std::lower_bound(sorted_[u].begin(), sorted_[u].end(), x_k) - sorted_[u].begin());
    below += static_cast<double>(l);
    sum_below += prefix_[u][l];
  }
  // The worst a windows: everything below x_k, and x_k for the rest (fractional at the boundary).
  return (sum_below + (a - below) * x_k) / a;
}

UnitIntervals BootstrapOverUnits(const std::map<int, std::vector<double>>& by_unit, std::size_t resamples,
                                 std::uint64_t seed) {
  if (by_unit.size() < 2) return {};
  const UnitClusters clusters(by_unit);
  std::vector<double> positions(clusters.units());
  for (std::size_t i = 0; i < positions.size(); ++i) positions[i] = static_cast<double>(i);
  stats::BootstrapOptions options;
  options.method = stats::BootstrapMethod::kPercentile;
  options.resamples = resamples;
  options.confidence = kConfidence;
  options.seed = seed;
  const stats::Interval mean = stats::BootstrapCi(
      positions, [&](std::span<const double> picks) { return clusters.Mean(picks); }, options);
  const stats::Interval worst = stats::BootstrapCi(
      positions, [&](std::span<const double> picks) { return clusters.Cvar(picks, kTailAlpha); }, options);
  return {Interval{mean.low, mean.high}, Interval{worst.low, worst.high}};
}

}  // namespace eqbench::report::internal
