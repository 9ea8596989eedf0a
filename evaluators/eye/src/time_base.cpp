#include "time_base.hpp"

#include <array>
#include <cmath>

#include "describe.hpp"

namespace eqbench::eye::internal {
namespace {

constexpr double kTimeRelativeTolerance = 1e-12;
constexpr std::int64_t kMaxDenominator = 1'000'000'000;
constexpr std::int64_t kMaxTicks = std::int64_t{1} << 62;

struct Fraction {
  std::int64_t numerator = 0;
  std::int64_t denominator = 1;
};

// The first continued-fraction convergent p/q of x > 0 within 1e-12 x. It is x itself for every
// fraction with a small denominator (156.25 = 625/4, 0.1 = 1/10, 208.333... = 625/3); for other
// values it differs from x by at most 1e-12 x. Empty when no convergent with q <= 1e9 and
// p <= 2^62 is so close.
std::optional<Fraction> SimplestFraction(double x) {
  Int128 previous_p = 1, previous_q = 0;
  Int128 p = static_cast<Int128>(std::floor(x)), q = 1;
  double remainder = x - std::floor(x);
  if (p > kMaxTicks) return std::nullopt;
  while (true) {
    if (std::abs(static_cast<double>(p) / static_cast<double>(q) - x) <= kTimeRelativeTolerance * x) {
      return Fraction{static_cast<std::int64_t>(p), static_cast<std::int64_t>(q)};
    }
    if (remainder <= 0.0) return std::nullopt;
    const double inverse = 1.0 / remainder;
    const double term = std::floor(inverse);
    remainder = inverse - term;
    if (term > static_cast<double>(kMaxDenominator)) return std::nullopt;
    const Int128 next_p = static_cast<Int128>(term) * p + previous_p;
    const Int128 next_q = static_cast<Int128>(term) * q + previous_q;
    if (next_q > kMaxDenominator || next_p > kMaxTicks) return std::nullopt;
    previous_p = p, previous_q = q;
    p = next_p, q = next_q;
  }
}

}  // namespace

std::optional<TimeBase> MakeTimeBase(const EyeOptions& options, const EyeOptionNames& names, std::string* error) {
  const std::array<std::pair<const std::string*, double>, 4> fields = {{{&names.resolution_ps, options.resolution_ps},
                                                                        {&names.dt_ps, options.dt_ps},
                                                                        {&names.ui_ps, options.ui_ps},
                                                                        {&names.mask_width_ps, options.mask_width_ps}}};
  std::array<Fraction, 4> fractions;
  Int128 ticks_per_ps = 1;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::optional<Fraction> fraction = SimplestFraction(fields[i].second);
    if (!fraction) {
      *error = *fields[i].first + " = " + Describe(fields[i].second) +
               " is not a fraction p/q with q <= 1e9 and p <= 2^62 (to 12 digits)";
      return std::nullopt;
    }
    fractions[i] = *fraction;
    ticks_per_ps = ticks_per_ps / Gcd(ticks_per_ps, fraction->denominator) * fraction->denominator;
    if (ticks_per_ps > kMaxTicks) break;
  }
  std::array<std::int64_t, 4> ticks{};
  for (std::size_t i = 0; i < fields.size() && ticks_per_ps <= kMaxTicks; ++i) {
    const Int128 value = ticks_per_ps / fractions[i].denominator * fractions[i].numerator;
    if (value > kMaxTicks) ticks_per_ps = kMaxTicks + 1;
    ticks[i] = static_cast<std::int64_t>(value);
  }
  if (ticks_per_ps > kMaxTicks) {
    *error = names.resolution_ps + ", " + names.dt_ps + ", " + names.ui_ps + " and " + names.mask_width_ps +
             " have no common time step below 2^62 ticks";
    return std::nullopt;
  }
  return TimeBase{ticks[0], ticks[1], ticks[2], ticks[3]};
}

}  // namespace eqbench::eye::internal
