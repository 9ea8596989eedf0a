// End-to-end tests of `eqbench data import` and of `data generate`/`data info` on real channels.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "eqbench/datasets/waveform_io.hpp"
#include "experiment_file.hpp"

namespace {

namespace fs = std::filesystem;

using eqbench::testing::CliResult;

class DataCommandsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("eqbench-data-commands-test-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliResult Run(const std::string& args) const {
    return eqbench::testing::RunCommand(std::string(EQBENCH_CLI) + " " + args, dir_);
  }
  fs::path Path(const std::string& name) const { return dir_ / name; }

  // A scope-like capture: random NRZ at 6400 Mbps, 0.3-0.7 V, sampled every 10 ps, in ns and mV.
  void WriteCapture(const fs::path& file, std::size_t samples) const {
    std::mt19937 rng(7);
    std::ofstream out(file);
    out << "time_ns,v_mV\n";
    int bit = 0;
    for (std::size_t n = 0; n < samples; ++n) {
      if (n % 16 == 0) bit = static_cast<int>(rng() & 1u);  // a 160 ps bit, near the 156.25 ps UI
      out << fmt::format("{},{}\n", 0.01 * static_cast<double>(n), bit ? 700.0 : 300.0);
    }
  }

  static fs::path Channels() { return fs::path(EQBENCH_SHARED_DIR) / "channels"; }

  // A one-method experiment (random search, one seed, DFE-4) on `dataset` (the [dataset] table's
  // lines), trained on unit 1 and scored on unit 2's first `count` windows of 10,000 samples.
  void WriteExperiment(const fs::path& file, const std::string& name, const std::string& dataset, int count) const {
    eqbench::testing::ExperimentFile(name)
        .Budget(20)
        .Dataset(dataset)
        .Windows(count)
        .Split("held-out", {1}, {2})
        .EyeObjective()
        .Method("random", "Random")
        .Write(file);
  }

  // Runs `experiment` into `run` and reports it; returns the report's Markdown.
  std::string RunAndReport(const fs::path& experiment, const std::string& name) const {
    const CliResult run = Run(fmt::format("run {} --out {}", experiment.string(), Path("run").string()));
    EXPECT_EQ(run.status, 0) << run.err;
    const CliResult report =
        Run(fmt::format("report {} --out {} --no-plots", Path("run").string(), Path("tables").string()));
    EXPECT_EQ(report.status, 0) << report.err;
    return eqbench::testing::Slurp(Path("tables") / (name + ".md"));
  }

  fs::path dir_;
};

TEST_F(DataCommandsTest, ImportedCapturesHaveInfoLikeAGeneratedDataset) {
  WriteCapture(Path("scope.csv"), 30000);
  const CliResult imported =
      Run(fmt::format("data import {} --out {}", Path("scope.csv").string(), Path("data").string()));
  ASSERT_EQ(imported.status, 0) << imported.err;
  EXPECT_NE(imported.out.find("1 units, dt 10 ps"), std::string::npos) << imported.out;

  const CliResult info = Run("data info " + Path("data").string() + " --stride 5000 --json");
  ASSERT_EQ(info.status, 0) << info.err;
  const auto j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["source"], "import");
  EXPECT_TRUE(j["preset"].is_null());
  ASSERT_EQ(j["units"].size(), 1u);
  EXPECT_EQ(j["units"][0]["channel_source"], "capture");
  EXPECT_EQ(j["units"][0]["windows"], 5);
  EXPECT_TRUE(j["units"][0]["line_loss_db_at_3p2ghz"].is_null()) << "a capture's channel is unknown";

  const CliResult text = Run("data info " + Path("data").string() + " --stride 5000");
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("imported captures, dt 10 ps"), std::string::npos) << text.out;
}

TEST_F(DataCommandsTest, BadImportsAreOneLineErrorsAndWriteNothing) {
  WriteCapture(Path("scope.csv"), 3000);
  eqbench::WriteNpy(Path("bare.npy"), std::vector<float>(3000, 0.5f));
  const std::string out = " --out " + Path("data").string();
  const std::pair<std::string, std::string> cases[] = {
      {"data import " + Path("nowhere.csv").string() + out, "nowhere.csv: no such file or folder"},
      {"data import " + Path("bare.npy").string() + out, "bare.npy: has no time column"},
      {"data import " + Path("scope.csv").string() + out + " --dt-ps 20", "its time column says dt = 10 ps"},
      {"data import " + Path("scope.csv").string() + out + " --ui-ps 0", "--ui-ps: 0 is outside"},
      {"data import" + out, "CAPTURE is required"},
  };
  for (const auto& [args, what] : cases) {
    eqbench::testing::ExpectOneLineUsageError(Run(args), args, what);
    EXPECT_FALSE(fs::exists(Path("data"))) << args;
  }
}

