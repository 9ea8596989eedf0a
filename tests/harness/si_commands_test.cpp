// The signal-integrity figures from the command line: `data info --plots` (every unit's channel,
// the Touchstone file named by --channel) and `eye-report` (its unit's channel, the bathtub, the
// taps in mV), and their one-line errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace {

namespace fs = std::filesystem;

using eqbench::testing::CliResult;
using eqbench::testing::Slurp;

const fs::path kSharedChannels = fs::path(EQBENCH_SHARED_DIR) / "channels";
const std::string kThrough = "DPO_4in_Meg7_THRU.s4p";

class SiCommandsTest : public eqbench::testing::CliSuite<SiCommandsTest> {
 public:
  static constexpr const char* kScratch = "eqbench-si-commands-test";

 protected:
  static void SetUpTestSuite() {
    CliSuite::SetUpTestSuite();
    ASSERT_EQ(Run("data generate --out " + Path("data").string() + " --units 2 --samples-per-unit 12000").status, 0);
    if (fs::exists(kSharedChannels / kThrough)) {
      ASSERT_EQ(Run("data generate --out " + Path("real").string() + " --units 1 --samples-per-unit 12000 --channel " +
                    (kSharedChannels / kThrough).string())
                    .status,
                0);
    }
  }
  static bool HasRealChannel() { return fs::exists(Path("real")); }
};

TEST_F(SiCommandsTest, DataInfoPlotsDrawsEveryUnitsChannel) {
  const fs::path out = Path("channels");
  const CliResult r = Run("data info " + Path("data").string() + " --stride 5000 --plots " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* file : {"channel_unit1.gp", "channel_unit1_pulse.dat", "channel_unit1_loss.dat", "channel_unit2.gp",
                           "channel_unit2_cursors.dat", "index.md"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  EXPECT_NE(r.out.find("channel_unit2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("loss@3.2GHz"), std::string::npos) << "the table is still printed";
  // With --json the listing goes to stderr, so stdout stays one JSON object.
  const CliResult json = Run("data info " + Path("data").string() + " --stride 5000 --json --plots " + out.string());
  ASSERT_EQ(json.status, 0) << json.err;
  EXPECT_TRUE(nlohmann::json::accept(json.out)) << json.out;
  EXPECT_NE(json.err.find("channel_unit1"), std::string::npos) << json.err;
}

TEST_F(SiCommandsTest, DataInfoPlotsOfATouchstoneDatasetNeedsItsFile) {
  if (!HasRealChannel()) GTEST_SKIP() << kSharedChannels << " is absent";
  const std::string info =
      "data info " + Path("real").string() + " --stride 5000 --plots " + Path("real-plots").string();
  ExpectUsageError(info, "--channel: unit 1 was generated on the Touchstone file " + kThrough);
  ExpectUsageError(info + " --channel " + (kSharedChannels / "peters_01_0605_B12_thru.s4p").string(),
                   "is not " + kThrough);
  ExpectUsageError(info + " --channel " + Path("nothing.s4p").string(), "--channel: ");
  const CliResult r = Run(info + " --channel " + (kSharedChannels / kThrough).string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(Path("real-plots") / "channel_unit1_loss.dat"));
  EXPECT_NE(Slurp(Path("real-plots") / "channel_unit1.gp").find("Sdd21"), std::string::npos);
}

TEST_F(SiCommandsTest, EyeReportDrawsTheBathtubTheChannelAndPrintsTapsInMillivolts) {
  const fs::path out = Path("report");
  const CliResult r = Run("eye-report " + Path("data").string() + " --unit 2 --levels 3 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* file : {"eye_report.json", "eye_report.png", "bathtub.gp", "bathtub_0_columns.dat",
                           "bathtub_1_levels.dat", "channel_unit2.gp", "index.md"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  const auto j = nlohmann::json::parse(Slurp(out / "eye_report.json"));
  ASSERT_EQ(j["params_physical"].size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& row = j["params_physical"][i];
    EXPECT_EQ(row["unit"], "mV");
    EXPECT_EQ(row["normalized"], j["params"][i]);
    // t = 0.5 is no tap; above it a positive one, below a negative one.
    const double t = row["normalized"].get<double>(), mv = row["value"].get<double>();
    EXPECT_EQ(mv > 0.0, t > 0.5) << i;
    EXPECT_EQ(mv == 0.0, t == 0.5) << i;
  }
  // The channel's own post-cursors as taps: h1 of a lossy line is positive and the largest.
  ASSERT_EQ(j["zero_forcing_taps_mv"].size(), 4u);
  EXPECT_GT(j["zero_forcing_taps_mv"][0].get<double>(), 1.0);
  for (std::size_t i = 1; i < 4; ++i)
    EXPECT_LT(std::abs(j["zero_forcing_taps_mv"][i].get<double>()), j["zero_forcing_taps_mv"][0].get<double>());
  EXPECT_NE(r.out.find("zero-forcing"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" mV "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bathtub"), std::string::npos) << r.out;
}

TEST_F(SiCommandsTest, EyeReportOfATouchstoneDatasetSaysWhyItsChannelIsMissing) {
  if (!HasRealChannel()) GTEST_SKIP() << kSharedChannels << " is absent";
  const std::string report = "eye-report " + Path("real").string() + " --levels 3 --out ";
  const CliResult r = Run(report + Path("real-report").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("not drawn: channel_unit1: --channel"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(Path("real-report") / "bathtub.gp"));
  const CliResult with =
      Run(report + Path("real-report2").string() + " --channel " + (kSharedChannels / kThrough).string());
  ASSERT_EQ(with.status, 0) << with.err;
  EXPECT_TRUE(fs::exists(Path("real-report2") / "channel_unit1_pulse.dat"));
  ExpectUsageError(report + Path("real-report3").string() + " --channel " +
                       (kSharedChannels / "peters_01_0605_B12_thru.s4p").string(),
                   "is not " + kThrough);
}

TEST_F(SiCommandsTest, BadPlotFlagsGetOneLine) {
  ExpectUsageError("data info " + Path("data").string() + " --channel x.s4p", "--channel: only with --plots");
  ExpectUsageError("data info " + Path("data").string() + " --stride 5000 --plots /proc/eqbench-cannot",
                   "/proc/eqbench-cannot");
}

}  // namespace
