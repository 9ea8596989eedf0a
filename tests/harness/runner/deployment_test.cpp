// Per-window deployment scoring: the draws' lower-tail statistics on hand-made numbers, the
// re-drawn windows, the scorer on a tiny latent model, and a trial that stores a row per window.
#include "eqbench/runner/deployment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "eqbench/runner/trial.hpp"
#include "eqbench/runner/window_objectives.hpp"
#include "tiny_model.hpp"

namespace eqbench::runner {
namespace {

using testing::TinyDataset;
using testing::TinyModelFile;

TEST(DeploymentDrawsTest, LowerTailStatisticsOfHandMadeNumbers) {
  // 20 draws 1..20: alpha n = 1 (CVaR_0.05 = the worst) and 2 (CVaR_0.1 = mean of the two worst).
  std::vector<double> draws(20);
  std::iota(draws.begin(), draws.end(), 1.0);
  std::swap(draws[0], draws[13]);  // order does not matter
  const DrawSummary s = SummarizeDraws(draws);
  EXPECT_DOUBLE_EQ(*s.cvar05, 1.0);
  EXPECT_DOUBLE_EQ(*s.cvar10, 1.5);
  EXPECT_DOUBLE_EQ(*s.worst, 1.0);
  EXPECT_DOUBLE_EQ(*s.mean, 10.5);
  // 30 draws: alpha n = 1.5 and 3; the fractional tail weighs the boundary draw by half.
  std::vector<double> thirty(30);
  std::iota(thirty.begin(), thirty.end(), 0.0);
  const DrawSummary t = SummarizeDraws(thirty);
  EXPECT_NEAR(*t.cvar05, (0.0 + 0.5 * 1.0) / 1.5, 1e-12);
  EXPECT_NEAR(*t.cvar10, (0.0 + 1.0 + 2.0) / 3.0, 1e-12);
  EXPECT_FALSE(SummarizeDraws({}).cvar05.has_value());
}

TEST(DeploymentDrawsTest, RedrawAddsTheNoiseAndDelaysByTheJitter) {
  const std::span<const float> window = TinyDataset().Window(2, 0);
  std::vector<float> out;
  Rng quiet(1);
  RedrawWindow(window, 10.0, 156.25, {}, quiet, out);
  EXPECT_TRUE(std::equal(out.begin(), out.end(), window.begin()));  // no perturbation: the window

  Rng noisy(2);
  RedrawWindow(window, 10.0, 156.25, {.noise_v = 0.01}, noisy, out);
  double sum = 0.0;
  double squares = 0.0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double d = out[i] - window[i];
    sum += d;
    squares += d * d;
  }
  const double n = static_cast<double>(out.size());
  EXPECT_NEAR(sum / n, 0.0, 5e-4);
  EXPECT_NEAR(std::sqrt(squares / n), 0.01, 5e-4);

