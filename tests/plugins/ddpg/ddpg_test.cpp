// ddpg: it learns an optimum away from the centre one parameter at a time, answers every window
// alike as the appendix's state holds no window information (unless observe_window), and a seed
// gives the same actor.
#include <gtest/gtest.h>

#include <string>

#include "../rl_common/learning_test_support.hpp"

namespace eqbench::learning_test {
namespace {

const std::string kPlugin = "ddpg";

TEST(Ddpg, LearnsAnOptimumAwayFromTheCentre) {
  const SyntheticProblem problem(ProblemKind::kFixedOptimum, 4);
  ExpectClosesHalfTheGap(FitAndAnswer(kPlugin, {{"epochs", std::int64_t{80}}}, problem, 1, 50), problem);
}

TEST(Ddpg, AnswersEveryWindowAlikeUnlessItObservesThem) {
  const SyntheticProblem problem(ProblemKind::kLatentState, 4);
  const std::vector<float> one(22, 0.5f), other(22, -1.0f);
  const auto blind = FitAndAnswerStates(kPlugin, {{"epochs", std::int64_t{2}}}, problem, {one, other});
  EXPECT_EQ(blind[0], blind[1]);
  const auto seeing =
      FitAndAnswerStates(kPlugin, {{"epochs", std::int64_t{2}}, {"observe_window", true}}, problem, {one, other});
  EXPECT_NE(seeing[0], seeing[1]);
}

TEST(Ddpg, TheSameSeedGivesTheSamePolicy) {
  ExpectSameSeedSamePolicy(kPlugin, {{"epochs", std::int64_t{3}}, {"observe_window", true}},
                           SyntheticProblem(ProblemKind::kLatentState, 8), {"actor_loss", "critic_loss"});
}

TEST(Ddpg, RecordsItsTrainingCurvesEveryEpoch) {
  const FittedRun run =
      FitAndAnswer(kPlugin, {{"epochs", std::int64_t{3}}}, SyntheticProblem(ProblemKind::kLatentState, 4), 3, 2);
  ExpectCurves(run, {"actor_loss", "critic_loss", "mean_reward"}, 3);
  for (double reward : run.progress.Curve("mean_reward")) EXPECT_TRUE(reward > 0.0 && reward < 100.0) << "100 (1 - BER)";
}

}  // namespace
}  // namespace eqbench::learning_test