TEST_F(DataCommandsTest, GenerateFlagsForChannelsAreChecked) {
  const std::string base = "data generate --out " + Path("data").string() + " --samples-per-unit 20000";
  const std::string file = (Channels() / "DPO_4in_Meg7_THRU.s4p").string();
  const std::pair<std::string, std::string> cases[] = {
      {base + " --through sideways", "--through: 'sideways' is not a through path"},
      {base + " --through single-ended", "--through: needs --channel"},
      {base + " --units-per-channel 2", "--units-per-channel: needs --channel"},
      {base + " --channel " + file + " --channel " + file + " --units 3",
       "--units: 3 units do not match 2 --channel files x 1"},
      {base + " --channel " + file + " --units 2 --units-per-channel 3",
       "--units: 2 units do not match 1 --channel files x 3"},
      {base + " --channel " + file + " --units-per-channel 65", "--units-per-channel: must be between 1 and 64"},
      {base + " --channel " + Path("none.s4p").string(), "none.s4p"},
  };
  for (const auto& [args, what] : cases) {
    eqbench::testing::ExpectOneLineUsageError(Run(args), args, what);
    EXPECT_FALSE(fs::exists(Path("data"))) << args;
  }
}

// docs/datasets.md "Use your own capture", start to table: import, an experiment on the folder, run
// and report.
TEST_F(DataCommandsTest, AnImportedDatasetRunsAndReportsLikeAGeneratedOne) {
  WriteCapture(Path("a.csv"), 24000);
  WriteCapture(Path("b.csv"), 24000);
  ASSERT_EQ(Run(fmt::format("data import {} {} --out {}", Path("a.csv").string(), Path("b.csv").string(),
                            Path("data").string()))
                .status,
            0);
  WriteExperiment(Path("mine.toml"), "mine", R"(path = "data")", 2);
  const std::string table = RunAndReport(Path("mine.toml"), "mine");
  EXPECT_NE(table.find("Random"), std::string::npos) << table;
}

// The shared real channels (read in place; skipped when absent): data info shows each unit's loss.
TEST_F(DataCommandsTest, InfoShowsTheLossOfEachChannelUnit) {
  if (!fs::exists(Channels())) GTEST_SKIP() << Channels() << " is absent";
  const CliResult generated =
      Run(fmt::format("data generate --out {} --samples-per-unit 20000 --channel {} --channel {} --units-per-channel 1",
                      Path("data").string(), (Channels() / "DPO_4in_Meg7_THRU.s4p").string(),
                      (Channels() / "peters_01_0605_B12_thru.s4p").string()));
  ASSERT_EQ(generated.status, 0) << generated.err;
  const CliResult info = Run("data info " + Path("data").string() + " --stride 5000 --json");
  ASSERT_EQ(info.status, 0) << info.err;
  const auto units = nlohmann::json::parse(info.out)["units"];
  ASSERT_EQ(units.size(), 2u);
  EXPECT_EQ(units[0]["channel_source"], "DPO_4in_Meg7_THRU.s4p");
  EXPECT_EQ(units[1]["channel_source"], "peters_01_0605_B12_thru.s4p");
  EXPECT_EQ(units[1]["through"], "differential");
  // The channels README: about 2.7 and 9.8 dB of Sdd21 near 3.2 GHz.
  EXPECT_NEAR(units[0]["line_loss_db_at_3p2ghz"].get<double>(), 2.7, 0.5);
  EXPECT_NEAR(units[1]["line_loss_db_at_3p2ghz"].get<double>(), 9.8, 0.5);
  const CliResult text = Run("data info " + Path("data").string() + " --stride 5000");
  EXPECT_NE(text.out.find(fmt::format("{:.2f}", units[1]["line_loss_db_at_3p2ghz"].get<double>())), std::string::npos)
      << text.out;
}

// A real-channel experiment at tiny scale: a generated dataset on two shared channels, training and
// held-out units on different channels, run and reported (skipped when the channels are absent).
TEST_F(DataCommandsTest, ARealChannelExperimentRunsAtTinyScale) {
  if (!fs::exists(Channels())) GTEST_SKIP() << Channels() << " is absent";
  WriteExperiment(Path("real.toml"), "tiny-real",
                  fmt::format(R"(preset = "ddr5-6400"
seed = 1
channels = ["{}", "{}"]
through = "single-ended"
samples_per_unit = 30000)",
                              (Channels() / "DPO_4in_Meg7_THRU.s4p").string(),
                              (Channels() / "peters_01_0605_B1_thru.s4p").string()),
                  1);
  EXPECT_NE(RunAndReport(Path("real.toml"), "tiny-real").find("Random"), std::string::npos);
  // The run generated its dataset on the two files, single-ended, and recorded them per unit.
  const std::string manifest = eqbench::testing::Slurp(Path("run") / "dataset" / "manifest.toml");
  EXPECT_NE(manifest.find("peters_01_0605_B1_thru.s4p"), std::string::npos);
  EXPECT_NE(manifest.find("through = 'single-ended'"), std::string::npos) << manifest;
  // A second run resumes on the dataset the first generated: its units' channel checksums match.
  const CliResult again = Run(fmt::format("run {} --out {}", Path("real.toml").string(), Path("run").string()));
  EXPECT_EQ(again.status, 0) << again.err;
}

}  // namespace
