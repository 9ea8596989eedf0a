#include "eqbench/stats/effect_size.hpp"

#include <vector>

#include "eqbench/stats/descriptive.hpp"
#include "validate.hpp"

namespace eqbench::stats {

namespace {

std::vector<double> Differences(std::span<const double> a, std::span<const double> b) {
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  return d;
}

}  // namespace

double CohensDz(std::span<const double> a, std::span<const double> b) {
  detail::RequirePairs("CohensDz", a, b, 2);
  const std::vector<double> d = Differences(a, b);
  return Mean(d) / SampleStd(d);
}

double CohensDav(std::span<const double> a, std::span<const double> b) {
  detail::RequirePairs("CohensDav", a, b, 2);
  return Mean(Differences(a, b)) / ((SampleStd(a) + SampleStd(b)) / 2.0);
}

}  // namespace eqbench::stats
