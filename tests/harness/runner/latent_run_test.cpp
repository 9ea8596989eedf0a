// The latent objective end to end through the CLI: an encoder trained with `eqbench encoder train`
// on the tiny dataset, then every search plugin (grid, random, pso, ga, nlopt, pagmo) run against
// it by `eqbench run`, each trial in its worker and scored by the true eye.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "../cli_run.hpp"
#include "eqbench/datasets/dataset.hpp"
#include "eqbench/store/store.hpp"
#include "tiny_dataset.hpp"

namespace eqbench::runner {
namespace {

namespace fs = std::filesystem;
using eqbench::testing::CliResult;
using eqbench::testing::ExperimentFile;
using testing::FreshTempDir;
using testing::TinyDataset;
using testing::TinyExperimentFile;

// Tiny encoders of one epoch on few windows: what the tests that train them need.
constexpr const char* kOneEpochEncoders = R"([encoder_training]
windows_per_unit = 8
validation_fraction = 0.0
epochs = 1
hidden = 16
latent_dim = 3
)";

class LatentRunTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(FreshTempDir("eqbench-latent-run"));
    model_ = new fs::path(*dir_ / "tiny.model");
    const CliResult trained =
        Cli(fmt::format("encoder train --data {} --out {} --units 1 --windows-per-unit 16 "
                        "--epochs 2 --hidden 16 --latent-dim 3 --batch 16 --seed 4",
                        TinyDataset().dir().string(), model_->string()));
    ASSERT_EQ(trained.status, 0) << trained.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete model_;
  }

  static CliResult Cli(const std::string& args) {
    return eqbench::testing::RunCommand(fmt::format("exec {} {}", EQBENCH_CLI, args), *dir_);
  }

  // Every search plugin on DFE-4 and CTLE+DFE-4 against the latent objective `latent_table` sets
  // up: one window of test unit 2, budget 24.
  static ExperimentFile Experiment(const std::string& latent_table) {
    return TinyExperimentFile("latent")
        .TopLevel("require_plugins = true")
        .Seed(3)
        .Equalizers({"dfe4", "ctle-dfe4"})
        .Budget(24)
        .Objective("latent")
        .Table(latent_table)
        .Method("random", "Random")
        .Method("grid", "Grid", "levels = 2")
        .Method("pso", "PSO", "particles = 6, max_iterations = 4")
        .Method("ga", "GA", "population = 6, patience = 2")
        .Method("nlopt", "NLopt", "",
                R"(variants = [{ label = "DIRECT-L", options = { algorithm = "GN_DIRECT_L" } },
            { label = "BOBYQA", options = { algorithm = "LN_BOBYQA" } }])")
        .Method("pagmo", "pagmo", R"(algorithm = "cmaes")");
  }

  // A DFE-4 experiment on one window of test unit 2, baseline "Random"; the test sets its evaluators.
  static ExperimentFile DfeExperiment(const std::string& name, int repetitions, int budget) {
    return TinyExperimentFile(name).Seed(3).Repetitions(repetitions).Budget(budget);
  }

  static fs::path* dir_;
  static fs::path* model_;
};

fs::path* LatentRunTest::dir_ = nullptr;
fs::path* LatentRunTest::model_ = nullptr;

TEST_F(LatentRunTest, TheTrainedModelAndItsMetrics) {
  EXPECT_TRUE(fs::exists(fs::path(model_->string() + ".metrics.csv")));
  const CliResult asked =
      Cli(fmt::format("latent {} --model {} --json --mc-samples 10", (*dir_ / "w.npy").string(), model_->string()));
  EXPECT_EQ(asked.status, 2);  // no such window file yet
  ASSERT_EQ(Cli(fmt::format("data window {} --unit 2 --offset 0 --out {}", TinyDataset().dir().string(),
                            (*dir_ / "w.npy").string()))
                .status,
            0);
  const CliResult json =
      Cli(fmt::format("latent {} --model {} --json --mc-samples 10", (*dir_ / "w.npy").string(), model_->string()));
  ASSERT_EQ(json.status, 0) << json.err;
  const nlohmann::json out = nlohmann::json::parse(json.out);
  EXPECT_EQ(out["latent_mean"].size(), 3u);
  EXPECT_EQ(out["latent_spread"].size(), 3u);
  EXPECT_GT(out["sigma_unc"].get<double>(), 0.0);
  EXPECT_TRUE(out["distance_to_anchor"].contains("sw2"));
  EXPECT_GE(out["predicted_validity"].get<double>(), 0.0);
  // A window of another length is refused.
  ASSERT_EQ(Cli(fmt::format("data window {} --unit 2 --offset 0 --length 9000 --out {}", TinyDataset().dir().string(),
                            (*dir_ / "short.npy").string()))
                .status,
            0);
  const CliResult short_window =
      Cli(fmt::format("latent {} --model {}", (*dir_ / "short.npy").string(), model_->string()));
  EXPECT_EQ(short_window.status, 2);
  EXPECT_NE(short_window.err.find("9000 samples, the model takes windows of 10000"), std::string::npos)
      << short_window.err;
}

