// The Wilcoxon signed-rank test. Definitions and the auto rule: docs/statistics.md, "Wilcoxon".
#include "eqbench/stats/wilcoxon.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/math/distributions/normal.hpp>

#include "tails.hpp"
#include "validate.hpp"

namespace eqbench::stats {

namespace {

// The auto rule of scipy 1.15 (scipy/stats/_wilcoxon.py): exact up to this many differences...
constexpr std::size_t kAutoExactMaxN = 50;
// ...and, with ties or zeros, the exhaustive sign-flip null up to 2^13 patterns.
constexpr std::size_t kAutoPermutationMaxN = 13;
// 2^n sign patterns counted in uint64.
constexpr std::size_t kCountingMaxN = 63;

// The ranked differences under one zero method. Ranks are stored doubled: average ranks are
// multiples of 1/2, so 2r is an integer and every rank sum is exact.
struct Ranked {
  std::size_t n = 0;
  std::size_t n_zero = 0;
  std::size_t n_ranked = 0;
  bool has_ties = false;                     // among the non-zero |d|
  std::vector<std::uint64_t> nonzero_rank2;  // doubled ranks of the non-zero differences
  std::uint64_t r_plus2_nonzero = 0;         // doubled R+ over the non-zero differences
  std::uint64_t zero_rank2 = 0;              // doubled rank sum of the zeros (pratt, zsplit)
  double tie_term = 0.0;                     // sum of t^3 - t over the tie groups in the variance
  double r_plus = 0.0;
  double r_minus = 0.0;
};

Ranked Rank(std::span<const double> d, ZeroMethod zero_method) {
  Ranked k;
  k.n = d.size();
  std::vector<double> values;
  for (double v : d) {
    if (v == 0.0) ++k.n_zero;
    if (v != 0.0 || zero_method != ZeroMethod::kWilcox) values.push_back(v);
  }
  k.n_ranked = values.size();
  std::vector<std::size_t> order(values.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t i, std::size_t j) { return std::abs(values[i]) < std::abs(values[j]); });
  std::uint64_t r_minus2 = 0;
  for (std::size_t start = 0; start < order.size();) {
    std::size_t end = start + 1;
    while (end < order.size() && std::abs(values[order[end]]) == std::abs(values[order[start]])) ++end;
    // Positions start..end-1 (ranks start+1..end) share the average rank (start + 1 + end) / 2.
    const std::uint64_t rank2 = start + 1 + end;
    const std::size_t group = end - start;
    const bool zeros = values[order[start]] == 0.0;
    if (group > 1 && !zeros) k.has_ties = true;
    // Cureton's pratt correction leaves the zeros' group out of the tie term; zsplit keeps it.
    if (group > 1 && !(zeros && zero_method == ZeroMethod::kPratt)) {
      const double t = static_cast<double>(group);
      k.tie_term += t * t * t - t;
    }
    for (std::size_t pos = start; pos < end; ++pos) {
      const double v = values[order[pos]];
      if (v == 0.0) {
        k.zero_rank2 += rank2;
      } else {
        k.nonzero_rank2.push_back(rank2);
        (v > 0 ? k.r_plus2_nonzero : r_minus2) += rank2;
      }
    }
    start = end;
  }
  const double zero_half = zero_method == ZeroMethod::kZsplit ? static_cast<double>(k.zero_rank2) / 4.0 : 0.0;
  k.r_plus = static_cast<double>(k.r_plus2_nonzero) / 2.0 + zero_half;
  k.r_minus = static_cast<double>(r_minus2) / 2.0 + zero_half;
  return k;
}

double TwoSided(double p_less, double p_greater) { return std::min(1.0, 2.0 * std::min(p_less, p_greater)); }

double PValue(double p_less, double p_greater, Alternative alternative) {
  switch (alternative) {
    case Alternative::kLess: return p_less;
    case Alternative::kGreater: return p_greater;
    case Alternative::kTwoSided: break;
  }
  return TwoSided(p_less, p_greater);
}

// The exact null of R+ given the ranks: each non-zero difference adds its rank with probability
// 1/2 (a zero's contribution does not depend on its sign). Counts of the 2^m patterns by doubled
// rank sum, both tails summed directly: 1 - (other tail) would lose p = 2^-54 entirely.
double CountingP(const Ranked& k, Alternative alternative) {
  const std::size_t m = k.nonzero_rank2.size();
  std::uint64_t total = 0;
  for (std::uint64_t w : k.nonzero_rank2) total += w;
  std::vector<std::uint64_t> count(total + 1, 0);
  count[0] = 1;
  std::uint64_t reach = 0;
  for (std::uint64_t w : k.nonzero_rank2) {
    reach += w;
    for (std::uint64_t s = reach; s >= w; --s) count[s] += count[s - w];
  }
  std::uint64_t at_most = 0;
  std::uint64_t at_least = 0;
  for (std::uint64_t s = 0; s <= total; ++s) {
    if (s <= k.r_plus2_nonzero) at_most += count[s];
    if (s >= k.r_plus2_nonzero) at_least += count[s];
  }
  const int exponent = -static_cast<int>(m);
  return PValue(std::ldexp(static_cast<double>(at_most), exponent), std::ldexp(static_cast<double>(at_least), exponent),
                alternative);
}

// The normal approximation (scipy's arithmetic): returns p and sets z.
double NormalP(const Ranked& k, ZeroMethod zero_method, Alternative alternative, bool correction, double* z_out) {
  const auto count = static_cast<double>(k.n_ranked);
  double mn = count * (count + 1.0) * 0.25;
  double var24 = count * (count + 1.0) * (2.0 * count + 1.0);
  if (zero_method == ZeroMethod::kPratt) {  // Cureton (1967)
    const auto n0 = static_cast<double>(k.n_zero);
    mn -= n0 * (n0 + 1.0) * 0.25;
    var24 -= n0 * (n0 + 1.0) * (2.0 * n0 + 1.0);
  }
  var24 -= k.tie_term / 2.0;
  const double se = std::sqrt(var24 / 24.0);
  double z = (k.r_plus - mn) / se;
  if (correction) {
    const double sign = alternative == Alternative::kGreater ? 1.0
                        : alternative == Alternative::kLess  ? -1.0
                                                             : static_cast<double>((z > 0) - (z < 0));
    z -= sign * 0.5 / se;
  }
  *z_out = z;
  return detail::SymmetricNullP(boost::math::normal(), z, alternative);
}

WilcoxonMethod AutoMethod(const Ranked& k) {
  if (k.n > kAutoExactMaxN) return WilcoxonMethod::kApprox;
  if (!k.has_ties && k.n_zero == 0) return WilcoxonMethod::kExact;
  if (k.n <= kAutoPermutationMaxN) return WilcoxonMethod::kPermutation;
  return WilcoxonMethod::kApprox;
}

// Runs `method` (not kAuto) on the ranked data; the statistic is left to the caller.
WilcoxonResult Run(const Ranked& k, ZeroMethod zero_method, WilcoxonMethod method, Alternative alternative,
                   bool correction) {
  WilcoxonResult r;
  r.n = k.n;
  r.n_zero = k.n_zero;
  r.n_ranked = k.n_ranked;
  r.has_ties = k.has_ties;
  r.r_plus = k.r_plus;
  r.r_minus = k.r_minus;
  r.zero_method = zero_method;
  if (method == WilcoxonMethod::kExact && (k.has_ties || k.n_zero > 0)) {
    method = WilcoxonMethod::kPermutation;
    r.message = std::string("the exact null of ranks 1..n assumes no ties and no zeros; d has ") +
                (k.n_zero > 0 ? std::to_string(k.n_zero) + " zero(s)" : "tied |d|") +
                ", so the exact null of the observed ranks (permutation) was used";
  }
  r.method = method;
  if (k.n_zero == k.n) {
    r.degenerate = true;
    r.p = 1.0;
    r.message =
        "every difference is 0: every sign pattern gives the observed R+, so p = 1 (the test has no information)";
    return r;
  }
  if (method == WilcoxonMethod::kApprox) {
    double z = 0.0;
    r.p = NormalP(k, zero_method, alternative, correction, &z);
    r.z = z;
    r.correction = correction;
    return r;
  }
  if (k.nonzero_rank2.size() > kCountingMaxN) {
    throw std::invalid_argument("Wilcoxon: method '" + std::string(ToString(method)) +
                                "' counts 2^n sign patterns in 64 bits and supports at most " +
                                std::to_string(kCountingMaxN) + " non-zero differences, got " +
                                std::to_string(k.nonzero_rank2.size()) + "; use 'approx'");
  }
  r.p = CountingP(k, alternative);
  return r;
}

}  // namespace

