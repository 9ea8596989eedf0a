#include "eqbench/stats/correlation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/math/special_functions/beta.hpp>

#include "eqbench/stats/descriptive.hpp"
#include "validate.hpp"

namespace eqbench::stats {

namespace {

// x - mean(x), divided by its Euclidean norm; the norm is taken after scaling by the largest
// magnitude so that neither 1e-300^2 underflows nor 1e300^2 overflows.
std::vector<double> UnitCentred(std::span<const double> x, const char* name) {
  const double mean = Mean(x);
  std::vector<double> c(x.size());
  double largest = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    c[i] = x[i] - mean;
    largest = std::max(largest, std::abs(c[i]));
  }
  if (largest == 0.0) throw std::invalid_argument(std::string("Pearson: ") + name + " is constant; r is undefined");
  double ss = 0.0;
  for (double& v : c) {
    v /= largest;
    ss += v * v;
  }
  const double norm = std::sqrt(ss);
  for (double& v : c) v /= norm;
  return c;
}

}  // namespace

PearsonResult Pearson(std::span<const double> x, std::span<const double> y, Alternative alternative) {
  detail::RequirePairs("Pearson", x, y, 3);
  const std::vector<double> u = UnitCentred(x, "x");
  const std::vector<double> v = UnitCentred(y, "y");
  double r = 0.0;
  for (std::size_t i = 0; i < u.size(); ++i) r += u[i] * v[i];
  r = std::clamp(r, -1.0, 1.0);
  PearsonResult result;
  result.n = x.size();
  result.r = r;
  // Under the null (r + 1) / 2 ~ Beta(n/2 - 1, n/2 - 1): the t-test with n - 2 df written without
  // the cancellation of 1 - r^2 near |r| = 1 (scipy pearsonr's form).
  const double ab = static_cast<double>(result.n) / 2.0 - 1.0;
  const auto upper = [&](double t) { return t >= 1.0 ? 0.0 : boost::math::ibeta(ab, ab, (1.0 - t) / 2.0); };
  switch (alternative) {
    case Alternative::kGreater: result.p = upper(r); break;
    case Alternative::kLess: result.p = upper(-r); break;
    case Alternative::kTwoSided: result.p = std::min(1.0, 2.0 * upper(std::abs(r))); break;
  }
  return result;
}

}  // namespace eqbench::stats
