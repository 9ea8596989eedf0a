// eqbench stats paired: the documented JSON, against the scipy/R values of the reference vectors
// (shared/reference/stats-vectors.json) with explicit options, the human output and the errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace {

namespace fs = std::filesystem;
using eqbench::testing::CliResult;
using nlohmann::json;

const fs::path kVectors = fs::path(EQBENCH_SHARED_DIR) / "reference" / "stats-vectors.json";

class StatsCommandTest : public eqbench::testing::CliSuite<StatsCommandTest> {
 public:
  static constexpr const char* kScratch = "eqbench-stats-test";
  static CliResult Run(const std::string& args) { return CliSuite::Run("stats paired " + args); }

 protected:
  // Writes one value per line, at full precision, and returns the path.
  static std::string Write(const std::string& name, const std::vector<double>& values, const std::string& header = "") {
    const fs::path path = *dir_ / name;
    std::ofstream out(path);
    if (!header.empty()) out << header << "\n";
    out << std::setprecision(17);
    for (double v : values) out << v << "\n";
    return path.string();
  }
  static std::string WriteText(const std::string& name, const std::string& text) {
    std::ofstream(*dir_ / name) << text;
    return (*dir_ / name).string();
  }
  // The two files of a reference case: x and y, or d and zeros.
  static std::string Files(const json& c) {
    std::vector<double> a =
        c.contains("d") ? c.at("d").get<std::vector<double>>() : c.at("x").get<std::vector<double>>();
    std::vector<double> b = c.contains("d") ? std::vector<double>(a.size(), 0.0) : c.at("y").get<std::vector<double>>();
    return "--a " + Write("a.csv", a) + " --b " + Write("b.csv", b);
  }
  static json Json(const CliResult& r) {
    EXPECT_EQ(r.status, 0) << r.err;
    return json::parse(r.out);
  }
  static void ExpectError(const std::string& args, const std::string& what) {
    eqbench::testing::ExpectOneLineUsageError(Run(args), args, what);
  }
};

::testing::AssertionResult Near(const json& actual, const json& expected, double rel) {
  const double a = actual.is_null() ? NAN : actual.get<double>();
  const double e = expected.get<double>();
  if (a == e || std::abs(a - e) <= rel * std::abs(e)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << std::setprecision(17) << a << " != expected " << e;
}

json Vectors() {
  std::ifstream in(kVectors);
  return in ? json::parse(in) : json();
}

TEST_F(StatsCommandTest, WilcoxonMatchesScipyOnEveryReferenceCaseWithExplicitOptions) {
  const json vectors = Vectors();
  if (vectors.is_null()) GTEST_SKIP() << "no " << kVectors;
  for (const json& c : vectors.at("wilcoxon")) {
    SCOPED_TRACE(c.at("id").get<std::string>());
    const std::string method = c.at("method");
    const json out = Json(Run(Files(c) + " --json --alternative " + c.at("alternative").get<std::string>() +
                              " --zero-method " + c.at("zero_method").get<std::string>() + " --wilcoxon-method " +
                              method + (c.at("correction").get<bool>() ? " --correction" : "")));
    const json& w = out.at("wilcoxon");
    EXPECT_EQ(w.at("statistic"), c.at("expected").at("statistic"));
    EXPECT_TRUE(Near(w.at("p"), c.at("expected").at("p"), method == "approx" ? 1e-12 : 1e-15));
    EXPECT_EQ(w.at("method"), method);
    EXPECT_EQ(w.at("zero_method"), c.at("zero_method"));
    EXPECT_EQ(w.at("correction"), c.at("correction"));
  }
}

TEST_F(StatsCommandTest, TTestMatchesScipyOnEveryReferenceCase) {
  const json vectors = Vectors();
  if (vectors.is_null()) GTEST_SKIP() << "no " << kVectors;
  for (const json& c : vectors.at("paired_t")) {
    SCOPED_TRACE(c.at("id").get<std::string>());
    const json& e = c.at("expected");
    std::ostringstream confidence;
    confidence << std::setprecision(17) << e.at("confidence").get<double>();
    const json out = Json(Run(Files(c) + " --json --alternative " + c.at("alternative").get<std::string>() +
                              " --confidence " + confidence.str()));
    const json& t = out.at("t_test");
    EXPECT_TRUE(Near(t.at("t"), e.at("t"), 1e-12));
    EXPECT_EQ(t.at("df").get<double>(), e.at("df").get<double>());
    EXPECT_TRUE(Near(t.at("p"), e.at("p"), 1e-12));
    // An unbounded limit is null in both.
    EXPECT_EQ(t.at("ci_low").is_null(), e.at("ci_low").is_null());
    EXPECT_EQ(t.at("ci_high").is_null(), e.at("ci_high").is_null());
    if (!e.at("ci_low").is_null()) {
      EXPECT_TRUE(Near(t.at("ci_low"), e.at("ci_low"), 1e-12));
    }
    if (!e.at("ci_high").is_null()) {
      EXPECT_TRUE(Near(t.at("ci_high"), e.at("ci_high"), 1e-12));
    }
    EXPECT_TRUE(Near(out.at("cohens_dz"), json(t.at("t").get<double>() / std::sqrt(out.at("n").get<double>())), 1e-12));
  }
}

TEST_F(StatsCommandTest, JsonHasExactlyTheDocumentedKeys) {
  const json out =
      Json(Run("--a " + Write("a.csv", {1, 2, 3, 4.5}) + " --b " + Write("b.csv", {0.5, 2.75, 1, 1}) + " --json"));
  const auto keys = [](const json& j) {
    std::set<std::string> k;
    for (auto it = j.begin(); it != j.end(); ++it) k.insert(it.key());
    return k;
  };
  EXPECT_EQ(keys(out), (std::set<std::string>{"n", "t_test", "wilcoxon", "cohens_dz"}));
  EXPECT_EQ(keys(out.at("t_test")), (std::set<std::string>{"t", "df", "p", "mean_diff", "ci_low", "ci_high"}));
  EXPECT_EQ(keys(out.at("wilcoxon")),
            (std::set<std::string>{"statistic", "r_plus", "r_minus", "p", "method", "zero_method", "correction"}));
  EXPECT_EQ(out.at("n"), 4);
  EXPECT_EQ(out.at("t_test").at("mean_diff"), 1.3125);  // d = {0.5, -0.75, 2, 3.5}
  EXPECT_EQ(out.at("wilcoxon").at("method"), "exact");  // auto: no ties, no zeros, n <= 50
  EXPECT_EQ(out.at("wilcoxon").at("r_minus"), 2.0);     // -0.75 has rank 2
}

TEST_F(StatsCommandTest, HumanOutputShowsBothTestsTheCiDzAndTheMethod) {
  // R's sleep data: one zero difference and ties, so auto runs the permutation null.
  const std::string a = Write("a.csv", {0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0}, "extra");
  const std::string b = Write("b.csv", {1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4}, "extra");
  const CliResult r = Run("--a " + a + " --b " + b);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* text :
       {"n = 10 pairs", "95% CI [-2.45989, -0.700114]", "t = -4.06213, df = 9, p = 0.00283289", "W = 0 (min(R+, R-))",
        "p = 0.00390625", "permutation, chosen by the auto rule of scipy 1.15", "1 of 10 differences are 0",
        "Cohen's d_z      -1.28456"}) {
    EXPECT_NE(r.out.find(text), std::string::npos) << "'" << text << "' missing in:\n" << r.out;
  }
}

