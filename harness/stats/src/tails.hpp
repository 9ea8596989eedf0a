// Internal helpers shared by the tests: the p-value of a statistic with a symmetric continuous
// null, and parsing of the option names.
#pragma once

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <optional>
#include <string_view>

#include <boost/math/distributions/complement.hpp>

#include "eqbench/stats/alternative.hpp"

namespace eqbench::stats::detail {

// less P(X <= x), greater P(X >= x), two-sided 2 P(X >= |x|) clipped to 1, for a null `dist`
// symmetric about 0 (Student's t, the standard normal). Upper tails through complement(): no
// rounding of 1 - cdf.
template <typename Distribution>
double SymmetricNullP(const Distribution& dist, double x, Alternative alternative) {
  switch (alternative) {
    case Alternative::kLess: return cdf(dist, x);
    case Alternative::kGreater: return cdf(boost::math::complement(dist, x));
    case Alternative::kTwoSided: break;
  }
  return std::min(1.0, 2.0 * cdf(boost::math::complement(dist, std::abs(x))));
}

// The value among `values` whose ToString is `text`.
template <typename Enum>
std::optional<Enum> ParseName(std::string_view text, std::initializer_list<Enum> values) {
  for (Enum value : values) {
    if (text == ToString(value)) return value;
  }
  return std::nullopt;
}

}  // namespace eqbench::stats::detail