  Rng jittered(3);
  RedrawWindow(window, 10.0, 156.25, {.jitter_ps = 3.0}, jittered, out);
  double moved = 0.0;
  for (std::size_t i = 0; i < out.size(); ++i) moved = std::max(moved, std::abs(double(out[i]) - window[i]));
  EXPECT_GT(moved, 1e-3);  // a delay moves the edges
  std::vector<float> again;
  Rng same(3);
  RedrawWindow(window, 10.0, 156.25, {.jitter_ps = 3.0}, same, again);
  EXPECT_EQ(out, again);  // the seed decides the draw
}

TrialSpec DeploymentSpec() {
  TrialLatent latent;
  latent.model = TinyModelFile().string();
  latent.mc_samples = 20;
  return TrialSpec{.equalizer = "dfe4",
                   .objective = "latent",
                   .latent = latent,
                   .train_units = {},
                   .test_units = {2},
                   .windows = {.length = 10000, .stride = 10000, .count = 2},
                   .budget = 4,
                   .seed = 9,
                   .deployment = TrialDeployment{.draws = 8}};
}

// Answers every window with the same parameters.
class FixedAnswer final : public sdk::Optimizer {
 public:
  sdk::OptimizeResult Optimize(sdk::Task& task) override {
    return {.params = std::vector<double>(task.objective.dim(), 0.5), .status = sdk::Status::kConverged};
  }
};

TEST(DeploymentTrialTest, EveryWindowGetsARowThatTheScorerReproduces) {
  FixedAnswer answer;
  const TrialSpec spec = DeploymentSpec();
  const TrialOutcome outcome = RunTrial(spec, TinyDataset(), answer);
  ASSERT_TRUE(outcome.ok) << outcome.error;
  ASSERT_EQ(outcome.deployment.size(), outcome.windows.size());
  const WindowObjectives objectives(spec, TinyDataset());
  DeploymentScorer scorer(*spec.deployment, TinyDataset(), *objectives.latent(), spec.equalizer,
                          EyeOptionsOf(TinyDataset()));
  for (std::size_t i = 0; i < outcome.windows.size(); ++i) {
    const store::DeploymentRecord& row = outcome.deployment[i];
    const store::WindowRecord& w = outcome.windows[i];
    EXPECT_EQ(row.unit, w.unit);
    EXPECT_EQ(row.offset, w.offset);
    EXPECT_EQ(row.draws, 8);
    EXPECT_GT(row.sigma_unc, 0.0);
    std::string problem;
    EXPECT_TRUE(row.IsValid(&problem)) << problem;
    const std::span<const float> window = TinyDataset().Window(2, static_cast<std::size_t>(w.offset));
    const store::DeploymentRecord again = scorer.Score(window, 2, w.offset, w.params, objectives.MaskSeed(2, w.offset),
                                                       StreamSeed(spec.seed, 2, w.offset));
    EXPECT_EQ(again, row);
    if (row.scored_draws > 0) {
      EXPECT_LE(*row.worst_percent, *row.cvar05_percent);
      EXPECT_LE(*row.cvar05_percent, *row.cvar10_percent);
      EXPECT_LE(*row.cvar10_percent, *row.mean_percent);
    }
  }
  // The unit's own generator noise and jitter are the defaults; keys replace them.
  const ChannelParams& unit2 = *TinyDataset().manifest().units[1].params;
  EXPECT_DOUBLE_EQ(scorer.PerturbationOf(2).noise_v, 1e-3 * unit2.noise_mv);
  EXPECT_DOUBLE_EQ(scorer.PerturbationOf(2).jitter_ps, unit2.rj_ps);
  TrialDeployment fixed{.draws = 8, .noise_v = 0.002, .jitter_ps = 0.5};
  const DeploymentScorer keyed(fixed, TinyDataset(), *objectives.latent(), spec.equalizer, EyeOptionsOf(TinyDataset()));
  EXPECT_DOUBLE_EQ(keyed.PerturbationOf(2).noise_v, 0.002);
  EXPECT_DOUBLE_EQ(keyed.PerturbationOf(2).jitter_ps, 0.5);
}

TEST(DeploymentTrialTest, TheSpecTravelsAsJsonAndNeedsAModel) {
  TrialSpec spec = DeploymentSpec();
  spec.deployment->noise_v = 0.003;
  EXPECT_EQ(TrialSpec::FromJson(spec.ToJson()).deployment, spec.deployment);
  FixedAnswer answer;
  TrialOutcome outcome = RunTrial(DeploymentSpec(), TinyDataset(), answer);
  ASSERT_TRUE(outcome.ok) << outcome.error;
  EXPECT_EQ(TrialOutcome::FromJson(outcome.ToJson()).deployment, outcome.deployment);
  spec.latent.reset();
  spec.objective = "eye";
  std::string error;
  EXPECT_FALSE(spec.IsValid(&error));
  EXPECT_EQ(error, "deployment: needs a latent model (sigma_unc)");
}

}  // namespace
}  // namespace eqbench::runner
