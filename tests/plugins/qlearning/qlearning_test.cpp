// qlearning: it learns an optimum away from the centre, answers on its level grid, sees the whole
// state unless told to see the mean half, decays ε as the appendix says, and a seed gives the same
// Q networks.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "../rl_common/learning_test_support.hpp"
#include "eqbench/sdk/metrics.hpp"

namespace eqbench::learning_test {
namespace {

const std::string kPlugin = "qlearning";

TEST(QLearning, LearnsAnOptimumAwayFromTheCentre) {
  const SyntheticProblem problem(ProblemKind::kFixedOptimum, 4);  // best (0.25, 0.75, 0.25, 0.75)
  // 100 epochs: ε reaches its floor at epoch 66, from which the kept policy is chosen (at 60 epochs,
  // from epoch 40, two fit seeds of three fell short of half the gap).
  const FittedRun run = FitAndAnswer(kPlugin, {{"epochs", std::int64_t{100}}}, problem, 1, 50);
  ExpectClosesHalfTheGap(run, problem);
  for (const sdk::OptimizeResult& answer : run.answers)
    for (double p : answer.params) EXPECT_NEAR(p * 15.0, std::round(p * 15.0), 1e-12) << "k = 16 levels";
}

// The state every learning row sees by default; the appendix's latent mean alone with state = "mean".
TEST(QLearning, SeesTheWholeStateUnlessToldToSeeTheMeanHalf) { ExpectSeesTheSpreadHalfUnlessStateMean(kPlugin); }

TEST(QLearning, EpsilonFallsLinearlyToItsFloor) {
  const FittedRun run = FitAndAnswer(kPlugin, {{"epochs", std::int64_t{5}}, {"epsilon_epochs", std::int64_t{3}}},
                                     SyntheticProblem(ProblemKind::kFixedOptimum, 2), 2, 2);
  ASSERT_EQ(run.fit_error, "");
  const std::vector<double> epsilon = run.progress.Curve(sdk::metrics::kExplorationEpsilon);
  ASSERT_EQ(epsilon.size(), 5u);
  EXPECT_DOUBLE_EQ(epsilon[0], 0.9);
  EXPECT_NEAR(epsilon[1], 0.9 - 0.8 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(epsilon[3], 0.1);
  EXPECT_DOUBLE_EQ(epsilon[4], 0.1);
}

TEST(QLearning, TheSameSeedGivesTheSamePolicy) {
  ExpectSameSeedSamePolicy(kPlugin, {{"epochs", std::int64_t{3}}}, SyntheticProblem(ProblemKind::kLatentState, 8),
                           {sdk::metrics::kCriticLoss});
}

TEST(QLearning, RecordsItsTrainingCurvesEveryEpoch) {
  ExpectCurves(
      FitAndAnswer(kPlugin, {{"epochs", std::int64_t{3}}}, SyntheticProblem(ProblemKind::kLatentState, 4), 3, 2),
      {sdk::metrics::kCriticLoss, sdk::metrics::kMeanReward, sdk::metrics::kExplorationEpsilon}, 3);
}

}  // namespace
}  // namespace eqbench::learning_test
