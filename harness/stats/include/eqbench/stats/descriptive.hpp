// Descriptive statistics of one sample: mean, sample SD, Sharpe ratio, lower-tail VaR and CVaR.
// Every function throws std::invalid_argument for an empty (or too short) sample or a value that
// is not finite, naming the function and the offending index.
#pragma once

#include <span>

namespace eqbench::stats {

// Arithmetic mean (n >= 1).
double Mean(std::span<const double> x);

// Sample standard deviation with ddof = 1: sqrt(sum (x - mean)^2 / (n - 1)) (n >= 2).
double SampleStd(std::span<const double> x);

// Sharpe ratio mean(x) / SampleStd(x), without a risk-free rate or annualization (n >= 2).
// +-infinity when every value is the same non-zero number, NaN when they are all 0.
double SharpeRatio(std::span<const double> x);

// Lower-tail value at risk at level alpha in (0, 1]: with x sorted ascending and
// k = ceil(alpha * n), VaR = x_(k). Small values are the bad outcomes; the result is in the units
// of x and not negated. alpha * n within 8 ulp of an integer is snapped to it first, so that
// alpha = 0.07, n = 100 gives k = 7 (in double 0.07 * 100 is 7.000000000000001).
double LowerTailVar(std::span<const double> x, double alpha);

// Lower-tail conditional value at risk (expected shortfall) at level alpha in (0, 1], with the
// fractional-tail (Rockafellar-Uryasev) convention: the mean of the worst alpha * n observations
// where the boundary observation x_(k) carries the weight alpha * n - (k - 1):
//   CVaR = (sum_{i<k} x_(i) + (alpha * n - (k - 1)) * x_(k)) / (alpha * n).
// It equals max_c { c - sum_i max(c - x_i, 0) / (alpha * n) }. Not negated (see LowerTailVar).
double LowerTailCvar(std::span<const double> x, double alpha);

}  // namespace eqbench::stats
