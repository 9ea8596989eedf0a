// ddpg: it learns an optimum away from the centre one parameter at a time, sees the window's whole
// state (and none with the appendix's observe_window = false), and a seed gives the same actor.
#include <gtest/gtest.h>

#include <string>

#include "../rl_common/learning_test_support.hpp"
#include "eqbench/sdk/metrics.hpp"

namespace eqbench::learning_test {
namespace {

const std::string kPlugin = "ddpg";

TEST(Ddpg, LearnsAnOptimumAwayFromTheCentre) {
  const SyntheticProblem problem(ProblemKind::kFixedOptimum, 4);
  ExpectClosesHalfTheGap(FitAndAnswer(kPlugin, {{"epochs", std::int64_t{80}}}, problem, 1, 50), problem);
}

// By default s_j holds the window's whole state, as every learning row's does; the appendix's state
// (observe_window = false) holds none, so every window gets the same answer.
TEST(Ddpg, SeesTheWholeWindowStateUnlessToldOtherwise) {
  ExpectSeesTheSpreadHalfUnlessStateMean(kPlugin);
  const SyntheticProblem problem(ProblemKind::kLatentState, 4);
  const std::vector<float> one(22, 0.5f), other(22, -1.0f);
  const auto blind =
      FitAndAnswerStates(kPlugin, {{"epochs", std::int64_t{2}}, {"observe_window", false}}, problem, {one, other});
  EXPECT_EQ(blind[0], blind[1]);
}

TEST(Ddpg, TheSameSeedGivesTheSamePolicy) {
  ExpectSameSeedSamePolicy(kPlugin, {{"epochs", std::int64_t{3}}}, SyntheticProblem(ProblemKind::kLatentState, 8),
                           {sdk::metrics::kActorLoss, sdk::metrics::kCriticLoss});
}

TEST(Ddpg, RecordsItsTrainingCurvesEveryEpoch) {
  const FittedRun run =
      FitAndAnswer(kPlugin, {{"epochs", std::int64_t{3}}}, SyntheticProblem(ProblemKind::kLatentState, 4), 3, 2);
  ExpectCurves(run, {sdk::metrics::kActorLoss, sdk::metrics::kCriticLoss, sdk::metrics::kMeanReward}, 3);
  for (double reward : run.progress.Curve(sdk::metrics::kMeanReward))
    EXPECT_TRUE(reward > 0.0 && reward < 100.0) << "100 (1 - BER)";
}

}  // namespace
}  // namespace eqbench::learning_test
