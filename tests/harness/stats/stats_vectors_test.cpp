// Every case of shared/reference/stats-vectors.json (cases from the scipy, R, statsmodels and other
// libraries' test suites; conventions in shared/reference/README.md) against eqbench_stats, at the
// README's suggested tolerances, which are tighter than the issue's 1e-9. No case is exempt.
// The Wilcoxon cases' notes also give R's and scipy 1.15's default answers for the same data
// (printed to 10 digits): WilcoxonR and method kAuto are checked against those at 1e-9.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "eqbench/stats/stats.hpp"

namespace eqbench::stats {
namespace {

using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();

const std::filesystem::path kVectors = std::filesystem::path(EQBENCH_SHARED_DIR) / "reference" / "stats-vectors.json";

class StatsVectors : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::ifstream in(kVectors);
    if (in) vectors_ = json::parse(in);
  }
  void SetUp() override {
    if (vectors_.is_null()) GTEST_SKIP() << "no reference vectors at " << kVectors;
  }
  // The cases of one section; their count must be the README's, so none goes unchecked.
  static const json& Section(const char* name, std::size_t expected_count) {
    const json& cases = vectors_.at(name);
    EXPECT_EQ(cases.size(), expected_count) << name;
    return cases;
  }
  static json vectors_;
};
json StatsVectors::vectors_;

// |actual - expected| <= rel |expected|; rel = 0 demands equality.
::testing::AssertionResult Near(double actual, double expected, double rel) {
  if (actual == expected || std::abs(actual - expected) <= rel * std::abs(expected))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << std::setprecision(17) << actual << " != expected " << expected
                                       << " (relative difference " << std::abs(actual - expected) / std::abs(expected)
                                       << ", tolerance " << rel << ")";
}

std::vector<double> Numbers(const json& j) { return j.get<std::vector<double>>(); }

// d = x - y in double, or the case's d.
std::vector<double> Differences(const json& c) {
  if (c.contains("d")) return Numbers(c.at("d"));
  const std::vector<double> x = Numbers(c.at("x"));
  const std::vector<double> y = Numbers(c.at("y"));
  std::vector<double> d(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) d[i] = x[i] - y[i];
  return d;
}

Alternative AlternativeOf(const json& c) { return ParseAlternative(c.at("alternative").get<std::string>()).value(); }

double Bound(const json& j, double unbounded) { return j.is_null() ? unbounded : j.get<double>(); }

TEST_F(StatsVectors, PairedT) {
  for (const json& c : Section("paired_t", 12)) {
    SCOPED_TRACE(c.at("id").get<std::string>());
    const json& e = c.at("expected");
    const double confidence = e.at("confidence");
    const TTestResult r = c.contains("d")
                              ? OneSampleTTest(Numbers(c.at("d")), AlternativeOf(c), confidence)
                              : PairedTTest(Numbers(c.at("x")), Numbers(c.at("y")), AlternativeOf(c), confidence);
    EXPECT_TRUE(Near(r.t, e.at("t"), 1e-12));
    EXPECT_EQ(r.df, e.at("df").get<double>());
    EXPECT_TRUE(Near(r.p, e.at("p"), 1e-12));
    EXPECT_TRUE(Near(r.ci_low, Bound(e.at("ci_low"), -kInf), 1e-12));
    EXPECT_TRUE(Near(r.ci_high, Bound(e.at("ci_high"), kInf), 1e-12));
    EXPECT_FALSE(r.degenerate);
  }
}

TEST_F(StatsVectors, Wilcoxon) {
  for (const json& c : Section("wilcoxon", 53)) {
    SCOPED_TRACE(c.at("id").get<std::string>());
    WilcoxonOptions options;
    options.alternative = AlternativeOf(c);
    options.zero_method = ParseZeroMethod(c.at("zero_method").get<std::string>()).value();
    options.method = ParseWilcoxonMethod(c.at("method").get<std::string>()).value();
    options.correction = c.at("correction");
    const WilcoxonResult r = WilcoxonOfDifferences(Differences(c), options);
    const json& e = c.at("expected");
    EXPECT_EQ(r.statistic, e.at("statistic").get<double>());
    EXPECT_EQ(e.at("statistic_definition").get<std::string>(),
              options.alternative == Alternative::kTwoSided ? "min(R+,R-)" : "R+");
    // Exact and permutation p are dyadic rationals: 1e-15; the normal approximation: 1e-12.
    EXPECT_TRUE(Near(r.p, e.at("p"), options.method == WilcoxonMethod::kApprox ? 1e-12 : 1e-15));
    EXPECT_EQ(r.method, options.method);  // the file uses 'exact' only where it is exact
    EXPECT_EQ(r.z.has_value(), options.method == WilcoxonMethod::kApprox);
    // The notes' "R+ = .., R- = .." for every case.
    std::smatch m;
    const std::string notes = c.at("notes");
    ASSERT_TRUE(std::regex_search(notes, m, std::regex(R"(R\+ = ([0-9.]+), R- = ([0-9.]+))")));
    EXPECT_EQ(r.r_plus, std::stod(m[1]));
    EXPECT_EQ(r.r_minus, std::stod(m[2]));
  }
}

