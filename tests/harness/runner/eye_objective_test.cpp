// The eye objective and the training set: values equal the true eye of the equalizer's own
// output, the budget stops evaluation, training tasks lie on the training units' stride grid.
#include "eqbench/runner/eye_objective.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/equalizers/equalizer.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/runner/training_set.hpp"
#include "eqbench/sdk/metrics.hpp"
#include "tiny_dataset.hpp"

namespace eqbench::runner {
namespace {

using testing::TinyDataset;

std::span<const float> Window(int unit, std::size_t offset) { return TinyDataset().Window(unit, offset); }

// The reference: the equalizer's plain Apply (DFE-4 measures its timing itself) and a fresh eye.
double ReferenceArea(std::string_view equalizer, std::span<const float> window, const std::vector<double>& params) {
  auto eq = equalizers::MakeEqualizer(equalizer);
  std::vector<float> out(window.size());
  eq->Apply(window, params, out);
  return eye::AnalyzeEye(out).window_area_mv_ps;
}

void ExpectMatchesReference(std::string_view equalizer, const std::vector<std::vector<double>>& points) {
  const std::span<const float> window = Window(1, 5000);
  EyeObjective objective(window, equalizer, eye::EyeOptions{}, 100);
  ASSERT_EQ(objective.dim(), points.front().size());
  std::vector<double> batch;
  for (const auto& p : points) batch.insert(batch.end(), p.begin(), p.end());
  std::vector<double> values(points.size());
  ASSERT_EQ(objective.Evaluate(batch, values), points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    EXPECT_EQ(values[i], ReferenceArea(equalizer, window, points[i])) << equalizer << " point " << i;
  EXPECT_EQ(objective.evaluations(), points.size());
}

TEST(EyeObjectiveTest, Dfe4ValuesAreTheTrueEyeOfTheEqualizedWindow) {
  ExpectMatchesReference("dfe4", {{0.5, 0.5, 0.5, 0.5}, {0.7, 0.4, 0.55, 0.5}, {0.0, 1.0, 0.2, 0.9}});
}

TEST(EyeObjectiveTest, CtleDfe4ValuesAreTheTrueEyeOfTheEqualizedWindow) {
  ExpectMatchesReference("ctle-dfe4", {{1.0, 0.3, 0.6, 0.2, 0.5, 0.5, 0.5, 0.5},
                                       {1.0, 0.3, 0.6, 0.2, 0.7, 0.4, 0.5, 0.5},
                                       {0.6, 0.8, 0.1, 0.9, 0.3, 0.6, 0.5, 0.4}});
}

TEST(EyeObjectiveTest, NoEqualizationScoresTheRawEye) {
  const std::span<const float> window = Window(2, 0);
  EyeObjective objective(window, "dfe4", eye::EyeOptions{}, 1);
  const std::vector<double> centre(4, 0.5);
  EXPECT_EQ(objective.EvaluateOne(centre), eye::AnalyzeEye(window).window_area_mv_ps);
}

TEST(EyeObjectiveTest, StopsAtTheBudget) {
  EyeObjective objective(Window(1, 0), "dfe4", eye::EyeOptions{}, 5);
  std::vector<double> points(4 * 3, 0.5);
  std::vector<double> values(3, -1.0);
  EXPECT_EQ(objective.Evaluate(points, values), 3u);
  EXPECT_EQ(objective.Evaluate(points, values = {-1.0, -1.0, -1.0}), 2u);
  EXPECT_EQ(values[2], -1.0);  // beyond the budget: left as it was
  EXPECT_TRUE(objective.budget_spent());
  EXPECT_EQ(objective.Evaluate(points, values), 0u);
  EXPECT_EQ(objective.EvaluateOne(std::vector<double>(4, 0.5)), std::nullopt);
  EXPECT_EQ(objective.evaluations(), 5u);
}

TEST(EyeObjectiveTest, TracesTheBestValueAfterEveryEvaluation) {
  EyeObjective objective(Window(2, 0), "dfe4", eye::EyeOptions{}, 6);
  const std::vector<double> points = {0.5, 0.5, 0.5, 0.5, 0.9, 0.1, 0.9, 0.1, 0.6, 0.5, 0.5, 0.5, 0.0, 1.0, 0.0, 1.0};
  std::vector<double> values(4);
  ASSERT_EQ(objective.Evaluate(points, values), 4u);
  ASSERT_EQ(objective.best_so_far().size(), 4u);
  double best = values[0];
  for (std::size_t k = 0; k < 4; ++k) {
    best = std::max(best, values[k]);
    EXPECT_EQ(objective.best_so_far()[k], best) << k;
  }
  objective.EvaluateOne(std::vector<double>(4, 0.5));
  EXPECT_EQ(objective.best_so_far().size(), 5u);
  EXPECT_EQ(objective.best_so_far()[4], best);
}

TEST(BestSoFarCurveTest, TraceStepsKeepEveryEvaluationWhereTheBestRose) {
  const double nan = std::nan("");
  const std::vector<store::TracePoint> steps = TraceSteps(std::vector<double>{nan, 5.0, 5.0, 7.5, 7.5, 9.0});
  EXPECT_EQ(steps, (std::vector<store::TracePoint>{{2, 5.0}, {4, 7.5}, {6, 9.0}}));
  EXPECT_TRUE(TraceSteps(std::vector<double>{nan, nan}).empty());
  EXPECT_TRUE(TraceSteps({}).empty());
}

TEST(BestSoFarCurveTest, MeanImprovementPerEvaluationWithEndedTracesKept) {
  BestSoFarCurve curve;
  const double nan = std::nan("");
  curve.AddWindow(1000.0, std::vector<double>{1100.0, 1200.0, 1200.0});  // +10, +20, +20 %
  curve.AddWindow(2000.0, std::vector<double>{nan, 2400.0});             // none yet, then +20 %, ended
  curve.AddWindow(50.0, std::vector<double>{100.0, 100.0, 100.0});       // raw below the floor: left out
  const std::vector<store::CurvePoint> points = curve.Points();
  ASSERT_EQ(points.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(points[k].metric, sdk::metrics::kBestSoFarImprovement);
    EXPECT_EQ(points[k].step, static_cast<std::int64_t>(k + 1));
  }
  EXPECT_NEAR(points[0].value, 10.0, 1e-12);  // only the first window has a value after one evaluation
  EXPECT_NEAR(points[1].value, 20.0, 1e-12);
  EXPECT_NEAR(points[2].value, 20.0, 1e-12);  // the second window's trace ended at +20 %
  EXPECT_TRUE(BestSoFarCurve().Points().empty());
}

TEST(EyeObjectiveTest, RefusesAnUnknownEqualizerAndAShortWindow) {
  EXPECT_THROW(EyeObjective(Window(1, 0), "ffe", eye::EyeOptions{}, 5), std::invalid_argument);
  EXPECT_THROW(EyeObjective(Window(1, 0).first(20), "dfe4", eye::EyeOptions{}, 5), std::invalid_argument);
}

TEST(WindowTrainingSetTest, TasksAreThePoolsWindowsOfTheTrainingUnits) {
  const TrialSegments segments{.train_windows_per_unit = 12, .validation_windows_per_unit = 3};  // unsegmented
  const WindowObjectives objectives("dfe4", eye::EyeOptions{}, 7);
  WindowTrainingSet training(TinyDataset(), {2}, 10000, segments, objectives, 11);
  EXPECT_EQ(training.units(), 1u);
  EXPECT_EQ(training.windows(), 12u);
  EXPECT_EQ(training.validation_windows(), 3u);
  sdk::Rng rng(3);
  std::set<std::size_t> offsets;
  for (int i = 0; i < 60; ++i) {
    sdk::Task& task = training.SampleTask(rng);
    EXPECT_EQ(training.last_unit(), 2);
    EXPECT_LE(training.last_offset() + 10000, testing::kTinySamples);
    EXPECT_EQ(task.window_v.data(), TinyDataset().d_o(2).data() + training.last_offset());
    EXPECT_EQ(task.window_v.size(), 10000u);
    EXPECT_EQ(&task.rng, &rng);
    EXPECT_EQ(task.objective.budget(), 7u);
    EXPECT_EQ(task.objective.dim(), 4u);
    offsets.insert(training.last_offset());
  }
  EXPECT_EQ(offsets.size(), 12u);  // 60 draws from a pool of 12 reach every window of it
  EXPECT_EQ(training.distinct_windows_drawn(), 12u);
}

TEST(WindowTrainingSetTest, TrainingValidationAndScoredWindowsShareNoSample) {
  const TrialSegments segments{
      .record = {.train = 0.3, .validation = 0.3}, .train_windows_per_unit = 5, .validation_windows_per_unit = 2};
  const WindowObjectives objectives("dfe4", eye::EyeOptions{}, 3);
  WindowTrainingSet training(TinyDataset(), {1, 2}, 10000, segments, objectives, 11);
  EXPECT_EQ(training.windows(), 10u);
  const std::size_t samples = TinyDataset().d_o(1).size();
  const RecordSegments::Range train = segments.record.Training(samples),
                              validation = segments.record.Validation(samples),
                              scored = segments.record.Scored(samples);
  ASSERT_EQ(train.end, validation.begin);
  ASSERT_EQ(validation.end, scored.begin);
  sdk::Rng rng(5);
  std::set<std::pair<int, std::size_t>> seen;
  for (int i = 0; i < 200; ++i) {
    training.SampleTask(rng);
    EXPECT_GE(training.last_offset(), train.begin);
    EXPECT_LE(training.last_offset() + 10000, train.end);
    seen.emplace(training.last_unit(), training.last_offset());
  }
  EXPECT_EQ(seen.size(), 10u);
  for (std::size_t i = 0; i < training.validation_windows(); ++i) {
    training.ValidationTask(i, rng);
    const std::pair<int, std::size_t> first(training.last_unit(), training.last_offset());
    EXPECT_GE(first.second, validation.begin) << i;
    EXPECT_LE(first.second + 10000, validation.end) << i;
    training.SampleTask(rng);
    training.ValidationTask(i, rng);  // the same index is the same window
    EXPECT_EQ(first, std::make_pair(training.last_unit(), training.last_offset())) << i;
  }
  // The scored windows of the trial start in the scored segment.
  const std::vector<std::size_t> scored_offsets = OffsetsIn(WindowSpec{.length = 10000, .stride = 1000}, scored);
  ASSERT_EQ(scored_offsets.size(), 7u);  // starts 24000, 25000, ..., 30000
  for (std::size_t offset : scored_offsets) {
    EXPECT_GE(offset, scored.begin);
    EXPECT_LE(offset + 10000, samples);
  }
}

TEST(WindowTrainingSetTest, RefusesASegmentTooShortForTheWindowsAskedFor) {
  const WindowObjectives objectives("dfe4", eye::EyeOptions{}, 3);
  const TrialSegments too_many{.record = {.train = 0.5, .validation = 0.25},
                               .train_windows_per_unit = 1'000'000,
                               .validation_windows_per_unit = 2};
  EXPECT_THROW(WindowTrainingSet(TinyDataset(), {1}, 10000, too_many, objectives, 11), InputError);
  const TrialSegments short_validation{
      .record = {.train = 0.7, .validation = 0.01}, .train_windows_per_unit = 2, .validation_windows_per_unit = 1};
  EXPECT_THROW(WindowTrainingSet(TinyDataset(), {1}, 10000, short_validation, objectives, 11), InputError);
}

TEST(WindowTrainingSetTest, SameRngSameTasks) {
  const TrialSegments segments{.train_windows_per_unit = 50};
  const WindowObjectives objectives("dfe4", eye::EyeOptions{}, 3);
  WindowTrainingSet a(TinyDataset(), {1, 2}, 10000, segments, objectives, 11);
  WindowTrainingSet b(TinyDataset(), {1, 2}, 10000, segments, objectives, 11);
  sdk::Rng rng_a(11);
  sdk::Rng rng_b(11);
  std::set<int> units;
  for (int i = 0; i < 10; ++i) {
    a.SampleTask(rng_a);
    b.SampleTask(rng_b);
    EXPECT_EQ(a.last_unit(), b.last_unit());
    EXPECT_EQ(a.last_offset(), b.last_offset());
    units.insert(a.last_unit());
  }
  EXPECT_EQ(units.size(), 2u);
}

}  // namespace
}  // namespace eqbench::runner
