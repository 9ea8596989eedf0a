// Bootstrap intervals: determinism per seed, BCa against percentile on a skewed sample, and the
// coverage of both on normal samples with a known mean.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "eqbench/sdk/rng.hpp"
#include "eqbench/stats/bootstrap.hpp"
#include "eqbench/stats/descriptive.hpp"

namespace eqbench::stats {
namespace {

double MeanOf(std::span<const double> x) { return Mean(x); }

std::vector<double> NormalSample(std::size_t n, double mean, std::uint64_t seed) {
  sdk::Rng rng(seed);
  std::vector<double> x(n);
  for (double& v : x) v = mean + rng.Normal();
  return x;
}

// Exponential(1): right-skewed, so the mean's sampling distribution is skewed too.
std::vector<double> ExponentialSample(std::size_t n, std::uint64_t seed) {
  sdk::Rng rng(seed);
  std::vector<double> x(n);
  for (double& v : x) v = -std::log(1.0 - rng.Uniform());
  return x;
}

TEST(Bootstrap, SameSeedSameIntervalOtherSeedOtherInterval) {
  const std::vector<double> x = NormalSample(12, 1.0, 7);
  for (BootstrapMethod method : {BootstrapMethod::kPercentile, BootstrapMethod::kBca}) {
    const BootstrapOptions options{method, 2000, 0.95, 42};
    const Interval a = BootstrapCi(x, MeanOf, options);
    const Interval b = BootstrapCi(x, MeanOf, options);
    EXPECT_EQ(a.low, b.low);
    EXPECT_EQ(a.high, b.high);
    BootstrapOptions other = options;
    other.seed = 43;
    const Interval c = BootstrapCi(x, MeanOf, other);
    EXPECT_NE(a.low, c.low);
    EXPECT_EQ(a.method, method);
    EXPECT_EQ(a.estimate, Mean(x));
    EXPECT_LT(a.low, a.estimate);
    EXPECT_GT(a.high, a.estimate);
  }
}

TEST(Bootstrap, BcaShiftsTheIntervalOfASkewedMeanToTheRight) {
  // The mean of a right-skewed sample: positive acceleration moves both BCa limits up relative
  // to the percentile limits (Efron & Tibshirani 1993, ch. 14).
  const std::vector<double> x = ExponentialSample(25, 3);
  const Interval percentile = BootstrapCi(x, MeanOf, {BootstrapMethod::kPercentile, 4000, 0.90, 1});
  const Interval bca = BootstrapCi(x, MeanOf, {BootstrapMethod::kBca, 4000, 0.90, 1});
  EXPECT_EQ(bca.method, BootstrapMethod::kBca);
  EXPECT_GT(bca.low, percentile.low);
  EXPECT_GT(bca.high, percentile.high);
  // Both stay near the percentile interval's width: a sanity bound, not a tuned figure.
  EXPECT_LT(std::abs((bca.high - bca.low) - (percentile.high - percentile.low)),
            0.5 * (percentile.high - percentile.low));
}

TEST(Bootstrap, CoversTheTrueMeanAboutAsOftenAsItSays) {
  // 300 normal samples of 30 with mean 2: a 90% interval should miss about 30 times; binomial
  // sd ~5.2, and the bootstrap of n = 30 under-covers slightly, so accept 12 to 55 misses.
  for (BootstrapMethod method : {BootstrapMethod::kPercentile, BootstrapMethod::kBca}) {
    int misses = 0;
    for (std::uint64_t trial = 0; trial < 300; ++trial) {
      const std::vector<double> x = NormalSample(30, 2.0, 1000 + trial);
      const Interval ci = BootstrapCi(x, MeanOf, {method, 1000, 0.90, trial});
      if (!(ci.low <= 2.0 && 2.0 <= ci.high)) ++misses;
    }
    EXPECT_GE(misses, 12) << ToString(method);
    EXPECT_LE(misses, 55) << ToString(method);
  }
}

TEST(Bootstrap, ConstantSampleFallsBackToPercentileAndSaysSo) {
  const std::vector<double> x(6, 1.5);
  const Interval ci = BootstrapCi(x, MeanOf, {BootstrapMethod::kBca, 200, 0.95, 0});
  EXPECT_EQ(ci.method, BootstrapMethod::kPercentile);
  EXPECT_NE(ci.message.find("BCa undefined"), std::string::npos);
  EXPECT_EQ(ci.low, 1.5);
  EXPECT_EQ(ci.high, 1.5);
}

TEST(Bootstrap, RejectsTooFewResamplesAndBadConfidence) {
  const std::vector<double> x = {1, 2, 3};
  EXPECT_THROW(BootstrapCi(x, MeanOf, {BootstrapMethod::kBca, 10, 0.95, 0}), std::invalid_argument);
  EXPECT_THROW(BootstrapCi(x, MeanOf, {BootstrapMethod::kBca, 1000, 1.5, 0}), std::invalid_argument);
  EXPECT_THROW(BootstrapCi(std::vector<double>{1.0}, MeanOf, {}), std::invalid_argument);
}

}  // namespace
}  // namespace eqbench::stats