// "Defaults for this alternative: R wilcox.test -> <method>, V = <v>, p = <p>; scipy >= 1.15
// method='auto' -> <method>, p = <p>; ...": R's default and scipy 1.15's auto rule, where given.
TEST_F(StatsVectors, WilcoxonDefaultsOfRAndScipy115) {
  const std::regex r_default(R"(R wilcox\.test -> ([^,]+), V = ([0-9.]+), p = ([0-9.e+-]+);)");
  const std::regex scipy_default(R"(scipy >= 1\.15 method='auto' -> ([^,]+), p = ([0-9.e+-]+);)");
  int checked = 0;
  for (const json& c : vectors_.at("wilcoxon")) {
    const std::string notes = c.at("notes");
    std::smatch rm;
    std::smatch sm;
    if (!std::regex_search(notes, rm, r_default)) continue;
    ASSERT_TRUE(std::regex_search(notes, sm, scipy_default)) << c.at("id");
    SCOPED_TRACE(c.at("id").get<std::string>());
    ++checked;
    const std::vector<double> d = Differences(c);
    const std::vector<double> zeros(d.size(), 0.0);

    WilcoxonROptions r_options;
    r_options.alternative = AlternativeOf(c);
    const WilcoxonResult r = WilcoxonR(d, zeros, r_options);
    EXPECT_EQ(r.statistic, std::stod(rm[2]));
    EXPECT_TRUE(Near(r.p, std::stod(rm[3]), 1e-9));
    EXPECT_EQ(ToString(r.method), rm[1] == "exact" ? "exact" : "approx") << rm[1];
    EXPECT_EQ(r.correction, rm[1] == "normal approximation with continuity correction");

    WilcoxonOptions options;  // scipy's defaults: wilcox, no correction, auto
    options.alternative = AlternativeOf(c);
    const WilcoxonResult s = WilcoxonOfDifferences(d, options);
    EXPECT_TRUE(Near(s.p, std::stod(sm[2]), 1e-9));
    const std::string method = sm[1];
    EXPECT_EQ(ToString(s.method), method == "exhaustive permutation" ? "permutation"
                                  : method == "asymptotic"           ? "approx"
                                                                     : method);
  }
  EXPECT_EQ(checked, 14);
}

TEST_F(StatsVectors, PAdjust) {
  for (const json& c : Section("p_adjust", 12)) {
    SCOPED_TRACE(c.at("id").get<std::string>());
    const std::vector<double> p = Numbers(c.at("p"));
    const std::string method = c.at("method");
    ASSERT_TRUE(method == "bonferroni" || method == "holm");
    const std::vector<double> q = method == "holm" ? HolmAdjust(p) : BonferroniAdjust(p);
    const std::vector<double> e = Numbers(c.at("expected"));
    ASSERT_EQ(q.size(), e.size());
    for (std::size_t i = 0; i < q.size(); ++i) EXPECT_TRUE(Near(q[i], e[i], 1e-15)) << "i = " << i;
  }
}

TEST_F(StatsVectors, LowerTailVarAndCvar) {
  for (const json& c : Section("cvar", 10)) {
    SCOPED_TRACE(c.at("id").get<std::string>());
    ASSERT_EQ(c.at("tail"), "lower");
    const std::vector<double> x = Numbers(c.at("x"));
    const double alpha = c.at("alpha");
    EXPECT_EQ(LowerTailVar(x, alpha), c.at("expected").at("var").get<double>());
    EXPECT_TRUE(Near(LowerTailCvar(x, alpha), c.at("expected").at("cvar"), 1e-14));
  }
}

TEST_F(StatsVectors, CohensDz) {
  for (const json& c : Section("cohens_dz", 6)) {
    SCOPED_TRACE(c.at("id").get<std::string>());
    EXPECT_TRUE(Near(CohensDz(Numbers(c.at("x")), Numbers(c.at("y"))), c.at("expected"), 1e-12));
  }
}

TEST_F(StatsVectors, Pearson) {
  for (const json& c : Section("pearson", 8)) {
    SCOPED_TRACE(c.at("id").get<std::string>());
    const PearsonResult r = Pearson(Numbers(c.at("x")), Numbers(c.at("y")), AlternativeOf(c));
    EXPECT_TRUE(Near(r.r, c.at("expected").at("r"), 1e-12));
    EXPECT_TRUE(Near(r.p, c.at("expected").at("p"), 1e-12));
  }
}

TEST_F(StatsVectors, Silhouette) {
  for (const json& c : Section("silhouette", 3)) {
    SCOPED_TRACE(c.at("id").get<std::string>());
    ASSERT_EQ(c.at("metric"), "euclidean");
    std::vector<double> points;
    std::size_t dim = 0;
    for (const json& p : c.at("points")) {
      dim = p.size();
      for (double v : p) points.push_back(v);
    }
    const std::vector<int> labels = c.at("labels").get<std::vector<int>>();
    const std::vector<double> samples = SilhouetteSamples(points, dim, labels);
    const std::vector<double> e = Numbers(c.at("expected").at("samples"));
    ASSERT_EQ(samples.size(), e.size());
    for (std::size_t i = 0; i < e.size(); ++i) EXPECT_TRUE(Near(samples[i], e[i], 1e-12)) << "i = " << i;
    EXPECT_TRUE(Near(Silhouette(points, dim, labels), c.at("expected").at("score"), 1e-12));
  }
}

}  // namespace
}  // namespace eqbench::stats
