// The bootstrap over DRAM units: a resample draws units with replacement and pools all their
// windows. Each unit's improvements are kept sorted with prefix sums, so the pooled mean and the
// pooled lower-tail CVaR of a resample cost O(units * log(windows)) instead of a sort of every
// window (the full profile has 1.5 million windows per unit and row).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "eqbench/report/report.hpp"

namespace eqbench::report::internal {

class UnitClusters {
 public:
  // `by_unit`: the improvements of each unit; at least one unit, none empty.
  explicit UnitClusters(const std::map<int, std::vector<double>>& by_unit);

  std::size_t units() const { return sorted_.size(); }

  // The statistics of the pooled windows of `picks`, a multiset of unit positions (0-based, in
  // unit order, given as doubles: what stats::BootstrapCi resamples).
  double Mean(std::span<const double> picks) const;
  // Lower-tail CVaR at alpha with the fractional-tail convention of stats::LowerTailCvar.
  double Cvar(std::span<const double> picks, double alpha) const;

 private:
  std::vector<std::vector<double>> sorted_;  // per unit, ascending
  std::vector<std::vector<double>> prefix_;  // per unit, prefix_[u][k] = sum of the k smallest
  std::vector<double> values_;               // every value of every unit, ascending (VaR candidates)
};

// Percentile intervals of the pooled mean and the pooled CVaR at kTailAlpha, resampling units;
// nothing when there are fewer than 2 units. `seed` makes them reproducible.
struct UnitIntervals {
  std::optional<Interval> mean;
  std::optional<Interval> worst10;
};
UnitIntervals BootstrapOverUnits(const std::map<int, std::vector<double>>& by_unit, std::size_t resamples,
                                 std::uint64_t seed);

}  // namespace eqbench::report::internal
