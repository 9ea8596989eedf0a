// Unit tests of eqbench_stats beyond the reference vectors: d_av, Sharpe, KL, degenerate and
// invalid input, the exact Wilcoxon tails and the R mode's method choice.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "eqbench/stats/stats.hpp"

namespace eqbench::stats {
namespace {

template <typename F>
std::string InvalidArgumentOf(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no std::invalid_argument)";
}

TEST(EffectSize, DavUsesTheAverageOfTheTwoSds) {
  // sd(a) = 2, sd(b) = 3, d = {2, -2, 3}: mean 1, sd sqrt(7).
  const std::vector<double> a = {2, 4, 6};
  const std::vector<double> b = {0, 6, 3};
  EXPECT_DOUBLE_EQ(CohensDav(a, b), 1.0 / 2.5);
  EXPECT_DOUBLE_EQ(CohensDz(a, b), 1.0 / std::sqrt(7.0));
  EXPECT_DOUBLE_EQ(CohensDav(b, a), -0.4);
}

TEST(EffectSize, DzIsTOverSqrtN) {
  const std::vector<double> a = {3.1, 2.2, 5.0, 4.4, 1.9, 3.3};
  const std::vector<double> b = {2.0, 2.5, 3.9, 4.0, 1.0, 2.1};
  const TTestResult t = PairedTTest(a, b);
  EXPECT_NEAR(CohensDz(a, b), t.t / std::sqrt(6.0), 1e-14);
}

TEST(Descriptive, SharpeMeanAndStd) {
  const std::vector<double> x = {1, 2, 3, 4, 5};
  EXPECT_DOUBLE_EQ(Mean(x), 3.0);
  EXPECT_DOUBLE_EQ(SampleStd(x), std::sqrt(2.5));
  EXPECT_DOUBLE_EQ(SharpeRatio(x), 3.0 / std::sqrt(2.5));
  const std::vector<double> losses = {-1, -2, -3};
  EXPECT_DOUBLE_EQ(SharpeRatio(losses), -2.0);
  const std::vector<double> constant = {0.5, 0.5};
  EXPECT_EQ(SharpeRatio(constant), std::numeric_limits<double>::infinity());
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "at least 2 values, got 1",
                      InvalidArgumentOf([] { SampleStd(std::vector<double>{1.0}); }));
}

TEST(Descriptive, CvarSnapsAlphaTimesNToAnInteger) {
  // 0.07 * 100 is 7.000000000000001 in double; k must be 7, not 8.
  std::vector<double> x(100);
  for (int i = 0; i < 100; ++i) x[i] = i;
  EXPECT_EQ(LowerTailVar(x, 0.07), 6.0);
  EXPECT_DOUBLE_EQ(LowerTailCvar(x, 0.07), 3.0);  // mean of 0..6
  // Fractional tail: alpha n = 2.5 -> (0 + 1 + 0.5 * 2) / 2.5.
  const std::vector<double> y = {4, 0, 3, 2, 1, 5, 6, 7, 8, 9};
  EXPECT_EQ(LowerTailVar(y, 0.25), 2.0);
  EXPECT_DOUBLE_EQ(LowerTailCvar(y, 0.25), 2.0 / 2.5);
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "alpha must be in (0, 1]",
                      InvalidArgumentOf([&] { LowerTailCvar(y, 0.0); }));
}

TEST(Divergence, KlOfNormalizedHistograms) {
  const std::vector<double> p = {1, 1};
  const std::vector<double> q = {1, 3};
  const double expected = 0.5 * std::log(2.0) + 0.5 * std::log(2.0 / 3.0);
  EXPECT_NEAR(KlDivergence(p, q), expected, 1e-15);
  // Counts and probabilities give the same divergence; D(P || P) = 0.
  EXPECT_NEAR(KlDivergence(std::vector<double>{10, 10}, std::vector<double>{25, 75}), expected, 1e-15);
  EXPECT_EQ(KlDivergence(q, q), 0.0);
  // p_i = 0 contributes nothing; q_i = 0 < p_i is infinite unless smoothed.
  EXPECT_NEAR(KlDivergence(std::vector<double>{0, 1}, std::vector<double>{1, 1}), std::log(2.0), 1e-15);
  EXPECT_EQ(KlDivergence(std::vector<double>{1, 1}, std::vector<double>{0, 1}),
            std::numeric_limits<double>::infinity());
  const double smoothed = KlDivergence(std::vector<double>{1, 1}, std::vector<double>{0, 1}, 0.5);
  EXPECT_NEAR(smoothed, 0.5 * std::log(0.5 / 0.25) + 0.5 * std::log(0.5 / 0.75), 1e-15);
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "p[1]", InvalidArgumentOf([] {
                        KlDivergence(std::vector<double>{1, -1}, std::vector<double>{1, 1});
                      }));
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "same, non-zero number of bins", InvalidArgumentOf([] {
                        KlDivergence(std::vector<double>{1}, std::vector<double>{1, 1});
                      }));
}

