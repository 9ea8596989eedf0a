// A trial in process: every evaluation window optimized and scored with the true eye, answers
// checked, faults of the optimizer turned into a failed trial, the same seed the same results.
#include "eqbench/runner/trial.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/runner/eye_objective.hpp"
#include "eqbench/sdk/best_point.hpp"
#include "eqbench/sdk/metrics.hpp"
#include "tiny_dataset.hpp"

namespace eqbench::runner {
namespace {

using testing::TinyDataset;

// Random search through the objective in batches of 8, with a hook that can spoil the answer.
class TestSearch final : public sdk::Optimizer {
 public:
  explicit TestSearch(std::function<void(std::vector<double>&)> spoil = {}) : spoil_(std::move(spoil)) {}

  void Fit(sdk::TrainingSet& training, sdk::Progress& progress) override {
    sdk::Task& task = training.SampleTask(training.rng());
    fit_windows_ += task.window_v.size() == 10000 ? 1 : 0;
    task.objective.EvaluateOne(std::vector<double>(task.objective.dim(), 0.5));  // Fit's cost is counted
    fit_input_matches_ = task.input_v.size() == task.window_v.size();
    // A curve whose values come from the fit stream: equal for equal seeds only.
    for (std::int64_t epoch = 0; epoch < 3; ++epoch) progress.Record(curve_metric_, epoch, training.rng().Uniform());
    progress.Record("diverged_loss", 0, std::numeric_limits<double>::quiet_NaN());
  }

  sdk::OptimizeResult Optimize(sdk::Task& task) override {
    sdk::BestPoint best(task.objective.dim());
    std::vector<double> points(8 * task.objective.dim());
    std::vector<double> values(8);
    while (!task.objective.budget_spent()) {
      for (double& x : points) x = task.rng.Uniform();
      best.Update(points, values, task.objective.Evaluate(points, values));
    }
    std::vector<double> answer = best.point();
    last_input_ = task.input_v;
    if (spoil_) spoil_(answer);
    return {answer, sdk::Status::kBudgetSpent, 0, "best"};
  }

  int fit_windows() const { return fit_windows_; }
  bool fit_input_matches() const { return fit_input_matches_; }
  std::span<const float> last_input() const { return last_input_; }
  std::string curve_metric_ = "episode_return";

