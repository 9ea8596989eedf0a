// The Wilcoxon signed-rank test with every option explicit (docs/statistics.md, "Wilcoxon").
//
// Ranks are the average ranks of |d| (ties by exact double equality); R+ and R- are the rank sums
// of the positive and negative differences. Methods:
//  - kExact: the null distribution of R+ over the 2^n sign patterns of the ranks, counted in
//    uint64 (n <= 63) with the smaller tail summed directly; exact only without ties and zeros.
//  - kPermutation: the exact conditional null of the observed (tied, half-integer) ranks, the
//    same counting over doubled ranks; equals kExact when there are no ties and no zeros.
//  - kApprox: the normal approximation with the tie correction, Cureton's zero correction under
//    pratt, and the optional continuity correction.
//  - kAuto: the rule of scipy 1.15 (scipy.stats.wilcoxon, method='auto'): len(d) > 50 -> approx;
//    no ties and no zeros -> exact; len(d) <= 13 -> permutation; else approx.
// An explicit kExact on data with ties or zeros runs kPermutation (the exact null of those ranks)
// and says so in `message`; `method` reports what ran.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "eqbench/stats/alternative.hpp"

namespace eqbench::stats {

enum class ZeroMethod {
  kWilcox,  // drop zero differences before ranking (R's only behaviour); n = non-zero count
  kPratt,   // rank the zeros, add their ranks to neither R+ nor R-
  kZsplit,  // rank the zeros, add half their rank sum to R+ and half to R-
};

enum class WilcoxonMethod { kAuto, kExact, kPermutation, kApprox };

// "wilcox", "pratt", "zsplit" / "auto", "exact", "permutation", "approx"; Parse* is the inverse.
std::string_view ToString(ZeroMethod zero_method);
std::string_view ToString(WilcoxonMethod method);
std::optional<ZeroMethod> ParseZeroMethod(std::string_view text);
std::optional<WilcoxonMethod> ParseWilcoxonMethod(std::string_view text);

struct WilcoxonOptions {
  Alternative alternative = Alternative::kTwoSided;
  ZeroMethod zero_method = ZeroMethod::kWilcox;
  WilcoxonMethod method = WilcoxonMethod::kAuto;
  bool correction = false;  // continuity correction of kApprox (scipy's default: off)
};

struct WilcoxonResult {
  std::size_t n = 0;         // differences given (zeros included)
  std::size_t n_zero = 0;    // differences equal to 0
  std::size_t n_ranked = 0;  // differences ranked: n - n_zero under wilcox, n otherwise
  bool has_ties = false;     // some non-zero |d| tie
  double statistic = 0.0;    // scipy: min(R+, R-) two-sided, R+ one-sided; WilcoxonR: R+ (R's V)
  double r_plus = 0.0;
  double r_minus = 0.0;
  double p = 1.0;
  WilcoxonMethod method = WilcoxonMethod::kExact;  // the method that ran, never kAuto
  ZeroMethod zero_method = ZeroMethod::kWilcox;
  bool correction = false;  // whether a continuity correction was applied (kApprox only)
  std::optional<double> z;  // the standardized R+ of kApprox (with the correction), else none
  // True when every difference is 0: every sign pattern gives the observed R+, so p = 1; the
  // test has no information. `message` says so (and notes any method fallback otherwise).
  bool degenerate = false;
  std::string message;
};

// The test of d = a - b (scipy.stats.wilcoxon(a, b, ...) semantics and statistic). Throws
// std::invalid_argument when the lengths differ, there are fewer than 2 pairs, a value is not
// finite, or kExact/kPermutation is asked for with more than 63 ranked differences.
WilcoxonResult Wilcoxon(std::span<const double> a, std::span<const double> b, const WilcoxonOptions& options);
// The same test on given differences (scipy.stats.wilcoxon(d, ...)).
WilcoxonResult WilcoxonOfDifferences(std::span<const double> d, const WilcoxonOptions& options);

// R's wilcox.test(a, b, paired = TRUE, alternative, exact, correct) semantics: zeros dropped,
// statistic V = R+, exact (exact = NULL: when n_nonzero < 50 with no ties and no zeros;
// exact = TRUE: also only without ties and zeros, as R then falls back), else the normal
// approximation with the tie correction and, when `correct`, the continuity correction.
struct WilcoxonROptions {
  Alternative alternative = Alternative::kTwoSided;
  std::optional<bool> exact;  // R's `exact`; nullopt is R's NULL (the default)
  bool correct = true;        // R's `correct` (default TRUE)
};
WilcoxonResult WilcoxonR(std::span<const double> a, std::span<const double> b, const WilcoxonROptions& options);

}  // namespace eqbench::stats
