#include "eqbench/stats/descriptive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "validate.hpp"

namespace eqbench::stats {

namespace {

double MeanOfChecked(std::span<const double> x) {
  double sum = 0.0;
  for (double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

// Two passes (mean, then squared deviations): no cancellation from sum(x^2) - n mean^2.
double StdOfChecked(std::span<const double> x) {
  const double mean = MeanOfChecked(x);
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(x.size() - 1));
}

// alpha * n, snapped to an integer within 8 ulp so that ceil() gives the intended k.
double TailCount(std::string_view what, std::span<const double> x, double alpha) {
  detail::RequireSample(what, x, 1);
  if (!(alpha > 0.0 && alpha <= 1.0)) {
    throw std::invalid_argument(std::string(what) + ": alpha must be in (0, 1], got " + std::to_string(alpha));
  }
  const double an = alpha * static_cast<double>(x.size());
  const double nearest = std::round(an);
  if (std::abs(an - nearest) <= 8.0 * std::numeric_limits<double>::epsilon() * std::max(an, 1.0)) return nearest;
  return an;
}

std::vector<double> Sorted(std::span<const double> x) {
  std::vector<double> s(x.begin(), x.end());
  std::sort(s.begin(), s.end());
  return s;
}

}  // namespace

double Mean(std::span<const double> x) {
  detail::RequireSample("Mean", x, 1);
  return MeanOfChecked(x);
}

double SampleStd(std::span<const double> x) {
  detail::RequireSample("SampleStd", x, 2);
  return StdOfChecked(x);
}

double SharpeRatio(std::span<const double> x) {
  detail::RequireSample("SharpeRatio", x, 2);
  return MeanOfChecked(x) / StdOfChecked(x);
}

double LowerTailVar(std::span<const double> x, double alpha) {
  const double an = TailCount("LowerTailVar", x, alpha);
  const auto k = static_cast<std::size_t>(std::ceil(an));
  const std::vector<double> s = Sorted(x);
  return s[k - 1];
}

double LowerTailCvar(std::span<const double> x, double alpha) {
  const double an = TailCount("LowerTailCvar", x, alpha);
  const auto k = static_cast<std::size_t>(std::ceil(an));
  const std::vector<double> s = Sorted(x);
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < k; ++i) sum += s[i];
  // The boundary observation carries the fractional weight an - (k - 1), 1 when an is an integer.
  sum += (an - static_cast<double>(k - 1)) * s[k - 1];
  return sum / an;
}

}  // namespace eqbench::stats
