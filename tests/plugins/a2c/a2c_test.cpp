// a2c: it learns a state-dependent optimum from the latent state, sees the whole state unless told
// to see the mean half, a seed gives the same policy, and it records its training curves.
#include <gtest/gtest.h>

#include <string>

#include "../rl_common/learning_test_support.hpp"
#include "eqbench/sdk/metrics.hpp"

namespace eqbench::learning_test {
namespace {

const std::string kPlugin = "a2c";

TEST(A2c, LearnsAStateDependentOptimumFromTheLatentState) {
  const SyntheticProblem problem(ProblemKind::kLatentState, 4);  // its optimum depends on the mean half only
  ExpectClosesHalfTheGap(FitAndAnswer(kPlugin, {{"epochs", std::int64_t{40}}}, problem, 1), problem);
}

// The state every learning row sees by default; the paper's deterministic encoding (the latent mean
// alone) with state = "mean".
TEST(A2c, SeesTheWholeStateUnlessToldToSeeTheMeanHalf) { ExpectSeesTheSpreadHalfUnlessStateMean(kPlugin); }

TEST(A2c, TheSameSeedGivesTheSamePolicy) {
  ExpectSameSeedSamePolicy(kPlugin, {{"epochs", std::int64_t{3}}}, SyntheticProblem(ProblemKind::kLatentState, 8),
                           {sdk::metrics::kActorLoss, sdk::metrics::kCriticLoss});
}

TEST(A2c, RecordsItsTrainingCurvesEveryEpoch) {
  ExpectCurves(
      FitAndAnswer(kPlugin, {{"epochs", std::int64_t{4}}}, SyntheticProblem(ProblemKind::kLatentState, 4), 2, 2),
      {sdk::metrics::kActorLoss, sdk::metrics::kCriticLoss, sdk::metrics::kMeanReward, sdk::metrics::kKlPosteriorPrior},
      4);
}

TEST(A2c, ExposesNoDistributionalVariant) {
  EXPECT_NE(CreationError(kPlugin, {{"critic", std::string("quantile")}}).find("unknown option 'critic'"),
            std::string::npos);
}

}  // namespace
}  // namespace eqbench::learning_test
