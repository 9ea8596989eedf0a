// bayesian-a2c: it learns from the full state, uses its spread half, trades value for certainty
// with its mean-variance reward, and a seed gives the same policy.
#include <gtest/gtest.h>

#include <string>

#include "../rl_common/learning_test_support.hpp"
#include "eqbench/sdk/metrics.hpp"

namespace eqbench::learning_test {
namespace {

const std::string kPlugin = "bayesian-a2c";

TEST(BayesianA2c, LearnsAStateDependentOptimum) {
  const SyntheticProblem problem(ProblemKind::kLatentState, 4);
  ExpectClosesHalfTheGap(FitAndAnswer(kPlugin, {{"epochs", std::int64_t{40}}}, problem, 1), problem);
}

TEST(BayesianA2c, SeesTheWholeStateUnlessToldToSeeTheMeanHalf) { ExpectSeesTheSpreadHalfUnlessStateMean(kPlugin); }

// The value peaks at a = 0.8 while its uncertainty grows with a: with λ = 1 / scale the
// mean-variance reward peaks at a = 0.4; a2c, which sees no uncertainty, goes for the value.
TEST(BayesianA2c, TradesValueForCertainty) {
  const SyntheticProblem problem(ProblemKind::kUncertainOptimum, 1);
  const sdk::OptionValues options{{"epochs", std::int64_t{60}}, {"variance_penalty", 1.0 / problem.scale()}};
  const FittedRun bayesian = FitAndAnswer(kPlugin, options, problem, 2, 3);
  const FittedRun plain = FitAndAnswer("a2c", {{"epochs", std::int64_t{60}}}, problem, 2, 3);
  ASSERT_EQ(bayesian.fit_error, "");
  ASSERT_EQ(plain.fit_error, "");
  EXPECT_NEAR(bayesian.answers.front().params[0], 0.4, 0.15) << bayesian.answers.front().message;
  EXPECT_NEAR(plain.answers.front().params[0], 0.8, 0.15) << plain.answers.front().message;
  EXPECT_NE(bayesian.answers.front().message.find("uncertainty"), std::string::npos)
      << bayesian.answers.front().message;
}

TEST(BayesianA2c, TheSameSeedGivesTheSamePolicy) {
  ExpectSameSeedSamePolicy(kPlugin, {{"epochs", std::int64_t{3}}}, SyntheticProblem(ProblemKind::kLatentState, 8),
                           {sdk::metrics::kActorLoss, sdk::metrics::kCriticLoss});
}

}  // namespace
}  // namespace eqbench::learning_test
