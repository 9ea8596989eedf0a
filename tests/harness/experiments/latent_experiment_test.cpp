// [evaluators.latent] in an experiment file: model files checked against the windows, the dataset
// and the splits (file:line errors), latent objectives as a run-matrix dimension, and run_ids
// that change with the model and its settings only for the cells that use them.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

#include <fmt/format.h>

#include "any_plugin.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/experiments/experiment.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "eqbench/latent/encoder_config.hpp"
#include "eqbench/latent/model_file.hpp"
#include "eqbench/latent/training_data.hpp"

namespace eqbench::experiments {
namespace {

namespace fs = std::filesystem;

constexpr const char* kChecksum = "f00dfeed";

class LatentExperimentTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("eqbench-latent-experiment-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
    WriteModel("ib.model", 10000, kChecksum, {1, 2});
    WriteModel("ae.model", 10000, kChecksum, {1, 2}, latent::EncoderKind::kAe);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A model file whose header is real and whose weights are a placeholder: validation reads the
  // header and checks the file whole; it never builds the network.
  void WriteModel(const std::string& name, std::size_t length, const std::string& checksum, std::vector<int> units,
                  latent::EncoderKind kind = latent::EncoderKind::kIb) {
    latent::ModelHeader h;
    h.config.kind = kind;
    h.config.input_length = length;
    h.config.latent_dim = 2;
    h.dataset.checksum = checksum;
    h.dataset.train_units = std::move(units);
    h.geometry = latent::LatentGeometry::FromLatents(std::vector<double>{0, 0, 1, 1}, 2,
                                                     std::vector<unsigned char>{1, 1}, 4, 8, 1);
    h.tensors = {{"w", {2}}};
    latent::WriteModelFile(dir_ / name, h, {static_cast<float>(name.size()), 1.0f});
  }

  static LoadOptions Options() {
    LoadOptions options;
    options.find_plugin = [](std::string_view) -> std::optional<InstalledPlugin> { return PluginWithSchema({}); };
    options.read_dataset_shape = [](const fs::path&) { return DatasetShape{4, 40000, kChecksum}; };
    options.objective_evaluators = {"eye", "latent"};
    return options;
  }

  // objective = ... is line 14; the latent table starts on line 15.
  std::string Text(const std::string& objective, const std::string& latent_table) const {
    return fmt::format(R"(name = "t"
master_seed = 7
repetitions = 2
equalizers = ["dfe4"]
budget = 50
baseline = "Random"
[dataset]
path = "{}"
[[split]]
label = "s"
train_units = [1, 2]
test_units = [3, 4]
[evaluators]
objective = {}
{}
[[method]]
plugin = "random"
label = "Random"
)",
                       dir_.string(), objective, latent_table);
  }

  Experiment Parse(const std::string& text, const LoadOptions& options = Options()) const {
    return ParseExperiment(text, dir_ / "t.toml", options);
  }

  std::string ErrorOf(const std::string& text, const LoadOptions& options = Options()) const {
    try {
      Parse(text, options);
    } catch (const InputError& error) {
      return error.what();
    }
    return "accepted";
  }

  std::string Where(int line) const { return fmt::format("{}:{}: ", (dir_ / "t.toml").string(), line); }