TEST_F(LatentRunTest, EverySearchPluginRunsOnTheLatentObjective) {
  const fs::path experiment =
      Experiment(fmt::format("[evaluators.latent]\nmodel = \"{}\"\nmc_samples = 20", model_->string()))
          .Write(*dir_ / "latent.toml");
  const fs::path out = *dir_ / "run";
  const CliResult run = Cli(fmt::format("run {} --out {} --jobs 2", experiment.string(), out.string()));
  ASSERT_EQ(run.status, 0) << run.out << run.err;
  const store::Store store = store::Store::Open(out / "results.db", store::OpenMode::kReadOnly);
  const std::vector<store::TrialRecord> trials = store.Trials();
  ASSERT_EQ(trials.size(), 14u);  // 7 rows x 2 equalizers
  for (const store::TrialRecord& t : trials) {
    EXPECT_EQ(t.status, store::TrialStatus::kOk) << t.method_label << " " << t.equalizer << ": " << t.error;
    EXPECT_EQ(t.evaluator, "latent");
    EXPECT_EQ(t.scoring_evaluator, "eye");
    EXPECT_GT(t.evaluations, 0);
    EXPECT_LE(t.evaluations, 24);
  }
  const CliResult status = Cli(fmt::format("status {}", out.string()));
  EXPECT_EQ(status.status, 0) << status.err;
}

TEST_F(LatentRunTest, TheRunTrainsItsModelsOnceAndReusesThem) {
  const fs::path experiment = DfeExperiment("trained", 2, 16)
                                  .Objective("latent:small")
                                  .Table("[evaluators.latent]\ntrain = { small = \"ib\" }\nmc_samples = 10")
                                  .Table(kOneEpochEncoders)
                                  .Method("random", "Random")
                                  .Write(*dir_ / "trained.toml");
  const fs::path out = *dir_ / "trained";
  const CliResult first = Cli(fmt::format("run {} --out {}", experiment.string(), out.string()));
  ASSERT_EQ(first.status, 0) << first.out << first.err;
  EXPECT_NE(first.err.find("trained latent model small-tiny (1 epochs)"), std::string::npos) << first.err;
  ASSERT_TRUE(fs::exists(out / "models" / "small-tiny.model"));
  const std::string sha = Sha256OfFile(out / "models" / "small-tiny.model");
  const CliResult again = Cli(fmt::format("run {} --out {}", experiment.string(), out.string()));
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.err.find("latent model small-tiny: reusing the trained file"), std::string::npos) << again.err;
  EXPECT_NE(again.out.find("2 already finished"), std::string::npos) << again.out;
  EXPECT_EQ(Sha256OfFile(out / "models" / "small-tiny.model"), sha);
  const store::Store store = store::Store::Open(out / "results.db", store::OpenMode::kReadOnly);
  for (const store::TrialRecord& t : store.Trials()) EXPECT_EQ(t.status, store::TrialStatus::kOk) << t.error;
}

