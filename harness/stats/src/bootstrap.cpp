// Percentile and BCa bootstrap intervals (Efron & Tibshirani 1993, ch. 13-14).
#include "eqbench/stats/bootstrap.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/math/distributions/normal.hpp>

#include "eqbench/sdk/rng.hpp"
#include "validate.hpp"

namespace eqbench::stats {

namespace {

constexpr std::size_t kMinResamples = 100;

// Linear interpolation between order statistics of sorted `s` (numpy's default, R type 7).
double Quantile(const std::vector<double>& s, double q) {
  const double h = (static_cast<double>(s.size()) - 1.0) * std::clamp(q, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= s.size()) return s.back();
  return s[lo] + (h - static_cast<double>(lo)) * (s[lo + 1] - s[lo]);
}

double Checked(double value, const char* where) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(std::string("BootstrapCi: the statistic returned a non-finite value on ") + where);
  }
  return value;
}

// The jackknife acceleration a = sum (m - t_i)^3 / (6 (sum (m - t_i)^2)^1.5); 0 when every
// leave-one-out value is the same.
double Acceleration(std::span<const double> x, const std::function<double(std::span<const double>)>& statistic) {
  const std::size_t n = x.size();
  std::vector<double> jack(n);
  std::vector<double> rest(n - 1);
  for (std::size_t i = 0; i < n; ++i) {
    std::copy(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(i), rest.begin());
    std::copy(x.begin() + static_cast<std::ptrdiff_t>(i) + 1, x.end(), rest.begin() + static_cast<std::ptrdiff_t>(i));
    jack[i] = Checked(statistic(rest), "a jackknife sample");
  }
  double mean = 0.0;
  for (double v : jack) mean += v;
  mean /= static_cast<double>(n);
  double num = 0.0;
  double den = 0.0;
  for (double v : jack) {
    const double u = mean - v;
    num += u * u * u;
    den += u * u;
  }
  return den > 0.0 ? num / (6.0 * std::pow(den, 1.5)) : 0.0;
}

}  // namespace

std::string_view ToString(BootstrapMethod method) {
  return method == BootstrapMethod::kPercentile ? "percentile" : "bca";
}

Interval BootstrapCi(std::span<const double> x, const std::function<double(std::span<const double>)>& statistic,
                     const BootstrapOptions& options) {
  detail::RequireSample("BootstrapCi", x, 2);
  if (options.resamples < kMinResamples) {
    throw std::invalid_argument("BootstrapCi: needs at least " + std::to_string(kMinResamples) + " resamples, got " +
                                std::to_string(options.resamples));
  }
  if (!(options.confidence > 0.0 && options.confidence < 1.0)) {
    throw std::invalid_argument("BootstrapCi: confidence must be in (0, 1), got " + std::to_string(options.confidence));
  }
  Interval interval;
  interval.confidence = options.confidence;
  interval.resamples = options.resamples;
  interval.estimate = Checked(statistic(x), "the sample itself");

  sdk::Rng rng(options.seed);
  std::vector<double> sample(x.size());
  std::vector<double> replicates(options.resamples);
  for (double& replicate : replicates) {
    for (double& v : sample) v = x[rng.UniformInt(x.size())];
    replicate = Checked(statistic(sample), "a resample");
  }
  std::sort(replicates.begin(), replicates.end());

  const double tail = (1.0 - options.confidence) / 2.0;
  double q_low = tail;
  double q_high = 1.0 - tail;
  interval.method = options.method;
  if (options.method == BootstrapMethod::kBca) {
    // z0 from the share of replicates strictly below the estimate (scipy.stats.bootstrap).
    const auto below = static_cast<double>(std::lower_bound(replicates.begin(), replicates.end(), interval.estimate) -
                                           replicates.begin());
    const double share = below / static_cast<double>(replicates.size());
    if (share <= 0.0 || share >= 1.0) {
      interval.method = BootstrapMethod::kPercentile;
      interval.message = share <= 0.0 ? "BCa undefined: no replicate lies below the estimate; percentile interval"
                                      : "BCa undefined: every replicate lies below the estimate; percentile interval";
    } else {
      const boost::math::normal normal;
      const double z0 = boost::math::quantile(normal, share);
      const double a = Acceleration(x, statistic);
      // The adjusted level of q; NaN when 1 - a z <= 0 (an acceleration too large for this level).
      const auto adjusted = [&](double q) {
        const double z = z0 + boost::math::quantile(normal, q);
        const double denominator = 1.0 - a * z;
        return denominator > 0.0 ? boost::math::cdf(normal, z0 + z / denominator) : std::nan("");
      };
      const double bca_low = adjusted(tail);
      const double bca_high = adjusted(1.0 - tail);
      if (std::isnan(bca_low) || std::isnan(bca_high)) {
        interval.method = BootstrapMethod::kPercentile;
        interval.message = "BCa undefined: the jackknife acceleration makes 1 - a z non-positive; percentile interval";
      } else {
        q_low = bca_low;
        q_high = bca_high;
      }
    }
  }
  interval.low = Quantile(replicates, q_low);
  interval.high = Quantile(replicates, q_high);
  return interval;
}

}  // namespace eqbench::stats