 private:
  bool fit_input_matches_ = false;
  std::span<const float> last_input_;
  std::function<void(std::vector<double>&)> spoil_;
  int fit_windows_ = 0;
};

TrialSpec TinySpec(std::string equalizer = "dfe4") {
  return TrialSpec{.equalizer = std::move(equalizer),
                   .objective = "eye",
                   .latent = std::nullopt,
                   .train_units = {1},
                   .test_units = {2},
                   .windows = {.length = 10000, .stride = 10000, .count = 2},
                   .budget = 20,
                   .seed = 42};
}

TEST(TrialTest, ScoresEveryWindowWithTheTrueEye) {
  TestSearch search;
  const TrialOutcome outcome = RunTrial(TinySpec(), TinyDataset(), search);
  ASSERT_TRUE(outcome.ok) << outcome.error;
  EXPECT_EQ(search.fit_windows(), 1);
  ASSERT_EQ(outcome.windows.size(), 2u);
  EXPECT_EQ(outcome.evaluations, 41) << "two windows' budgets and the one evaluation of Fit";
  for (std::size_t i = 0; i < outcome.windows.size(); ++i) {
    const store::WindowRecord& w = outcome.windows[i];
    EXPECT_EQ(w.unit, 2);
    EXPECT_EQ(w.offset, static_cast<std::int64_t>(10000 * i));
    const eye::EyeResult raw = eye::AnalyzeEye(TinyDataset().Window(2, 10000 * i));
    EXPECT_EQ(w.raw_area_mv_ps, raw.window_area_mv_ps);
    EXPECT_EQ(w.raw_mask_pass, raw.mask_pass);
    EXPECT_EQ(w.improvement_percent, eye::ImprovementPercent(w.raw_area_mv_ps, w.equalized_area_mv_ps));
    EXPECT_TRUE(std::isfinite(w.equalized_area_mv_ps));
    EXPECT_EQ(w.params.size(), 4u);
    EXPECT_EQ(w.evaluations, 20);
    EXPECT_GT(w.time_us, 0.0);
  }
}

TEST(TrialTest, SameSeedSameResultsAnotherSeedOtherAnswers) {
  TestSearch a;
  TestSearch b;
  TestSearch c;
  TrialSpec other = TinySpec("ctle-dfe4");
  TrialOutcome first = RunTrial(TinySpec("ctle-dfe4"), TinyDataset(), a);
  TrialOutcome second = RunTrial(TinySpec("ctle-dfe4"), TinyDataset(), b);
  other.seed = 43;
  const TrialOutcome third = RunTrial(other, TinyDataset(), c);
  ASSERT_TRUE(first.ok && second.ok && third.ok);
  for (std::size_t i = 0; i < first.windows.size(); ++i) {
    first.windows[i].time_us = second.windows[i].time_us = 0.0;
    EXPECT_EQ(first.windows[i], second.windows[i]);
    EXPECT_NE(first.windows[i].params, third.windows[i].params);
  }
  EXPECT_EQ(first.windows[0].params.size(), 8u);
  // Each window has its own stream: the two windows' answers differ.
  EXPECT_NE(first.windows[0].params, first.windows[1].params);
}

void ExpectFailure(std::function<void(std::vector<double>&)> spoil, const std::string& reason) {
  TestSearch search(std::move(spoil));
  const TrialOutcome outcome = RunTrial(TinySpec(), TinyDataset(), search);
  EXPECT_FALSE(outcome.ok);
  EXPECT_NE(outcome.error.find("unit 2 window at 0: "), std::string::npos) << outcome.error;
  EXPECT_NE(outcome.error.find(reason), std::string::npos) << outcome.error;
  EXPECT_TRUE(outcome.windows.empty());
}

TEST(TrialTest, ANanAnswerFailsTheTrial) {
  ExpectFailure([](std::vector<double>& p) { p[2] = std::numeric_limits<double>::quiet_NaN(); },
                "answer value 2 is nan, not in [0, 1]");
}

TEST(TrialTest, AnAnswerOutsideTheBoxFailsTheTrial) {
  ExpectFailure([](std::vector<double>& p) { p[0] = 1.5; }, "answer value 0 is 1.5, not in [0, 1]");
}

TEST(TrialTest, AnAnswerOfTheWrongLengthFailsTheTrial) {
  ExpectFailure([](std::vector<double>& p) { p.pop_back(); }, "the answer has 3 values, the equalizer takes 4");
}

TEST(TrialTest, AnExceptionFailsTheTrialWithItsMessage) {
  ExpectFailure([](std::vector<double>&) { throw std::runtime_error("out of ideas"); }, "Optimize threw: out of ideas");
}

TEST(TrialTest, FitGetsTheTrialsStreamAndItsCurveIsKept) {
  TestSearch a, b, c;
  const TrialOutcome first = RunTrial(TinySpec(), TinyDataset(), a);
  const TrialOutcome again = RunTrial(TinySpec(), TinyDataset(), b);
  TrialSpec other_seed = TinySpec();
  other_seed.seed = 43;
  const TrialOutcome other = RunTrial(other_seed, TinyDataset(), c);
  ASSERT_TRUE(first.ok) << first.error;
  EXPECT_TRUE(a.fit_input_matches());
  ASSERT_EQ(first.curve.size(), 4u + 20u) << "the fit's curve, then the best-so-far trace of the budget's evaluations";
  EXPECT_EQ(first.curve[2].metric, "episode_return");
  EXPECT_EQ(first.curve[2].step, 2);
  EXPECT_TRUE(std::isnan(first.curve[3].value));
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(first.curve[i].value, again.curve[i].value);
    EXPECT_NE(first.curve[i].value, other.curve[i].value);
  }
}

TEST(TrialTest, EveryEvaluationLeavesAPointOfTheBestSoFarCurve) {
  TestSearch search;
  const TrialOutcome outcome = RunTrial(TinySpec(), TinyDataset(), search);
  ASSERT_TRUE(outcome.ok) << outcome.error;
  std::vector<store::CurvePoint> trace;
  for (const store::CurvePoint& point : outcome.curve)
    if (point.metric == sdk::metrics::kBestSoFarImprovement) trace.push_back(point);
  ASSERT_EQ(trace.size(), 20u);
  for (std::size_t k = 0; k < trace.size(); ++k) {
    EXPECT_EQ(trace[k].step, static_cast<std::int64_t>(k + 1));
    if (k > 0) {
      EXPECT_GE(trace[k].value, trace[k - 1].value) << "a best so far never falls";
    }
  }
  // The search answers its best point, so the trace ends at the mean scored improvement.
  double sum = 0.0;
  for (const store::WindowRecord& w : outcome.windows) sum += *w.improvement_percent;
  EXPECT_DOUBLE_EQ(trace.back().value, sum / outcome.windows.size());
  // Each window keeps its own trace: it rises, and ends at the area of the answer (its best point).
  for (const store::WindowRecord& w : outcome.windows) {
    ASSERT_FALSE(w.best_so_far.empty());
    std::string invalid;
    EXPECT_TRUE(w.IsValid(&invalid)) << invalid;
    EXPECT_EQ(w.best_so_far.front().evaluation, 1);
    EXPECT_LE(w.best_so_far.back().evaluation, w.evaluations);
    EXPECT_EQ(w.best_so_far.back().best_area_mv_ps, w.equalized_area_mv_ps);
  }
}

TEST(TrialTest, TasksCarryTheTransmittedWindow) {
  TestSearch search;
  ASSERT_TRUE(RunTrial(TinySpec(), TinyDataset(), search).ok);
  // The last window optimized is unit 2 at offset 10000.
  const std::span<const float> expected = TinyDataset().d_i(2).subspan(10000, 10000);
  ASSERT_EQ(search.last_input().size(), expected.size());
  EXPECT_EQ(search.last_input().data(), expected.data());
}

TEST(TrialTest, AnUnnamedCurvePointFailsTheTrial) {
  TestSearch search;
  search.curve_metric_ = "";
  const TrialOutcome outcome = RunTrial(TinySpec(), TinyDataset(), search);
  EXPECT_FALSE(outcome.ok);
  EXPECT_NE(outcome.error.find("training curve point"), std::string::npos) << outcome.error;
}

TEST(TrialTest, OutcomeReadsBackBitForBit) {
  TestSearch search;
  const TrialOutcome outcome = RunTrial(TinySpec("ctle-dfe4"), TinyDataset(), search);
  const TrialOutcome back = TrialOutcome::FromJson(nlohmann::json::parse(outcome.ToJson().dump()));
  EXPECT_EQ(back.windows, outcome.windows);
  ASSERT_EQ(back.curve.size(), outcome.curve.size());
  for (std::size_t i = 0; i < back.curve.size(); ++i) {
    EXPECT_EQ(back.curve[i].metric, outcome.curve[i].metric);
    EXPECT_EQ(back.curve[i].step, outcome.curve[i].step);
    EXPECT_TRUE(back.curve[i].value == outcome.curve[i].value ||
                (std::isnan(back.curve[i].value) && std::isnan(outcome.curve[i].value)));
  }
  EXPECT_EQ(back.ok, outcome.ok);
  EXPECT_EQ(back.evaluations, outcome.evaluations);
  EXPECT_EQ(back.total_time_s, outcome.total_time_s);
  const TrialSpec spec = TrialSpec::FromJson(TinySpec().ToJson());
  EXPECT_EQ(spec.ToJson(), TinySpec().ToJson());
  EXPECT_THROW(TrialSpec::FromJson(nlohmann::json::object()), InputError);
}

}  // namespace
}  // namespace eqbench::runner