TEST_F(LatentRunTest, AnotherLatentBackendIsNeverSilentlyReused) {
  // A copy of the LibTorch backend the run's workers load (EQBENCH_LATENT_BACKEND), "rebuilt" below.
  const fs::path backend = *dir_ / "backend" / "libeqbench_latent_torch.so";
  fs::create_directories(backend.parent_path());
  fs::copy_file(fs::path(EQBENCH_CLI).parent_path().parent_path() / "lib" / "libeqbench_latent_torch.so", backend);
  const fs::path experiment =
      DfeExperiment("backend", 1, 8)
          .Objectives({"eye", "latent"})
          .Table(fmt::format("[evaluators.latent]\nmodel = \"{}\"\nstate = \"\"\nmc_samples = 10", model_->string()))
          .Method("random", "Random")
          .Write(*dir_ / "backend.toml");
  const fs::path out = *dir_ / "backend-run";
  const std::string run = fmt::format("EQBENCH_LATENT_BACKEND='{}' exec {} run {} --out {}", backend.string(),
                                      EQBENCH_CLI, experiment.string(), out.string());
  const CliResult first = eqbench::testing::RunCommand(run, *dir_);
  ASSERT_EQ(first.status, 0) << first.err;
  const std::string old_sha = Sha256OfFile(backend);
  const auto backend_of = [&](const std::string& objective) {
    const store::Store store = store::Store::Open(out / "results.db", store::OpenMode::kReadOnly);
    for (const store::TrialRecord& t : store.Trials())
      if (t.evaluator == objective) return t.code.latent_backend_sha256;
    return std::string("no such trial");
  };
  EXPECT_EQ(backend_of("latent"), old_sha);
  EXPECT_EQ(backend_of("eye"), "") << "an eye cell without a state model loads no backend";

  std::ofstream(backend, std::ios::app | std::ios::binary) << '\0';
  const std::string new_sha = Sha256OfFile(backend);
  const CliResult refused = eqbench::testing::RunCommand(run, *dir_);
  EXPECT_EQ(refused.status, 2) << refused.err;
  EXPECT_NE(refused.err.find(fmt::format("row 'Random' (plugin random): 1 finished cell was computed by another latent "
                                         "backend (sha256 {}, now {})",
                                         old_sha.substr(0, 12), new_sha.substr(0, 12))),
            std::string::npos)
      << refused.err;
  const CliResult rerun = eqbench::testing::RunCommand(run + " --rerun-changed", *dir_);
  ASSERT_EQ(rerun.status, 0) << rerun.err;
  EXPECT_NE(rerun.out.find("1 already finished, 1 ok"), std::string::npos) << rerun.out;  // the eye cell is kept
  EXPECT_EQ(backend_of("latent"), new_sha);
}

TEST_F(LatentRunTest, ModelsOfTheSameSettingsAreTrainedOnce) {
  const fs::path experiment = DfeExperiment("twins", 1, 8)
                                  .Objectives({"latent:a", "latent:b"})
                                  .Table("[evaluators.latent]\ntrain = { a = \"ib\", b = \"ib\" }\nmc_samples = 10")
                                  .Table(kOneEpochEncoders)
                                  .Method("random", "Random")
                                  .Write(*dir_ / "twins.toml");
  const fs::path out = *dir_ / "twins";
  const CliResult run = Cli(fmt::format("run {} --out {}", experiment.string(), out.string()));
  ASSERT_EQ(run.status, 0) << run.out << run.err;
  EXPECT_NE(run.err.find("trained latent model a-tiny (1 epochs)"), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find("trained latent model b-tiny"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("latent model b-tiny: reusing the trained file"), std::string::npos) << run.err;
  EXPECT_EQ(Sha256OfFile(out / "models" / "a-tiny.model"), Sha256OfFile(out / "models" / "b-tiny.model"));
}

TEST_F(LatentRunTest, AModelThatDoesNotFitIsRefusedBeforeAnyTrial) {
  const ExperimentFile bad = Experiment("[evaluators.latent]\nmodel = \"missing.model\"");
  const fs::path experiment = bad.Write(*dir_ / "bad.toml");
  const CliResult run = Cli(fmt::format("run {} --out {} --dry-run", experiment.string(), (*dir_ / "bad").string()));
  EXPECT_EQ(run.status, 2);
  const int line = eqbench::testing::LineOf(bad.Text(), "model = \"missing.model\"");
  EXPECT_NE(run.err.find(fmt::format("bad.toml:{}: evaluators.latent.model:", line)), std::string::npos) << run.err;
}

}  // namespace
}  // namespace eqbench::runner
