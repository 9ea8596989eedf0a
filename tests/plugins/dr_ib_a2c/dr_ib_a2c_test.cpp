// dr-ib-a2c: it learns a state-dependent optimum from the latent state and from the window
// features when there is no state, its CVaR actor chooses the risk bandit's safe action where the
// mean chooses the risky one,
// every ablation variant fits, a seed gives the same policy, the training curves are recorded,
// and it refuses what it cannot do.
#include <gtest/gtest.h>

#include <string>

#include "../rl_common/learning_test_support.hpp"
#include "eqbench/sdk/metrics.hpp"

namespace eqbench::learning_test {
namespace {

namespace metrics = sdk::metrics;

const std::string kPlugin = "dr-ib-a2c";

sdk::OptionValues Quick(int epochs, sdk::OptionValues more = {}) {
  more["epochs"] = std::int64_t{epochs};
  return more;
}

// 40 epochs without early stopping: the validation CVaR (of the lower tail) can stall for 20
// epochs while the mean still improves.
TEST(DrIbA2c, LearnsAStateDependentOptimumFromTheLatentState) {
  const SyntheticProblem problem(ProblemKind::kLatentState, 4);
  const FittedRun run = FitAndAnswer(kPlugin, Quick(40, {{"patience", std::int64_t{1000}}}), problem, 1);
  ExpectClosesHalfTheGap(run, problem);
  for (const sdk::OptimizeResult& answer : run.answers) {
    EXPECT_EQ(answer.status, sdk::Status::kConverged);
    EXPECT_EQ(answer.evaluations, 1u);  // one evaluation of the answer, for the message
    EXPECT_NE(answer.message.find("latent state"), std::string::npos) << answer.message;
  }
}

TEST(DrIbA2c, LearnsFromTheWindowFeaturesWhenThereIsNoState) {
  const SyntheticProblem problem(ProblemKind::kWindowOnly, 4);
  const FittedRun run = FitAndAnswer(kPlugin, Quick(50), problem, 2);
  ExpectClosesHalfTheGap(run, problem);
  EXPECT_NE(run.answers.front().message.find("window features"), std::string::npos) << run.answers.front().message;
}

// The risk bandit (learning_test_support.hpp): every window has the same state, the safe action
// a = 0.25 returns 0.9..1.1 (mean 1.0, CVaR_0.1 0.91), the risky a = 0.75 a higher mean (1.94) with
// a heavy lower tail (10 % of the windows -5..-3, CVaR_0.1 -4). At dr-ib-a2c's defaults (risk =
// cvar, α = 0.1, the quantile critic) the answer is the safe action; with the mean instead, from
// the quantile critic or from A2C's value critic, the risky one, each within 0.05 (measured within
// 0.003 after 20 epochs). 10 epochs: the critic knows both arms from its warm-up on the random
// calibration episodes, and the policy leaves the centre within a few epochs.
TEST(DrIbA2c, OnTheRiskBanditTheCvarChoosesTheSafeActionAndTheMeanTheRiskyOne) {
  const SyntheticProblem problem(ProblemKind::kRiskBandit, 1);
  const auto answer = [&](sdk::OptionValues options) {
    options["epochs"] = std::int64_t{10};
    const FittedRun run = FitAndAnswer(kPlugin, options, problem, 3, 5);
    EXPECT_EQ(run.fit_error, "");
    return run.answers.empty() ? -1.0 : run.answers.front().params[0];
  };
  EXPECT_NEAR(answer({}), kSafeAction, 0.05);
  EXPECT_NEAR(answer({{"risk", std::string("mean")}, {"early_stopping", std::string("mean")}}), kRiskyAction, 0.05);
  EXPECT_NEAR(
      answer(
          {{"critic", std::string("value")}, {"risk", std::string("mean")}, {"early_stopping", std::string("mean")}}),
      kRiskyAction, 0.05);
}

TEST(DrIbA2c, EveryVariantFitsAndAnswersInTheBox) {
  const SyntheticProblem problem(ProblemKind::kLatentState, 4);
  const double random = RandomPolicyValue(problem, 50);
  const std::vector<sdk::OptionValues> variants{
      {{"critic", std::string("categorical")}},
      {{"critic", std::string("iqn")}},
      {{"critic", std::string("value")}, {"risk", std::string("mean")}},
      {{"risk", std::string("mean-var")}, {"risk_parameter", 0.5}},
      {{"risk", std::string("expectile")}},
      {{"risk", std::string("var")}},
      {{"regularizer", std::string("none")}},
      {{"regularizer", std::string("l2")}},
      {{"regularizer", std::string("dropout")}},
      {{"normalization", std::string("none")}},
      {{"normalization", std::string("batchnorm")}},
      {{"normalization", std::string("layernorm")}},
      {{"action_bound", std::string("clip")}},
      {{"state", std::string("mean")}},
      {{"reward_clip", true}, {"actions_per_task", std::int64_t{4}}},
  };
  for (const sdk::OptionValues& variant : variants) {
    std::string name;
    for (const auto& [key, value] : variant) name += key + "=" + sdk::OptionValueText(value) + " ";
    SCOPED_TRACE(name);
    sdk::OptionValues options = variant;
    options["epochs"] = std::int64_t{6};
    options["episodes_per_epoch"] = std::int64_t{32};
    options["updates_per_epoch"] = std::int64_t{8};
    const FittedRun run = FitAndAnswer(kPlugin, options, problem, 4, 50);
    ASSERT_EQ(run.fit_error, "");
    for (const sdk::OptimizeResult& answer : run.answers) {
      ASSERT_EQ(answer.status, sdk::Status::kConverged) << answer.message;
      for (double p : answer.params) EXPECT_TRUE(p >= 0.0 && p <= 1.0) << p;
    }
    EXPECT_GT(run.mean_value, random);
  }
}

TEST(DrIbA2c, SeesTheWholeStateUnlessToldToSeeTheMeanHalf) { ExpectSeesTheSpreadHalfUnlessStateMean(kPlugin); }

TEST(DrIbA2c, TheSameSeedGivesTheSamePolicy) {
  ExpectSameSeedSamePolicy(kPlugin, Quick(4), SyntheticProblem(ProblemKind::kLatentState, 8),
                           {metrics::kActorLoss, metrics::kCriticLoss, metrics::kValidationCvarImprovement});
}

TEST(DrIbA2c, RecordsItsTrainingCurvesEveryEpoch) {
  const SyntheticProblem problem(ProblemKind::kLatentState, 4);
  const FittedRun run = FitAndAnswer(kPlugin, Quick(5), problem, 7, 5);
  ExpectCurves(run,
               {metrics::kActorLoss, metrics::kCriticLoss, metrics::kMeanReward, metrics::kKlPosteriorPrior,
                metrics::kPolicyLipschitzBound},
               5);
  // Spectral normalization bounds every layer by 1 up to the lag of one power iteration per step.
  for (double bound : run.progress.Curve(metrics::kPolicyLipschitzBound)) EXPECT_LT(bound, 1.2);
  for (double kl : run.progress.Curve(metrics::kKlPosteriorPrior)) EXPECT_GT(kl, 0.0);
}

// Table IV's return KL every epoch; Table VIII's FGSM and certified radius once, after the last epoch.
TEST(DrIbA2c, RecordsReturnKlAndRobustnessAfterFit) {
  const SyntheticProblem problem(ProblemKind::kLatentState, 4);
  const FittedRun spectral = FitAndAnswer(kPlugin, Quick(5, {{"patience", std::int64_t{1000}}}), problem, 7, 5);
  ASSERT_EQ(spectral.fit_error, "");
  ExpectCurves(spectral, {metrics::kReturnKl}, 5);
  for (double kl : spectral.progress.Curve(metrics::kReturnKl)) EXPECT_GE(kl, 0.0);
  ASSERT_EQ(spectral.progress.Curve(metrics::kFgsmImprovement).size(), 1u);
  ASSERT_EQ(spectral.progress.Curve(metrics::kFgsmCleanImprovement).size(), 1u);
  ASSERT_EQ(spectral.progress.Curve(metrics::kCertifiedRadius).size(), 1u);
  // radius = tolerance / Lipschitz bound, and spectral normalization keeps the bound at most about 1
  // (below 1 where a layer's largest singular value already is).
  const double radius = spectral.progress.Curve(metrics::kCertifiedRadius)[0];
  EXPECT_GT(radius, 0.01 / 1.2);
  EXPECT_LT(radius, 1.0);
  // A step against the critic's risk value cannot help on the windows the critic was fitted on by much;
  // with epsilon 0 it changes nothing.
  const FittedRun zero =
      FitAndAnswer(kPlugin, Quick(5, {{"patience", std::int64_t{1000}}, {"robustness_epsilon", 0.0}}), problem, 7, 5);
  EXPECT_EQ(zero.progress.Curve(metrics::kFgsmImprovement)[0], zero.progress.Curve(metrics::kFgsmCleanImprovement)[0]);
  const FittedRun large =
      FitAndAnswer(kPlugin, Quick(5, {{"patience", std::int64_t{1000}}, {"robustness_epsilon", 1.0}}), problem, 7, 5);
  EXPECT_NE(large.progress.Curve(metrics::kFgsmImprovement)[0],
            large.progress.Curve(metrics::kFgsmCleanImprovement)[0]);
  // Without spectral normalization there is no certified radius.
  const FittedRun plain = FitAndAnswer(kPlugin, Quick(3, {{"normalization", std::string("none")}}), problem, 7, 5);
  EXPECT_TRUE(plain.progress.Curve(metrics::kCertifiedRadius).empty());
  EXPECT_EQ(plain.progress.Curve(metrics::kFgsmImprovement).size(), 1u);
  // C51's quantiles have no gradient in the state: no FGSM figure, and the Fit still succeeds.
  const FittedRun categorical =
      FitAndAnswer(kPlugin, Quick(3, {{"critic", std::string("categorical")}}), problem, 7, 5);
  ASSERT_EQ(categorical.fit_error, "");
  EXPECT_TRUE(categorical.progress.Curve(metrics::kFgsmImprovement).empty());
  EXPECT_EQ(categorical.progress.Curve(metrics::kReturnKl).size(), 3u);
}

// The report's return distribution figure: after Fit, N predicted and N empirical return quantiles
// of one training state, each non-decreasing in tau.
TEST(DrIbA2c, RecordsTheReturnDistributionOfAStateAfterFit) {
  const SyntheticProblem problem(ProblemKind::kLatentState, 4);
  const FittedRun run = FitAndAnswer(kPlugin, Quick(3), problem, 7, 5);
  ASSERT_EQ(run.fit_error, "");
  int n = 0;
  const auto level = [&](std::string_view prefix, int i) {  // the curve "<prefix><i>"
    return run.progress.Curve(std::string(prefix) + std::to_string(i));
  };
  while (!level(metrics::kReturnQuantilePrefix, n + 1).empty()) ++n;
  EXPECT_EQ(n, 51);  // the default N
  double predicted = -1e300, empirical = -1e300;
  for (int i = 1; i <= n; ++i) {
    const std::vector<double> p = level(metrics::kReturnQuantilePrefix, i);
    const std::vector<double> q = level(metrics::kEmpiricalReturnQuantilePrefix, i);
    ASSERT_EQ(p.size(), 1u) << i;
    ASSERT_EQ(q.size(), 1u) << i;
    EXPECT_GE(p[0], predicted) << i;
    EXPECT_GE(q[0], empirical) << i;
    predicted = p[0];
    empirical = q[0];
  }
  // Many action draws, not actions_per_task's one: the empirical quantiles spread.
  EXPECT_GT(empirical, level(metrics::kEmpiricalReturnQuantilePrefix, 1)[0]);
}

TEST(DrIbA2c, StopsEarlyWhenTheValidationCvarStalls) {
  const SyntheticProblem problem(ProblemKind::kLatentState, 4);
  // A policy that never changes (learning rate 0) never beats the first epoch that may be kept
  // (min_epochs, 20 by default): the loop stops `patience` epochs later.
  const FittedRun run = FitAndAnswer(
      kPlugin, Quick(100, {{"actor_lr", 0.0}, {"patience", std::int64_t{3}}, {"normalization", std::string("none")}}),
      problem, 8, 5);
  ASSERT_EQ(run.fit_error, "");
  EXPECT_EQ(run.progress.Curve(metrics::kActorLoss).size(), 23u);
  const FittedRun sooner = FitAndAnswer(kPlugin,
                                        Quick(100, {{"actor_lr", 0.0},
                                                    {"patience", std::int64_t{3}},
                                                    {"min_epochs", std::int64_t{2}},
                                                    {"normalization", std::string("none")}}),
                                        problem, 8, 5);
  EXPECT_EQ(sooner.progress.Curve(metrics::kActorLoss).size(), 5u);
}

TEST(DrIbA2c, RefusesWhatItCannotDo) {
  EXPECT_NE(CreationError(kPlugin, {{"critic", std::string("value")}}).find("use risk 'mean'"), std::string::npos);
  EXPECT_NE(CreationError(kPlugin, {{"risk", std::string("expectile")}, {"risk_parameter", 1.0}}).find("tau in (0, 1)"),
            std::string::npos);
  EXPECT_NE(CreationError(kPlugin, {{"risk_parameter", 0.0}}).find("alpha in (0, 1]"), std::string::npos);
  EXPECT_NE(CreationError(kPlugin, {{"normalization", std::string("batchnorm")}, {"batch", std::int64_t{1}}})
                .find("batch >= 2"),
            std::string::npos);
  EXPECT_NE(CreationError(kPlugin, {{"critic", std::string("dqn")}}).find("critic"), std::string::npos);

  const sdk::OptimizeResult unfitted = AnswerUnfitted(kPlugin, SyntheticProblem(ProblemKind::kLatentState, 4));
  EXPECT_EQ(unfitted.status, sdk::Status::kFailed);
  EXPECT_NE(unfitted.message.find("Fit has not run"), std::string::npos) << unfitted.message;
}

TEST(DrIbA2c, RefusesAWindowUnlikeItsTrainingWindows) {
  // Fitted on latent states, asked about a window without one (or with another dimension).
  const SyntheticProblem latent(ProblemKind::kLatentState, 4);
  const FittedRun run = FitAndAnswerOther(kPlugin, Quick(1), latent, SyntheticProblem(ProblemKind::kWindowOnly, 4));
  ASSERT_EQ(run.fit_error, "");
  EXPECT_EQ(run.answers.front().status, sdk::Status::kFailed);
  EXPECT_NE(run.answers.front().message.find("was fitted on a 22-value latent state"), std::string::npos)
      << run.answers.front().message;
  const FittedRun wider = FitAndAnswerOther(kPlugin, Quick(1), latent, SyntheticProblem(ProblemKind::kLatentState, 8));
  EXPECT_NE(wider.answers.front().message.find("fitted for 4 parameters"), std::string::npos)
      << wider.answers.front().message;
}

}  // namespace
}  // namespace eqbench::learning_test
