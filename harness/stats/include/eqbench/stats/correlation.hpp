// Pearson's product-moment correlation with its t-test (scipy pearsonr, R cor.test).
#pragma once

#include <cstddef>
#include <span>

#include "eqbench/stats/alternative.hpp"

namespace eqbench::stats {

struct PearsonResult {
  std::size_t n = 0;
  double r = 0.0;  // in [-1, 1]
  double p = 1.0;  // from t = r sqrt(n - 2) / sqrt(1 - r^2) with n - 2 df
};

// Computed on centred data scaled by its largest magnitude, so values from 1e-300 to 1e300 work.
// Throws std::invalid_argument when the lengths differ, n < 3, a value is not finite, or x or y is
// constant (r undefined).
PearsonResult Pearson(std::span<const double> x, std::span<const double> y,
                      Alternative alternative = Alternative::kTwoSided);

}  // namespace eqbench::stats
