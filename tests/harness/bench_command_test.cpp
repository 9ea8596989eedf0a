// eqbench bench: the documented JSON keys with positive finite times, and one-line errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace {

namespace fs = std::filesystem;

using eqbench::testing::CliResult;

class BenchCommandTest : public eqbench::testing::CliSuite<BenchCommandTest> {
 public:
  static constexpr const char* kScratch = "eqbench-bench-test";
  static CliResult Run(const std::string& args) { return CliSuite::Run("bench " + args); }
};

void ExpectTiming(const nlohmann::json& t, std::size_t samples, const std::string& where) {
  for (const char* key : {"median_us", "min_us", "q1_us", "q3_us", "max_us", "mean_us"}) {
    ASSERT_TRUE(t.contains(key)) << where << " lacks " << key;
    const double v = t.at(key).get<double>();
    EXPECT_TRUE(std::isfinite(v) && v > 0) << where << "." << key << " = " << v;
  }
  EXPECT_LE(t.at("min_us").get<double>(), t.at("median_us").get<double>()) << where;
  EXPECT_LE(t.at("median_us").get<double>(), t.at("max_us").get<double>()) << where;
  EXPECT_LE(t.at("min_us").get<double>(), t.at("mean_us").get<double>()) << where;
  EXPECT_LE(t.at("mean_us").get<double>(), t.at("max_us").get<double>()) << where;
  EXPECT_EQ(t.at("samples").get<std::size_t>(), samples) << where;
}

TEST_F(BenchCommandTest, JsonHoldsTheDocumentedKeysWithPositiveTimes) {
  const CliResult r = Run("--json --methods random --windows 1 --repetitions 2 --budget 20");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);  // stdout is the JSON alone
  EXPECT_EQ(j.at("threads").get<int>(), 1);
  EXPECT_EQ(j.at("repetitions").get<int>(), 2);
  EXPECT_EQ(j.at("equalizer").get<std::string>(), "dfe4");
  EXPECT_TRUE(j.at("model").is_null());

  std::vector<std::string> names;
  for (const nlohmann::json& row : j.at("evaluators")) {
    names.push_back(row.at("name").get<std::string>());
    ExpectTiming(row, 2, names.back());
  }
  EXPECT_EQ(names, (std::vector<std::string>{"eye", "eye-objective"}));  // no model: no latent rows
  EXPECT_NE(r.err.find("latent rows skipped"), std::string::npos) << r.err;

  const nlohmann::json& comparison = j.at("comparison");
  EXPECT_EQ(comparison.at("reference").at("eye_us").get<double>(), 9500.0);
  EXPECT_FALSE(comparison.contains("ours"));  // no proxy measured, no ratio

  ASSERT_EQ(j.at("methods").size(), 1u);
  const nlohmann::json& random = j.at("methods").at(0);
  EXPECT_EQ(random.at("name").get<std::string>(), "random");
  EXPECT_EQ(random.at("kind").get<std::string>(), "search");
  EXPECT_EQ(random.at("evaluations_per_window").get<int>(), 20);
  ExpectTiming(random.at("inference"), 2, "random");  // 1 window x 2 repetitions
}

TEST_F(BenchCommandTest, OutWritesTheSameObject) {
  const fs::path out = *dir_ / "bench.json";
  const CliResult r = Run("--out " + out.string() + " --methods random --windows 2 --repetitions 1 --budget 5");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(eqbench::testing::Slurp(out));
  ExpectTiming(j.at("methods").at(0).at("inference"), 2, "random");
  EXPECT_NE(r.out.find("inference per optimization"), std::string::npos) << r.out;
}

TEST_F(BenchCommandTest, BadFlagsGiveOneLineErrors) {
  ExpectUsageError("--methods no-such-method --windows 1 --repetitions 1", "no-such-method");
  ExpectUsageError("--equalizer dfe8", "--equalizer");
  ExpectUsageError("--repetitions 0", "--repetitions");
  ExpectUsageError("--windows x", "--windows");
  ExpectUsageError("--model " + (*dir_ / "missing.model").string() + " --methods random --windows 1 --repetitions 1",
                   "missing.model");
  ExpectUsageError("--data " + (*dir_ / "no-dataset").string(), "no-dataset");
  ExpectUsageError("--no-such-flag", "--no-such-flag");
}

}  // namespace