TEST(InvalidInput, PairedFunctionsNameTheProblem) {
  const std::vector<double> three = {1, 2, 3};
  const std::vector<double> two = {1, 2};
  const std::vector<double> one = {1};
  const std::vector<double> with_nan = {1, std::nan(""), 3};
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "different lengths (a has 3 values, b has 2)",
                      InvalidArgumentOf([&] { PairedTTest(three, two); }));
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "at least 2 pairs, got 1",
                      InvalidArgumentOf([&] { PairedTTest(one, one); }));
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "b[1] is NaN", InvalidArgumentOf([&] { Wilcoxon(three, with_nan, {}); }));
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "a[1] is NaN", InvalidArgumentOf([&] { CohensDz(with_nan, three); }));
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "at least 3 pairs", InvalidArgumentOf([&] { Pearson(two, two); }));
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "y is constant", InvalidArgumentOf([&] {
                        Pearson(three, std::vector<double>{2, 2, 2});
                      }));
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "confidence must be in (0, 1)",
                      InvalidArgumentOf([&] { PairedTTest(three, three, Alternative::kTwoSided, 1.0); }));
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "p[1] = 1.5", InvalidArgumentOf([] {
                        HolmAdjust(std::vector<double>{0.1, 1.5});
                      }));
}

TEST(TTest, ConstantDifferencesAreFlagged) {
  const std::vector<double> a = {1, 2, 3};
  const TTestResult zero = PairedTTest(a, a);
  EXPECT_TRUE(zero.degenerate);
  EXPECT_TRUE(std::isnan(zero.t));
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "every difference is 0", zero.message);
  const std::vector<double> b = {0, 1, 2};
  const TTestResult shifted = PairedTTest(a, b, Alternative::kGreater);
  EXPECT_TRUE(shifted.degenerate);
  EXPECT_EQ(shifted.t, std::numeric_limits<double>::infinity());
  EXPECT_EQ(shifted.p, 0.0);
  EXPECT_EQ(shifted.ci_low, 1.0);
}

TEST(Wilcoxon, AllZeroDifferencesAreFlaggedWithPOne) {
  const std::vector<double> a = {1, 2, 3, 4};
  for (ZeroMethod zm : {ZeroMethod::kWilcox, ZeroMethod::kPratt, ZeroMethod::kZsplit}) {
    for (WilcoxonMethod m : {WilcoxonMethod::kAuto, WilcoxonMethod::kExact, WilcoxonMethod::kApprox}) {
      const WilcoxonResult r = Wilcoxon(a, a, {Alternative::kGreater, zm, m, true});
      EXPECT_TRUE(r.degenerate);
      EXPECT_EQ(r.p, 1.0);
      EXPECT_PRED_FORMAT2(::testing::IsSubstring, "every difference is 0", r.message);
    }
  }
  EXPECT_TRUE(WilcoxonR(a, a, {}).degenerate);
}

TEST(Wilcoxon, ExactWithTiesRunsTheConditionalNullAndSaysSo) {
  const std::vector<double> d = {1, 1, 2, 3, -4, 5};
  const WilcoxonResult exact =
      WilcoxonOfDifferences(d, {Alternative::kTwoSided, ZeroMethod::kWilcox, WilcoxonMethod::kExact, false});
  const WilcoxonResult permutation =
      WilcoxonOfDifferences(d, {Alternative::kTwoSided, ZeroMethod::kWilcox, WilcoxonMethod::kPermutation, false});
  EXPECT_EQ(exact.method, WilcoxonMethod::kPermutation);
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "tied |d|", exact.message);
  EXPECT_EQ(exact.p, permutation.p);
  // By enumeration: R+ = 1.5+1.5+3+4+6 = 16 of 21; patterns with R+ >= 16 (R- <= 5).
  EXPECT_EQ(exact.r_plus, 16.0);
  EXPECT_EQ(exact.statistic, 5.0);
}

