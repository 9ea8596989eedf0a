// End-to-end tests of build/bin/eqbench: the documented JSON, exit statuses, and one-line errors.
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "eqbench/datasets/waveform_io.hpp"

namespace {

namespace fs = std::filesystem;

using eqbench::testing::CliResult;
using eqbench::testing::Slurp;

class CliTest : public eqbench::testing::CliSuite<CliTest> {
 public:
  static constexpr const char* kScratch = "eqbench-cli-test";

 protected:
  static void SetUpTestSuite() {
    CliSuite::SetUpTestSuite();
    // One small dataset shared by the tests (2 units of 40,000 samples).
    const CliResult r = Run("data generate --out " + (*dir_ / "data").string() + " --units 2 --samples-per-unit 40000");
    ASSERT_EQ(r.status, 0) << r.err;
  }
  static std::string Data() { return (*dir_ / "data").string(); }
};

TEST_F(CliTest, DataInfoJsonDescribesEveryUnit) {
  const CliResult r = Run("data info " + Data() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["units"].size(), 2u);
  for (const auto& u : j["units"]) {
    EXPECT_EQ(u["samples"], 40000);
    EXPECT_EQ(u["windows"], 31);  // offsets 0, 1000, ..., 30000
    EXPECT_EQ(u["valid"].get<int>() + u["invalid"].get<int>(), 31);
    EXPECT_GT(u["median_raw_area_mv_ps"].get<double>(), 0.0);
  }
  EXPECT_EQ(j["checksum"].get<std::string>().size(), 64u);
}

TEST_F(CliTest, WindowThenEyeThenEqualize) {
  const fs::path window = Path("w.npy");
  ASSERT_EQ(Run("data window " + Data() + " --unit 2 --offset 500 --out " + window.string()).status, 0);
  const eqbench::Waveform w = eqbench::ReadWaveform(window);
  ASSERT_EQ(w.samples_v.size(), 10000u);

  const CliResult eye = Run("eye " + window.string() + " --json");
  ASSERT_EQ(eye.status, 0) << eye.err;
  const auto e = nlohmann::json::parse(eye.out);
  for (const char* key : {"window_area_mv_ps", "mask_pass", "eye_height_mv", "eye_width_ps", "vref_mv", "center_ps"})
    EXPECT_TRUE(e.contains(key)) << key;
  EXPECT_GT(e["window_area_mv_ps"].get<double>(), 0.0);
  EXPECT_GE(e["center_ps"].get<double>(), 0.0);
  EXPECT_LT(e["center_ps"].get<double>(), 156.25);

  // t = 0.5 everywhere: no equalization, the same area.
  const fs::path same = Path("same.npy");
  const CliResult neutral =
      Run("equalize " + window.string() + " --eq dfe4 --params 0.5,0.5,0.5,0.5 --out " + same.string() + " --json");
  ASSERT_EQ(neutral.status, 0) << neutral.err;
  const auto n = nlohmann::json::parse(neutral.out);
  EXPECT_DOUBLE_EQ(n["equalized_area_mv_ps"].get<double>(), e["window_area_mv_ps"].get<double>());
  EXPECT_DOUBLE_EQ(n["improvement_percent"].get<double>(), 0.0);
  EXPECT_EQ(eqbench::ReadWaveform(same).samples_v, w.samples_v);

  const CliResult ctle = Run("equalize " + window.string() + " --eq ctle-dfe4 --params 1,0,0,1,0.6,0.5,0.5,0.5 --out " +
                             Path("ctle.npy").string() + " --json");
  ASSERT_EQ(ctle.status, 0) << ctle.err;
  const auto c = nlohmann::json::parse(ctle.out);
  const double raw = c["raw_area_mv_ps"], eq = c["equalized_area_mv_ps"];
  EXPECT_NEAR(c["improvement_percent"].get<double>(), 100.0 * (eq - raw) / raw, 1e-9);
}

TEST_F(CliTest, EyeReadsCsvWithItsOwnTimeBase) {
  ASSERT_EQ(Run("data window " + Data() + " --unit 1 --offset 0 --out " + Path("w1.npy").string()).status, 0);
  const eqbench::Waveform w = eqbench::ReadWaveform(Path("w1.npy"));
  std::ofstream csv(Path("w1.csv"));
  csv << "time_ps,volts\n";
  for (std::size_t i = 0; i < w.samples_v.size(); ++i) csv << i * 10 << "," << w.samples_v[i] << "\n";
  csv.close();
  const auto from_npy = nlohmann::json::parse(Run("eye " + Path("w1.npy").string() + " --json").out);
  const auto from_csv = nlohmann::json::parse(Run("eye " + Path("w1.csv").string() + " --json").out);
  EXPECT_NEAR(from_csv["window_area_mv_ps"].get<double>(), from_npy["window_area_mv_ps"].get<double>(),
              1e-3 * from_npy["window_area_mv_ps"].get<double>());
  ExpectUsageError("eye " + Path("w1.csv").string() + " --dt-ps 5", "contradicts");
}

TEST_F(CliTest, EyeReportWritesJsonAndPng) {
  const fs::path out = Path("report");
  const CliResult r = Run("eye-report " + Data() + " --unit 2 --offset 0 --levels 3 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(out / "eye_report.json"));
  EXPECT_EQ(j["params"].size(), 4u);
  EXPECT_EQ(j["search"]["evaluations"], 81);
  EXPECT_GE(j["equalized_area_mv_ps"].get<double>(), j["raw_area_mv_ps"].get<double>());  // the grid holds 0.5^4
  const std::string png = Slurp(out / "eye_report.png");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
}

TEST_F(CliTest, BadInputGetsOneLineAndExitTwo) {
  const std::string w = Path("wbad.npy").string();
  ASSERT_EQ(Run("data window " + Data() + " --unit 1 --offset 0 --out " + w).status, 0);
  ExpectUsageError("eye " + Path("missing.npy").string(), "missing.npy");
  ExpectUsageError("eye " + w + " --ui-ps 0", "--ui-ps = 0 is outside [1, 100000] ps");
  ExpectUsageError("eye " + w + " --dt-ps -1", "dt");
  ExpectUsageError("equalize " + w + " --eq dfe4 --params 0.5,0.5,0.5 --out " + Path("x.npy").string(), "expected 4");
  ExpectUsageError("equalize " + w + " --eq dfe4 --params 0.5,0.5,0.5,1.5 --out " + Path("x.npy").string(),
                   "outside [0, 1]");
  ExpectUsageError("equalize " + w + " --eq dfe4 --params 0.5,a,0.5,0.5 --out " + Path("x.npy").string(),
                   "not a number");
  ExpectUsageError("equalize " + w + " --eq ffe9 --params 0.5 --out " + Path("x.npy").string(), "ffe9");
  ExpectUsageError(
      "equalize " + w + " --eq dfe4 --params 0.5,0.5,0.5,0.5 --dfe-mode magic --out " + Path("x.npy").string(),
      "magic");
  EXPECT_FALSE(fs::exists(Path("x.npy")));
  ExpectUsageError("data generate --out " + Data(), "not an empty folder");
  ExpectUsageError("data generate --out " + Path("d2").string() + " --preset ddr4", "--preset");
  ExpectUsageError("data generate --out " + Path("d3").string() + " --units 0", "--units");
  ExpectUsageError("data generate --out " + Path("d4").string() + " --channel " + Path("nope.s4p").string(),
                   "nope.s4p");
  EXPECT_FALSE(fs::exists(Path("d4")));
  ExpectUsageError("data info " + Path("nowhere").string(), "nowhere");
  ExpectUsageError("data window " + Data() + " --unit 3 --offset 0 --out " + Path("y.npy").string(), "unit 3");
  ExpectUsageError("data window " + Data() + " --unit 1 --offset 35000 --out " + Path("y.npy").string(),
                   "does not fit");
  ExpectUsageError("frobnicate", "frobnicate");

  // A window shorter than two UIs.
  eqbench::WriteNpy(Path("short.npy"), std::vector<float>(20, 0.5f));
  ExpectUsageError("eye " + Path("short.npy").string(), "short.npy");
  // NaN inside a waveform: refused with its position.
  std::vector<float> nan_wave(1000, 0.1f);
  nan_wave[417] = std::nanf("");
  eqbench::WriteNpy(Path("nan.npy"), nan_wave);
  ExpectUsageError("eye " + Path("nan.npy").string(), "417");
}

TEST_F(CliTest, ABareCommandPointsToHelp) {
  const CliResult bare = Run("");
  eqbench::testing::ExpectOneLineUsageError(bare, "(no arguments)", "usage: eqbench COMMAND [OPTIONS]");
  EXPECT_NE(bare.err.find("'eqbench --help' explains them"), std::string::npos) << bare.err;
  EXPECT_NE(bare.err.find("data, eye, equalize, eye-report, run"), std::string::npos) << bare.err;
  EXPECT_EQ(bare.err.find("worker"), std::string::npos) << "the internal worker is not offered: " << bare.err;
  const CliResult data = Run("data");
  eqbench::testing::ExpectOneLineUsageError(data, "data",
                                            "usage: eqbench data COMMAND [OPTIONS], COMMAND one of "
                                            "generate, import, info, window; 'eqbench data --help'");
}

TEST_F(CliTest, RangeErrorsStateTheRangeAndNegativeCountsAreRefused) {
  ExpectUsageError("data generate --out " + Path("g1").string() + " --samples-per-unit -5",
                   "--samples-per-unit: Value -5 not in range 33 to 67108864");
  ExpectUsageError("data generate --out " + Path("g1").string() + " --samples-per-unit 100000000",
                   "not in range 33 to 67108864");
  ExpectUsageError("data generate --out " + Path("g1").string() + " --units 65", "--units: must be between 1 and 64");
  EXPECT_FALSE(fs::exists(Path("g1")));
  // Unsigned flags that strtoull would wrap to 2^64 - 3.
  ExpectUsageError("data info " + Data() + " --stride -3", "--stride: '-3' is negative");
  ExpectUsageError("data window " + Data() + " --unit 1 --offset -1 --out " + Path("n.npy").string(),
                   "--offset: '-1' is negative");
  EXPECT_FALSE(fs::exists(Path("n.npy")));
  ExpectUsageError("latent " + Path("none.npy").string() + " --model none.pt --mc-samples 1",
                   "--mc-samples: 1 passes is outside [2, 100000]");
  ExpectUsageError("latent " + Path("none.npy").string() + " --model none.pt --mc-samples 1000000",
                   "--mc-samples: 1000000 passes is outside [2, 100000]");
  // Fields of the encoder's options are named by their flags.
  const std::string train = "encoder train --data " + Data() + " --out " + Path("m.pt").string() + " --units 1,2";
  ExpectUsageError(train + " --latent-dim 2000", "--latent-dim: 2000 is not in [1, 1024]");
  ExpectUsageError(train + " --equalized-per-window 20", "--equalized-per-window: 20 is outside [0, 16]");
}

TEST_F(CliTest, HelpAndVersionExitZero) {
  EXPECT_EQ(Run("--help").status, 0);
  EXPECT_EQ(Run("--version").status, 0);
  EXPECT_EQ(Run("data generate --help").status, 0);
}

}  // namespace