  fs::path dir_;
};

TEST_F(LatentExperimentTest, LatentObjectivesAndTheirModels) {
  const Experiment e = Parse(Text(R"(["eye", "latent", "latent:ae"])", R"([evaluators.latent]
model = "ib.model"
models = { ae = "ae.model" }
reward = "improvement"
mc_samples = 20)"));
  EXPECT_EQ(e.objectives, (std::vector<std::string>{"eye", "latent", "latent:ae"}));
  ASSERT_EQ(e.latent.models.size(), 2u);
  EXPECT_EQ(e.latent.models[0].objective, "latent");
  EXPECT_EQ(e.latent.models[0].path, dir_ / "ib.model");
  EXPECT_EQ(e.latent.models[0].train_units, (std::vector<int>{1, 2}));
  EXPECT_EQ(e.latent.models[0].file_sha256.size(), 64u);
  EXPECT_EQ(e.latent.reward, "improvement");
  EXPECT_EQ(e.latent.distance, "sw2");
  EXPECT_EQ(e.latent.mc_samples, 20);
  EXPECT_DOUBLE_EQ(e.latent.lambda_unc, 0.1);
  // `model` gives the eye-objective cells their state.
  EXPECT_EQ(e.latent.state, "latent");
  EXPECT_EQ(e.latent.ModelOfCell("eye"), &e.latent.models[0]);
  EXPECT_EQ(e.latent.ModelOfCell("latent:ae"), &e.latent.models[1]);
  EXPECT_EQ(BuildRunMatrix(e).size(), 6u);
}

TEST_F(LatentExperimentTest, RunIdsFollowTheModelOnlyWhereItIsUsed) {
  const std::string eye_only = Text(R"("eye")", "");
  const std::string with_models = Text(R"(["eye", "latent:ae"])", R"([evaluators.latent]
models = { ae = "ae.model" })");
  const std::vector<RunCell> plain = BuildRunMatrix(Parse(eye_only));
  const std::vector<RunCell> both = BuildRunMatrix(Parse(with_models));
  // No state model: the eye cells keep the run_ids of a file without [evaluators.latent].
  EXPECT_EQ(both[0].run_id, plain[0].run_id);
  EXPECT_NE(both[2].run_id, plain[0].run_id);
  EXPECT_EQ(both[2].seed, plain[0].seed);  // the objective is not in the seed: paired comparisons
  // Another model file gives the latent cells new run_ids.
  WriteModel("ae.model", 10000, kChecksum, {1}, latent::EncoderKind::kAe);
  const std::vector<RunCell> retrained = BuildRunMatrix(Parse(with_models));
  EXPECT_EQ(retrained[0].run_id, both[0].run_id);
  EXPECT_NE(retrained[2].run_id, both[2].run_id);
  // So do the reward settings.
  const std::vector<RunCell> other_lambda = BuildRunMatrix(Parse(Text(R"(["eye", "latent:ae"])", R"([evaluators.latent]
models = { ae = "ae.model" }
lambda_unc = 0.2)")));
  EXPECT_NE(other_lambda[2].run_id, retrained[2].run_id);
}

TEST_F(LatentExperimentTest, EveryProblemIsRefusedAtItsLine) {
  EXPECT_EQ(ErrorOf(Text(R"("latent")", "")),
            Where(14) + "evaluators.objective: 'latent' needs its model: [evaluators.latent] model = \"FILE\"");
  EXPECT_EQ(ErrorOf(Text(R"("latent:xy")", "[evaluators.latent]\nmodel = \"ib.model\"")),
            Where(14) + "evaluators.objective: 'latent:xy' has no model in [evaluators.latent] (models.xy = \"FILE\")");
  EXPECT_NE(ErrorOf(Text(R"("latent")", "[evaluators.latent]\nmodel = \"missing.model\""))
                .find(Where(16) + "evaluators.latent.model: " + (dir_ / "missing.model").string() + ": cannot open"),
            std::string::npos);
  WriteModel("short.model", 5000, kChecksum, {1});
  EXPECT_EQ(ErrorOf(Text(R"("latent")", "[evaluators.latent]\nmodel = \"short.model\"")),
            Where(16) + "evaluators.latent.model: " + (dir_ / "short.model").string() +
                ": trained on windows of 5000 samples, not 10000");
  WriteModel("other.model", 10000, "cafe", {1});
  EXPECT_NE(
      ErrorOf(Text(R"("latent")", "[evaluators.latent]\nmodel = \"other.model\"")).find("trained on another dataset"),
      std::string::npos);
  WriteModel("leaky.model", 10000, kChecksum, {1, 3});
  EXPECT_EQ(ErrorOf(Text(R"("latent")", "[evaluators.latent]\nmodel = \"leaky.model\"")),
            Where(16) +
                "evaluators.latent.model: the model was trained on unit 3, a test unit of split 's': the proxy "
                "would have seen the windows it is scored on");
  EXPECT_EQ(ErrorOf(Text(R"("latent")", "[evaluators.latent]\nmodel = \"ib.model\"\nreward = \"area\"")),
            Where(17) + "evaluators.latent.reward: 'area' is not one of sw2-unc, improvement");
  EXPECT_NE(ErrorOf(Text(R"("latent")", "[evaluators.latent]\nmodel = \"ib.model\"\ndistance = \"l1\""))
                .find("evaluators.latent.distance: 'l1' is not one of sw2, euclidean"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Text(R"("latent")", "[evaluators.latent]\nmodel = \"ib.model\"\nmc_samples = 1"))
                .find(Where(17) + "evaluators.latent.mc_samples"),
            std::string::npos);
  EXPECT_EQ(ErrorOf(Text(R"("latent")", "[evaluators.latent]\nmodel = \"ib.model\"\nlambda_unc = -1")),
            Where(17) + "evaluators.latent.lambda_unc: must be a finite number >= 0");
  EXPECT_NE(ErrorOf(Text(R"("latent")", "[evaluators.latent]\nmodel = \"ib.model\"\nstate = \"latent:zz\""))
                .find(Where(17) + "evaluators.latent.state: 'latent:zz' is not one of the models"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Text(R"("latent")", "[evaluators.latent]\nmodel = \"ib.model\"\nmodle = 1"))
                .find(Where(17) + "evaluators.latent.modle: unknown key"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Text(R"("latent:a b")", "")).find("a latent objective is 'latent' or 'latent:<model name>'"),
            std::string::npos);
}

TEST_F(LatentExperimentTest, ABuildWithoutTheLatentEvaluatorRefusesIt) {
  LoadOptions options = Options();
  options.objective_evaluators = {"eye"};
  EXPECT_NE(ErrorOf(Text(R"("latent")", "[evaluators.latent]\nmodel = \"ib.model\""), options)
                .find("unknown evaluator 'latent' (known: eye)"),
            std::string::npos);
}

TEST_F(LatentExperimentTest, AStateModelForEyeCellsOnly) {
  const Experiment e = Parse(Text(R"("eye")", R"([evaluators.latent]
models = { ae = "ae.model" }
state = "latent:ae")"));
  ASSERT_NE(e.latent.ModelOfCell("eye"), nullptr);
  EXPECT_EQ(e.latent.ModelOfCell("eye")->objective, "latent:ae");
  const Experiment none = Parse(Text(R"("eye")", "[evaluators.latent]\nmodels = { ae = \"ae.model\" }"));
  EXPECT_EQ(none.latent.ModelOfCell("eye"), nullptr);
}

TEST_F(LatentExperimentTest, ModelsTheRunTrains) {
  const std::string text = Text(R"(["latent:ib", "latent:cae"])", R"([evaluators.latent]
train = { ib = "ib", cae = "cae" })");
  const Experiment e = Parse(text);
  ASSERT_EQ(e.latent.models.size(), 2u);
  ASSERT_NE(e.latent.Find("latent:ib"), nullptr);
  EXPECT_TRUE(e.latent.Find("latent:ib")->trained_by_run());
  EXPECT_EQ(e.latent.Find("latent:cae")->train_kind, "cae");
  EXPECT_EQ(e.latent.Find("latent:ib")->TrainedFile("/run", "s"), fs::path("/run/models/ib-s.model"));
  EXPECT_EQ(e.encoder_training.epochs, 60);
  // The training settings enter the run_ids of the cells that use the models (and a profile may set them).
  const std::string profiled = text +
                               "[encoder_training]\nepochs = 5\n[profile.quick.encoder_training]\nepochs = 2\n"
                               "[profile.full]\n";
  LoadOptions quick = Options();
  quick.profile = "quick";
  LoadOptions full = Options();
  full.profile = "full";
  EXPECT_EQ(Parse(profiled, quick).encoder_training.epochs, 2);
  EXPECT_EQ(Parse(profiled, full).encoder_training.epochs, 5);
  const std::vector<RunCell> a = BuildRunMatrix(Parse(text));
  const std::vector<RunCell> b = BuildRunMatrix(Parse(text + "[encoder_training]\nepochs = 5\n"));
  EXPECT_NE(a[0].run_id, b[0].run_id);
  EXPECT_EQ(ErrorOf(Text(R"("latent:ib")", "[evaluators.latent]\ntrain = { ib = \"vae\" }")),
            Where(16) + "evaluators.latent.train.ib: 'vae' is not an encoder kind (ib, ae, ae-cls, cae)");
  EXPECT_NE(ErrorOf(text + "[encoder_training]\nepoch = 5\n").find("encoder_training.epoch: unknown key"),
            std::string::npos);
  EXPECT_NE(ErrorOf(text + "[encoder_training]\nvalidation_fraction = 0.5\n").find("must be in [0, 0.5)"),
            std::string::npos);
}

// A model of train may have its own input and lambda_area (the paper-literal row of Table III):
// they override [encoder_training] for it alone and enter its cells' run_ids.
TEST_F(LatentExperimentTest, ATrainedModelMayHaveItsOwnInputAndAreaWeight) {
  const std::string text = Text(R"(["latent:ib", "latent:ib-paper"])", R"([evaluators.latent]
train = { ib = "ib", ib-paper = { kind = "ib", input = "raw", lambda_area = 0 } })");
  const Experiment e = Parse(text);
  const LatentModelRef& own = *e.latent.Find("latent:ib-paper");
  EXPECT_EQ(own.train_kind, "ib");
  EXPECT_EQ(e.encoder_training.For(own).input, "raw");
  EXPECT_EQ(e.encoder_training.For(own).lambda_area, 0.0);
  const LatentModelRef& shared = *e.latent.Find("latent:ib");
  EXPECT_EQ(e.encoder_training.For(shared).input, "envelopes");  // the defaults
  EXPECT_EQ(e.encoder_training.For(shared).lambda_area, 1.0);
  // The same cells with ib-paper trained on the shared settings: only its cells change run_id.
  const std::vector<RunCell> own_cells = BuildRunMatrix(e);
  const std::vector<RunCell> shared_cells =
      BuildRunMatrix(Parse(Text(R"(["latent:ib", "latent:ib-paper"])", R"([evaluators.latent]
train = { ib = "ib", ib-paper = "ib" })")));
  ASSERT_EQ(own_cells.size(), shared_cells.size());
  for (std::size_t i = 0; i < own_cells.size(); ++i)
    EXPECT_EQ(own_cells[i].run_id == shared_cells[i].run_id, own_cells[i].objective == "latent:ib") << i;
  EXPECT_EQ(ErrorOf(Text(R"("latent:ib")", "[evaluators.latent]\ntrain = { ib = { input = \"raw\" } }")),
            Where(16) + "evaluators.latent.train.ib.kind: missing: the encoder kind");
  EXPECT_NE(ErrorOf(Text(R"("latent:ib")", "[evaluators.latent]\ntrain = { ib = { kind = \"ib\", input = \"fold\" } }"))
                .find("evaluators.latent.train.ib.input: 'fold' is not one of raw, sorted, envelopes"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Text(R"("latent:ib")", "[evaluators.latent]\ntrain = { ib = { kind = \"ib\", beta = 1 } }"))
                .find("evaluators.latent.train.ib.beta: unknown key"),
            std::string::npos);
}

// The experiment's training defaults are the encoder's (one model, whichever way it is trained).
TEST(EncoderTrainingDefaultsTest, AreTheEncodersDefaults) {
  const EncoderTraining t;
  const latent::EncoderConfig c;
  const latent::WindowSetOptions w;
  EXPECT_EQ(t.input, latent::InputTransformName(c.input));
  EXPECT_EQ(t.lambda_area, c.lambda_area);
  EXPECT_EQ(t.beta, c.beta);
  EXPECT_EQ(t.epochs, c.epochs);
  EXPECT_EQ(static_cast<std::size_t>(t.latent_dim), c.latent_dim);
  EXPECT_EQ(static_cast<std::size_t>(t.hidden), c.hidden1);
  EXPECT_EQ(static_cast<std::size_t>(t.windows_per_unit), w.windows_per_unit);
  EXPECT_EQ(static_cast<std::size_t>(t.equalized_per_window), w.equalized_per_window);
  EXPECT_EQ(t.validation_fraction, w.validation_fraction);
}

TEST(ShippedLatentExperimentTest, TableThreeParsesWithEveryProfile) {
  LoadOptions options = testing::AnyPlugin();
  const fs::path file = fs::path(EQBENCH_SOURCE_DIR) / "harness" / "experiments" / "table3_encoders.toml";
  options.profile = "quick";
  const Experiment quick = LoadExperiment(file, options);
  EXPECT_EQ(quick.objectives,
            (std::vector<std::string>{"latent:ib", "latent:ae", "latent:ae-cls", "latent:cae", "latent:ib-paper"}));
  for (const std::string& objective : quick.objectives) {
    ASSERT_NE(quick.latent.Find(objective), nullptr) << objective;
    if (objective != "latent:ib-paper") {
      EXPECT_EQ("latent:" + quick.latent.Find(objective)->train_kind, objective);
    }
  }
  // The paper's encoder as written: raw samples, no area head.
  const LatentModelRef& paper = *quick.latent.Find("latent:ib-paper");
  EXPECT_EQ(paper.train_kind, "ib");
  EXPECT_EQ(quick.encoder_training.For(paper).input, "raw");
  EXPECT_EQ(quick.encoder_training.For(paper).lambda_area, 0.0);
  EXPECT_EQ(quick.encoder_training.epochs, 30);
  EXPECT_EQ(quick.encoder_training.windows_per_unit, 150);
  EXPECT_EQ(quick.windows.count, 10u);
  options.profile = "standard";  // the encoders as `eqbench encoder train` trains them by default
  const Experiment standard = LoadExperiment(file, options);
  EXPECT_EQ(standard.encoder_training.epochs, 60);
  EXPECT_EQ(standard.encoder_training.windows_per_unit, 500);
  options.profile = "full";
  const Experiment full = LoadExperiment(file, options);
  EXPECT_EQ(full.encoder_training.epochs, 200);
  EXPECT_EQ(BuildRunMatrix(full).size(), 5u * 5u);
}

// [evaluators.deployment]: defaults, every problem at its line, and the run_ids it changes.
TEST_F(LatentExperimentTest, DeploymentKeysAreCheckedAtTheirLineAndEnterTheRunIdOfTheirCells) {
  const std::string latent = "[evaluators.latent]\nmodel = \"ib.model\"\n";  // lines 15-16
  const Experiment defaults = Parse(Text(R"("latent")", latent + "[evaluators.deployment]"));
  ASSERT_TRUE(defaults.deployment.has_value());
  EXPECT_EQ(defaults.deployment->draws, 32);
  EXPECT_FALSE(defaults.deployment->noise_v.has_value());
  EXPECT_FALSE(defaults.deployment->jitter_ps.has_value());
  EXPECT_DOUBLE_EQ(defaults.deployment->threshold_pct, 36.0);
  EXPECT_DOUBLE_EQ(defaults.deployment->high_sigma, 0.02);
  EXPECT_DOUBLE_EQ(defaults.deployment->moderate_sigma, 0.024);
  EXPECT_FALSE(Parse(Text(R"("latent")", latent)).deployment.has_value());

  auto error = [&](const std::string& line) {
    return ErrorOf(Text(R"("latent")", latent + "[evaluators.deployment]\n" + line));
  };
  EXPECT_NE(error("draws = 1").find(Where(18) + "evaluators.deployment.draws"), std::string::npos)
      << error("draws = 1");
  EXPECT_EQ(error("noise_v = -0.5"), Where(18) + "evaluators.deployment.noise_v: -0.5 is not a number in [0, 1]");
  EXPECT_EQ(error("jitter_ps = \"x\"").find(Where(18) + "evaluators.deployment.jitter_ps"), 0u);
  EXPECT_NE(
      error("moderate_sigma = 0.01").find(Where(18) + "evaluators.deployment.moderate_sigma: 0.01 is below high_sigma"),
      std::string::npos);
  EXPECT_NE(error("alpha = 0.1").find(Where(18)), std::string::npos) << error("alpha = 0.1");
  // An eye objective whose cells have no latent model (no state) has no sigma_unc.
  EXPECT_EQ(ErrorOf(Text(R"("eye")", latent + "state = \"\"\n[evaluators.deployment]")),
            Where(18) +
                "evaluators.deployment: needs a latent model for sigma_unc: a latent objective, or "
                "[evaluators.latent] with a state model");

  const std::vector<RunCell> without = BuildRunMatrix(Parse(Text(R"(["eye", "latent"])", latent + "state = \"\"")));
  const std::vector<RunCell> with =
      BuildRunMatrix(Parse(Text(R"(["eye", "latent"])", latent + "state = \"\"\n[evaluators.deployment]")));
  const std::vector<RunCell> other_threshold = BuildRunMatrix(
      Parse(Text(R"(["eye", "latent"])", latent + "state = \"\"\n[evaluators.deployment]\nthreshold_pct = 20")));
  const std::vector<RunCell> other_draws =
      BuildRunMatrix(Parse(Text(R"(["eye", "latent"])", latent + "state = \"\"\n[evaluators.deployment]\ndraws = 8")));
  ASSERT_EQ(with.size(), without.size());
  for (std::size_t i = 0; i < with.size(); ++i) {
    const bool has_model = with[i].objective == "latent";
    EXPECT_EQ(with[i].run_id != without[i].run_id, has_model) << i;  // only cells with a latent model
    EXPECT_EQ(with[i].seed, without[i].seed);
    EXPECT_EQ(other_threshold[i].run_id, with[i].run_id);  // the report's thresholds are not a result
    EXPECT_EQ(other_draws[i].run_id != with[i].run_id, has_model);
  }
}

TEST(ShippedDeploymentExperimentTest, Table9LoadsWithBothProfiles) {
  LoadOptions options = testing::AnyPlugin();
  options.read_dataset_shape = [](const fs::path&) { return DatasetShape{8, 310000, kChecksum}; };
  const fs::path file = fs::path(EQBENCH_SOURCE_DIR) / "harness" / "experiments" / "table9_calibration.toml";
  options.profile = "quick";
  const Experiment quick = LoadExperiment(file, options);
  ASSERT_TRUE(quick.deployment.has_value());
  EXPECT_EQ(quick.deployment->draws, 32);
  EXPECT_EQ(quick.latent.Find("latent:ib")->train_kind, "ib");
  EXPECT_EQ(BuildRunMatrix(quick).size(), 2u);
  options.profile = "full";
  EXPECT_EQ(BuildRunMatrix(LoadExperiment(file, options)).size(), 2u * 5u);
}

}  // namespace
}  // namespace eqbench::experiments
