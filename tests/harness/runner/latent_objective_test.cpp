// The latent objective on a tiny model: its values against the reward's formula, batches, budget
// and uncertainty; trials optimizing it (scored by the true eye) and the tasks' state.
#include "eqbench/runner/latent_objective.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/runner/trial.hpp"
#include "eqbench/runner/window_objectives.hpp"
#include "eqbench/sdk/best_point.hpp"
#include "eqbench/sdk/metrics.hpp"
#include "tiny_model.hpp"

namespace eqbench::runner {
namespace {

using testing::TinyDataset;
using testing::TinyModelFile;

LatentObjectiveOptions WithReward(latent::Reward reward) {
  LatentObjectiveOptions options;
  options.reward = reward;
  return options;
}

const LatentEvaluator& Evaluator(latent::Reward reward = latent::Reward::kDistanceUncertainty) {
  static const latent::LatentModel model = latent::LatentModel::Load(TinyModelFile());
  static const LatentEvaluator sw2(model, WithReward(latent::Reward::kDistanceUncertainty));
  static const LatentEvaluator improvement(model, WithReward(latent::Reward::kImprovement));
  return reward == latent::Reward::kImprovement ? improvement : sw2;
}

std::span<const float> Window() { return TinyDataset().Window(2, 0); }

TEST(LatentObjectiveTest, ValuesFollowThePapersReward) {
  const LatentEvaluator& evaluator = Evaluator();
  LatentObjective objective(Window(), "dfe4", eye::EyeOptions{}, evaluator, 11, 100);
  EXPECT_TRUE(objective.has_uncertainty());
  EXPECT_EQ(objective.dim(), 4u);
  // Taps of 0.5 are no equalization: the value is the raw window's -SW2 - 0.1 sigma_unc.
  const std::vector<double> identity = {0.5, 0.5, 0.5, 0.5};
  double value = 0.0;
  double sigma = 0.0;
  ASSERT_EQ(objective.Evaluate(identity, std::span(&value, 1), std::span(&sigma, 1)), 1u);
  const LatentState& raw = objective.raw_state();
  EXPECT_NEAR(value, -raw.distance - 0.1 * raw.sigma_unc, 1e-6);
  EXPECT_NEAR(sigma, raw.sigma_unc, 1e-6);
  EXPECT_GT(sigma, 0.0);
  // The state is the raw window's latent mean, then its spread, whose norm is sigma_unc.
  ASSERT_EQ(raw.values.size(), 6u);
  double spread_norm = 0.0;
  for (std::size_t k = 3; k < 6; ++k) spread_norm += raw.values[k] * raw.values[k];
  EXPECT_NEAR(std::sqrt(spread_norm), raw.sigma_unc, 1e-5);
  // The same masks give the same state without an objective.
  const LatentState again = ComputeLatentState(evaluator, Window(), 11);
  EXPECT_EQ(again.values, raw.values);
}

TEST(LatentObjectiveTest, AnEqualizedCandidateIsTheDistanceOfItsOwnLatent) {
  const LatentEvaluator& evaluator = Evaluator();
  LatentObjective objective(Window(), "dfe4", eye::EyeOptions{}, evaluator, 11, 100);
  const std::vector<double> params = {0.9, 0.2, 0.6, 0.4};
  double value = 0.0;
  objective.Evaluate(params, std::span(&value, 1));
  // By hand: equalize, encode with the objective's masks, apply the reward.
  equalizers::WindowEqualizer equalizer(Window(), "dfe4", eye::EyeOptions{});
  const std::span<const float> equalized = equalizer.Apply(params);
  const LatentState state = ComputeLatentState(evaluator, equalized, 11);
  EXPECT_NEAR(value, -state.distance - 0.1 * state.sigma_unc, 1e-6);
}

TEST(LatentObjectiveTest, ABatchGivesWhatSingleCandidatesGive) {
  const LatentEvaluator& evaluator = Evaluator();
  LatentObjective batched(Window(), "ctle-dfe4", eye::EyeOptions{}, evaluator, 5, 100);
  LatentObjective single(Window(), "ctle-dfe4", eye::EyeOptions{}, evaluator, 5, 100);
  std::vector<double> points(5 * 8);
  for (std::size_t i = 0; i < points.size(); ++i) points[i] = std::fmod(0.37 * static_cast<double>(i), 1.0);
  std::vector<double> values(5), uncertainty(5);
  batched.Evaluate(points, values, uncertainty);
  for (std::size_t i = 0; i < 5; ++i) {
    double value = 0.0;
    double sigma = 0.0;
    single.Evaluate(std::span<const double>(points).subspan(8 * i, 8), std::span(&value, 1), std::span(&sigma, 1));
    EXPECT_NEAR(values[i], value, 1e-5);
    EXPECT_NEAR(uncertainty[i], sigma, 1e-5);
  }
  EXPECT_EQ(batched.evaluations(), 5u);
}

TEST(LatentObjectiveTest, TheImprovementRewardIsZeroForNoEqualization) {
  LatentObjective objective(Window(), "dfe4", eye::EyeOptions{}, Evaluator(latent::Reward::kImprovement), 11, 3);
  std::vector<double> values(4);
  const std::vector<double> points = {0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.9, 0.1, 0.5, 0.5};
  EXPECT_EQ(objective.Evaluate(points, values), 3u);  // the budget
  EXPECT_NEAR(values[0], 0.0, 1e-6);
  EXPECT_TRUE(objective.budget_spent());
}

TEST(LatentObjectiveTest, AWindowOfAnotherLengthIsRefused) {
  EXPECT_THROW(LatentObjective(TinyDataset().Window(2, 0, 5000), "dfe4", eye::EyeOptions{}, Evaluator(), 1, 10),
               std::invalid_argument);
}

// Random search in batches of 8 that records what the tasks carried.
class StateRecorder final : public sdk::Optimizer {
 public:
  void Fit(sdk::TrainingSet& training, sdk::Progress&) override {
    sdk::Task& task = training.SampleTask(training.rng());
    fit_state_ = std::vector<float>(task.state.begin(), task.state.end());
    fit_uncertainty_ = task.objective.has_uncertainty();
  }
  sdk::OptimizeResult Optimize(sdk::Task& task) override {
    states_.emplace_back(task.state.begin(), task.state.end());
    uncertainty_ = task.objective.has_uncertainty();
    sdk::BestPoint best(task.objective.dim());
    std::vector<double> points(8 * task.objective.dim());
    std::vector<double> values(8);
    while (!task.objective.budget_spent()) {
      for (double& x : points) x = task.rng.Uniform();
      best.Update(points, values, task.objective.Evaluate(points, values));
    }
    return best.Answer(sdk::Status::kBudgetSpent, "best");
  }
  std::vector<float> fit_state_;
  bool fit_uncertainty_ = false;
  std::vector<std::vector<float>> states_;
  bool uncertainty_ = false;
};

TrialSpec LatentSpec(const std::string& objective) {
  TrialLatent latent;
  latent.model = TinyModelFile().string();
  latent.mc_samples = 20;
  return TrialSpec{.equalizer = "dfe4",
                   .objective = objective,
                   .latent = latent,
                   .train_units = {1},
                   .test_units = {2},
                   .windows = {.length = 10000, .stride = 10000, .count = 2},
                   .budget = 16,
                   .seed = 9};
}

TEST(LatentTrialTest, ALatentTrialIsScoredByTheTrueEyeAndGivesEveryTaskItsState) {
  StateRecorder recorder;
  const TrialOutcome outcome = RunTrial(LatentSpec("latent"), TinyDataset(), recorder);
  ASSERT_TRUE(outcome.ok) << outcome.error;
  ASSERT_EQ(outcome.windows.size(), 2u);
  for (const store::WindowRecord& w : outcome.windows)
    EXPECT_EQ(w.raw_area_mv_ps,
              eye::AnalyzeEye(TinyDataset().Window(2, static_cast<std::size_t>(w.offset))).window_area_mv_ps);
  EXPECT_TRUE(recorder.uncertainty_);
  EXPECT_TRUE(recorder.fit_uncertainty_);  // training tasks optimize the same proxy
  EXPECT_EQ(recorder.fit_state_.size(), 6u);
  ASSERT_EQ(recorder.states_.size(), 2u);
  EXPECT_EQ(recorder.states_[0].size(), 6u);
  EXPECT_NE(recorder.states_[0], recorder.states_[1]);
  // The state is the raw window's statistics under the trial's masks for that window.
  const WindowObjectives objectives(LatentSpec("latent"), TinyDataset());
  EXPECT_EQ(objectives.Make(TinyDataset().Window(2, 0), 2, 0).state, recorder.states_[0]);
  // No best-so-far trace of proxy values is stored as eye improvements.
  for (const store::CurvePoint& p : outcome.curve) EXPECT_NE(p.metric, sdk::metrics::kBestSoFarImprovement);
}

TEST(LatentTrialTest, AnEyeTrialWithAModelHasTheStateAndTheEyeObjective) {
  StateRecorder recorder;
  const TrialOutcome outcome = RunTrial(LatentSpec("eye"), TinyDataset(), recorder);
  ASSERT_TRUE(outcome.ok) << outcome.error;
  EXPECT_FALSE(recorder.uncertainty_);
  EXPECT_EQ(recorder.states_[0].size(), 6u);
  TrialSpec plain = LatentSpec("eye");
  plain.latent.reset();
  StateRecorder without;
  ASSERT_TRUE(RunTrial(plain, TinyDataset(), without).ok);
  EXPECT_TRUE(without.states_[0].empty());
}

TEST(LatentTrialTest, TheSameSeedGivesTheSameAnswers) {
  StateRecorder a;
  StateRecorder b;
  TrialOutcome first = RunTrial(LatentSpec("latent"), TinyDataset(), a);
  TrialOutcome second = RunTrial(LatentSpec("latent"), TinyDataset(), b);
  ASSERT_TRUE(first.ok && second.ok);
  for (std::size_t i = 0; i < first.windows.size(); ++i) EXPECT_EQ(first.windows[i].params, second.windows[i].params);
}

TEST(LatentTrialTest, TheSpecTravelsAsJsonAndIsChecked) {
  const TrialSpec spec = LatentSpec("latent");
  EXPECT_EQ(TrialSpec::FromJson(spec.ToJson()).latent, spec.latent);
  TrialSpec no_model = spec;
  no_model.latent.reset();
  std::string error;
  EXPECT_FALSE(no_model.IsValid(&error));
  EXPECT_EQ(error, "objective 'latent' without a latent model");
  TrialSpec other_dataset = spec;
  other_dataset.windows.length = 5000;
  StateRecorder recorder;
  EXPECT_THROW(RunTrial(other_dataset, TinyDataset(), recorder), InputError);
}

}  // namespace
}  // namespace eqbench::runner
