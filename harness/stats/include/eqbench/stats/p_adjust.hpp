// Multiple-comparison adjusted p-values, as R stats::p.adjust (m = the number of p-values).
// Both throw std::invalid_argument for a p outside [0, 1] or NaN.
#pragma once

#include <span>
#include <vector>

namespace eqbench::stats {

// min(1, m p_i), in input order.
std::vector<double> BonferroniAdjust(std::span<const double> p);

// Holm's step-down: with p sorted ascending (stable), q_(i) = min(1, max_{j<=i} (m - j + 1) p_(j)),
// returned in input order.
std::vector<double> HolmAdjust(std::span<const double> p);

}  // namespace eqbench::stats