std::string_view ToString(ZeroMethod zero_method) {
  switch (zero_method) {
    case ZeroMethod::kWilcox: return "wilcox";
    case ZeroMethod::kPratt: return "pratt";
    case ZeroMethod::kZsplit: return "zsplit";
  }
  return "wilcox";
}

std::string_view ToString(WilcoxonMethod method) {
  switch (method) {
    case WilcoxonMethod::kAuto: return "auto";
    case WilcoxonMethod::kExact: return "exact";
    case WilcoxonMethod::kPermutation: return "permutation";
    case WilcoxonMethod::kApprox: return "approx";
  }
  return "auto";
}

std::optional<ZeroMethod> ParseZeroMethod(std::string_view text) {
  return detail::ParseName(text, {ZeroMethod::kWilcox, ZeroMethod::kPratt, ZeroMethod::kZsplit});
}

std::optional<WilcoxonMethod> ParseWilcoxonMethod(std::string_view text) {
  return detail::ParseName(
      text, {WilcoxonMethod::kAuto, WilcoxonMethod::kExact, WilcoxonMethod::kPermutation, WilcoxonMethod::kApprox});
}

WilcoxonResult WilcoxonOfDifferences(std::span<const double> d, const WilcoxonOptions& options) {
  detail::RequireSample("Wilcoxon", d, 2);
  const Ranked k = Rank(d, options.zero_method);
  const WilcoxonMethod method = options.method == WilcoxonMethod::kAuto ? AutoMethod(k) : options.method;
  WilcoxonResult r = Run(k, options.zero_method, method, options.alternative, options.correction);
  r.statistic = options.alternative == Alternative::kTwoSided ? std::min(r.r_plus, r.r_minus) : r.r_plus;
  return r;
}

WilcoxonResult Wilcoxon(std::span<const double> a, std::span<const double> b, const WilcoxonOptions& options) {
  detail::RequirePairs("Wilcoxon", a, b, 2);
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  return WilcoxonOfDifferences(d, options);
}

WilcoxonResult WilcoxonR(std::span<const double> a, std::span<const double> b, const WilcoxonROptions& options) {
  detail::RequirePairs("WilcoxonR", a, b, 2);
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  const Ranked k = Rank(d, ZeroMethod::kWilcox);
  // R: exact = NULL means n < 50 (non-zero differences); exact only without ties and zeros.
  const bool exact = options.exact.value_or(k.n_ranked < 50) && !k.has_ties && k.n_zero == 0;
  WilcoxonResult r = Run(k, ZeroMethod::kWilcox, exact ? WilcoxonMethod::kExact : WilcoxonMethod::kApprox,
                         options.alternative, options.correct);
  r.statistic = r.r_plus;  // R's V
  return r;
}

}  // namespace eqbench::stats