TEST_F(StatsCommandTest, FirstColumnOrTheNamedColumnOfATableWithAHeader) {
  const std::string a = WriteText("ta.csv", "# per unit\nv,w\n1,10\n2,20\n\n4,30\n");
  const std::string b = WriteText("tb.csv", "v;w\n0;0\n0;0\n0;1\n");
  EXPECT_EQ(Json(Run("--a " + a + " --b " + b + " --json")).at("t_test").at("mean_diff"), 7.0 / 3.0);
  EXPECT_EQ(Json(Run("--a " + a + " --b " + b + " --column w --json")).at("t_test").at("mean_diff"), 59.0 / 3.0);
  ExpectError("--a " + a + " --b " + b + " --column z", "ta.csv:2: the header has no column 'z'");
}

TEST_F(StatsCommandTest, ConstantDifferencesAreFlagged) {
  const CliResult r = Run("--a " + Write("a.csv", {2, 3, 4}) + " --b " + Write("b.csv", {1, 2, 3}) + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("warning: t-test: every difference is the same non-zero value"), std::string::npos) << r.err;
  EXPECT_TRUE(json::parse(r.out).at("t_test").at("t").is_null());
}

TEST_F(StatsCommandTest, BadInputIsAOneLineErrorNamingFileAndLine) {
  const std::string three = Write("three.csv", {1, 2, 3});
  ExpectError("--a " + three + " --b " + Write("two.csv", {1, 2}), "three.csv has 3 values and");
  ExpectError("--a " + Write("one.csv", {1}) + " --b " + Write("one_b.csv", {2}), "needs at least 2 pairs, has 1");
  ExpectError("--a " + three + " --b " + WriteText("nan.csv", "1\nnan\n3\n"), "nan.csv:2: nan is not a finite number");
  ExpectError("--a " + three + " --b " + WriteText("word.csv", "1\n2\nabc\n"), "word.csv:3: 'abc' is not a number");
  ExpectError("--a " + three + " --b " + three, "every difference");
  ExpectError("--a " + three + " --b " + three + " --column x", "three.csv:1: --column x needs a header line");
  ExpectError("--a " + three + " --b " + (*dir_ / "missing.csv").string(), "missing.csv");
  ExpectError("--a " + three + " --b " + three + " --zero-method none", "--zero-method: 'none' is not one of");
  ExpectError("--a " + three + " --b " + three + " --wilcoxon-method fast", "--wilcoxon-method");
}

}  // namespace
