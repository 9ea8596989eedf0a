// Student's paired t-test (scipy ttest_rel, R t.test(paired = TRUE)) with the t confidence
// interval of the mean difference, on Boost.Math's students_t.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "eqbench/stats/alternative.hpp"

namespace eqbench::stats {

struct TTestResult {
  std::size_t n = 0;       // pairs
  double t = 0.0;          // mean(d) / (sd(d) / sqrt(n)), sd with ddof 1
  double df = 0.0;         // n - 1
  double p = 0.0;          // two-sided 2 P(T >= |t|); less P(T <= t); greater P(T >= t)
  double mean_diff = 0.0;  // mean(d), d = a - b
  double sd_diff = 0.0;    // sd(d), ddof 1
  double ci_low = 0.0;     // -infinity for kLess
  double ci_high = 0.0;    // +infinity for kGreater
  double confidence = 0.95;
  Alternative alternative = Alternative::kTwoSided;
  // True when sd(d) == 0: t is +-infinity (p = 0) for a constant non-zero difference and NaN
  // (p = NaN) when every difference is 0; `message` says which.
  bool degenerate = false;
  std::string message;
};

// Paired t-test of d = a - b. The CI at level c is mean +- t_{(1+c)/2, df} se (two-sided),
// (-inf, mean + t_{c, df} se] (less) or [mean - t_{c, df} se, +inf) (greater), se = sd / sqrt(n).
// Throws std::invalid_argument when the lengths differ, n < 2, a value is not finite, or
// confidence is not in (0, 1).
TTestResult PairedTTest(std::span<const double> a, std::span<const double> b,
                        Alternative alternative = Alternative::kTwoSided, double confidence = 0.95);

// The same test on given differences d (scipy ttest_1samp(d, 0)).
TTestResult OneSampleTTest(std::span<const double> d, Alternative alternative = Alternative::kTwoSided,
                           double confidence = 0.95);

}  // namespace eqbench::stats
