#include "eqbench/stats/t_test.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/math/distributions/students_t.hpp>

#include "eqbench/stats/descriptive.hpp"
#include "tails.hpp"
#include "validate.hpp"

namespace eqbench::stats {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The limits of p for sd(d) = 0: t is +-infinity (or NaN when the mean is 0 too).
double DegenerateP(double t, Alternative alternative) {
  if (std::isnan(t)) return std::numeric_limits<double>::quiet_NaN();
  switch (alternative) {
    case Alternative::kLess: return t < 0 ? 0.0 : 1.0;
    case Alternative::kGreater: return t > 0 ? 0.0 : 1.0;
    case Alternative::kTwoSided: break;
  }
  return 0.0;
}

TTestResult TTestOfChecked(std::span<const double> d, Alternative alternative, double confidence) {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw std::invalid_argument("t-test: confidence must be in (0, 1), got " + std::to_string(confidence));
  }
  TTestResult r;
  r.n = d.size();
  r.df = static_cast<double>(r.n - 1);
  r.alternative = alternative;
  r.confidence = confidence;
  r.mean_diff = Mean(d);
  r.sd_diff = SampleStd(d);
  const double se = r.sd_diff / std::sqrt(static_cast<double>(r.n));
  const boost::math::students_t dist(r.df);
  double half_width = 0.0;
  if (r.sd_diff == 0.0) {
    r.degenerate = true;
    r.t = r.mean_diff == 0.0 ? std::numeric_limits<double>::quiet_NaN() : std::copysign(kInf, r.mean_diff);
    r.p = DegenerateP(r.t, alternative);
    r.message = r.mean_diff == 0.0 ? "every difference is 0: t is 0/0 (undefined)"
                                   : "every difference is the same non-zero value: sd = 0, t is infinite";
  } else {
    r.t = r.mean_diff / se;
    r.p = detail::SymmetricNullP(dist, r.t, alternative);
    // The upper quantile as the complement of the tail mass: no rounding of 1 - tail.
    const double tail = alternative == Alternative::kTwoSided ? (1.0 - confidence) / 2.0 : 1.0 - confidence;
    half_width = boost::math::quantile(boost::math::complement(dist, tail)) * se;
  }
  r.ci_low = alternative == Alternative::kLess ? -kInf : r.mean_diff - half_width;
  r.ci_high = alternative == Alternative::kGreater ? kInf : r.mean_diff + half_width;
  return r;
}

}  // namespace

TTestResult PairedTTest(std::span<const double> a, std::span<const double> b, Alternative alternative,
                        double confidence) {
  detail::RequirePairs("PairedTTest", a, b, 2);
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  return TTestOfChecked(d, alternative, confidence);
}

TTestResult OneSampleTTest(std::span<const double> d, Alternative alternative, double confidence) {
  detail::RequireSample("OneSampleTTest", d, 2);
  return TTestOfChecked(d, alternative, confidence);
}

}  // namespace eqbench::stats