TEST(Wilcoxon, ExactTailsAreSymmetricAndSumToMoreThanOne) {
  // n = 8, no ties: P(R+ <= r) + P(R+ >= r) = 1 + P(R+ = r); the two-sided p is clipped to 1.
  const std::vector<double> d = {1, -2, 3, -4, 5, -6, 7, 8};
  const auto p = [&](Alternative alt) {
    return WilcoxonOfDifferences(d, {alt, ZeroMethod::kWilcox, WilcoxonMethod::kExact, false}).p;
  };
  EXPECT_GT(p(Alternative::kLess) + p(Alternative::kGreater), 1.0);
  std::vector<double> mirrored = d;
  for (double& v : mirrored) v = -v;
  EXPECT_EQ(WilcoxonOfDifferences(mirrored, {Alternative::kLess, ZeroMethod::kWilcox, WilcoxonMethod::kExact, false}).p,
            p(Alternative::kGreater));
  // The smallest two-sided exact p at n = 8 (all positive): 2 / 2^8 = 0.0078125.
  const std::vector<double> positive = {1, 2, 3, 4, 5, 6, 7, 8};
  EXPECT_EQ(WilcoxonOfDifferences(positive, {}).p, 0.0078125);
}

TEST(Wilcoxon, TooManyDifferencesForCounting) {
  std::vector<double> d(64);
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = static_cast<double>(i + 1);
  EXPECT_PRED_FORMAT2(
      ::testing::IsSubstring, "at most 63 non-zero differences, got 64", InvalidArgumentOf([&] {
        WilcoxonOfDifferences(d, {Alternative::kTwoSided, ZeroMethod::kWilcox, WilcoxonMethod::kExact, false});
      }));
  EXPECT_EQ(WilcoxonOfDifferences(d, {}).method, WilcoxonMethod::kApprox);  // auto: n > 50
}

TEST(Wilcoxon, RModeChoosesLikeWilcoxTest) {
  const std::vector<double> zeros(6, 0.0);
  const std::vector<double> distinct = {1, -2, 3, 4, 5, 6};
  const WilcoxonResult exact = WilcoxonR(distinct, zeros, {});
  EXPECT_EQ(exact.method, WilcoxonMethod::kExact);
  EXPECT_EQ(exact.statistic, 19.0);  // V = R+
  EXPECT_FALSE(exact.correction);
  const std::vector<double> with_zero = {1, -2, 3, 4, 5, 0};
  const WilcoxonResult approx = WilcoxonR(with_zero, zeros, {Alternative::kTwoSided, true, true});
  EXPECT_EQ(approx.method, WilcoxonMethod::kApprox);  // exact = TRUE still falls back with zeros
  EXPECT_TRUE(approx.correction);
  EXPECT_EQ(approx.n_ranked, 5u);
  const WilcoxonResult forced = WilcoxonR(distinct, zeros, {Alternative::kTwoSided, false, false});
  EXPECT_EQ(forced.method, WilcoxonMethod::kApprox);
  EXPECT_FALSE(forced.correction);
}

TEST(Names, RoundTrip) {
  for (Alternative a : {Alternative::kTwoSided, Alternative::kLess, Alternative::kGreater}) {
    EXPECT_EQ(ParseAlternative(ToString(a)), a);
  }
  for (ZeroMethod z : {ZeroMethod::kWilcox, ZeroMethod::kPratt, ZeroMethod::kZsplit})
    EXPECT_EQ(ParseZeroMethod(ToString(z)), z);
  for (WilcoxonMethod m :
       {WilcoxonMethod::kAuto, WilcoxonMethod::kExact, WilcoxonMethod::kPermutation, WilcoxonMethod::kApprox}) {
    EXPECT_EQ(ParseWilcoxonMethod(ToString(m)), m);
  }
  EXPECT_FALSE(ParseAlternative("two.sided").has_value());
}

TEST(Silhouette, RejectsOneClusterAndBadShapes) {
  const std::vector<double> points = {0, 0, 1, 1, 2, 2};
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "distinct labels, got 1", InvalidArgumentOf([&] {
                        Silhouette(points, 2, std::vector<int>{1, 1, 1});
                      }));
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, "do not make 3 points of dimension 4", InvalidArgumentOf([&] {
                        Silhouette(points, 4, std::vector<int>{1, 2, 1});
                      }));
}

}  // namespace
}  // namespace eqbench::stats
