// The anytime view (report::AnytimeView) on hand-made runs: fixed-budget quartiles, budgets beyond
// a row's own, learning rows at their inference cost, targets from the best-known area per window.
#include <gtest/gtest.h>

#include <vector>

#include "anytime.hpp"

namespace eqbench::report::internal {
namespace {

AnytimeRun MakeRun(std::int64_t offset, double raw, double scored, std::int64_t evaluations,
                   std::vector<store::TracePoint> trace) {
  return {.unit = 1,
          .offset = offset,
          .raw_area_mv_ps = raw,
          .scored_area_mv_ps = scored,
          .evaluations = evaluations,
          .trace = std::move(trace)};
}

// Two windows: raw 100 at offset 0 and raw 200 at offset 1000.
std::vector<AnytimeRowInput> Rows() {
  AnytimeRowInput a{
      .label = "A",
      .learning = false,
      .training_evaluations = {},
      .runs = {MakeRun(0, 100, 130, 10, {{1, 110}, {5, 130}}), MakeRun(1000, 200, 300, 10, {{2, 220}, {8, 300}})}};
  AnytimeRowInput b{
      .label = "B", .learning = false, .training_evaluations = {}, .runs = {MakeRun(0, 100, 150, 4, {{3, 150}})}};
  AnytimeRowInput l{.label = "L",
                    .learning = true,
                    .training_evaluations = {400, 600},
                    .runs = {MakeRun(0, 100, 120, 0, {}), MakeRun(1000, 200, 200, 0, {})}};
  AnytimeRowInput n{.label = "N", .learning = false, .training_evaluations = {}, .runs = {MakeRun(0, 100, 140, 7, {})}};
  AnytimeRowInput empty{.label = "E", .learning = false, .training_evaluations = {}, .runs = {}};
  return {a, b, l, n, empty};
}

TEST(AnytimeTest, FixedBudgetQuartilesAndKinds) {
  const AnytimeView view = BuildAnytime(Rows(), 4);
  ASSERT_EQ(view.rows.size(), 4u) << "a row without runs has no anytime row";
  const AnytimeRow& a = view.rows[0];
  const AnytimeRow& b = view.rows[1];
  const AnytimeRow& l = view.rows[2];
  const AnytimeRow& n = view.rows[3];
  EXPECT_EQ(a.kind, AnytimeKind::kSearch);
  EXPECT_EQ(l.kind, AnytimeKind::kLearning);
  EXPECT_EQ(n.kind, AnytimeKind::kNoTrace);
  EXPECT_TRUE(n.at_budget.empty());
  EXPECT_EQ(a.evaluations, 10);
  EXPECT_EQ(b.evaluations, 4);
  EXPECT_EQ(l.evaluations, 1) << "a learning row costs at least one evaluation per window";
  ASSERT_TRUE(l.training_evaluations);
  EXPECT_DOUBLE_EQ(*l.training_evaluations, 500.0);

  // At 50 evaluations: A's windows at +30 % and +50 %; B (stopped at 4) keeps +50 %; L its answers.
  ASSERT_EQ(a.at_budget.size(), kAnytimeBudgets.size());
  ASSERT_TRUE(a.at_budget[0]);
  EXPECT_DOUBLE_EQ(a.at_budget[0]->median, 40.0);
  EXPECT_DOUBLE_EQ(a.at_budget[0]->q1, 35.0);
  EXPECT_DOUBLE_EQ(a.at_budget[0]->q3, 45.0);
  EXPECT_DOUBLE_EQ(a.at_budget[0]->mean, 40.0);
  EXPECT_EQ(a.at_budget[0]->n, 2u);
  EXPECT_DOUBLE_EQ(b.at_budget[3]->median, 50.0);
  EXPECT_DOUBLE_EQ(l.at_budget[0]->median, 10.0);

  // The curve on the grid: after 1 evaluation only A's first window has a value.
  EXPECT_EQ(view.grid.front(), 1);
  EXPECT_EQ(view.grid.back(), 10) << "the grid ends at the largest search budget";
  for (std::size_t g = 1; g < view.grid.size(); ++g) EXPECT_GT(view.grid[g], view.grid[g - 1]);
  ASSERT_TRUE(a.curve[0]);
  EXPECT_EQ(a.curve[0]->n, 1u);
  EXPECT_DOUBLE_EQ(a.curve[0]->median, 10.0);
  EXPECT_FALSE(b.curve[view.GridIndex(2)]) << "B's first value is at evaluation 3";
  EXPECT_DOUBLE_EQ(b.curve[view.GridIndex(3)]->median, 50.0);
  EXPECT_EQ(view.GridIndex(0), 0u);
  EXPECT_EQ(view.GridIndex(1000), view.grid.size() - 1);
}

TEST(AnytimeTest, TargetsAreFractionsOfTheBestKnownImprovementPerWindow) {
  const AnytimeView view = BuildAnytime(Rows(), 4);
  EXPECT_EQ(view.windows, 2u);
  EXPECT_EQ(view.windows_without_target, 0u);
  const AnytimeRow& a = view.rows[0];
  const AnytimeRow& b = view.rows[1];
  const AnytimeRow& l = view.rows[2];
  ASSERT_EQ(a.reached.size(), kAnytimeTargets.size());
  ASSERT_EQ(kAnytimeTargets[0], 0.5);
  ASSERT_EQ(kAnytimeTargets.back(), 1.0);
  // Window 0's best is B's 150 (target 0.5: 125), window 1000's A's 300 (target 0.5: 250).
  const auto at = [&](const AnytimeRow& row, std::size_t target, std::int64_t evaluations) {
    return row.reached[target][view.GridIndex(evaluations)];
  };
  EXPECT_EQ(a.target_runs, 2u);
  EXPECT_DOUBLE_EQ(at(a, 0, 4), 0.0);
  EXPECT_DOUBLE_EQ(at(a, 0, 5), 0.5);   // window 0 reached 130 >= 125 at evaluation 5
  EXPECT_DOUBLE_EQ(at(a, 0, 8), 1.0);   // window 1000 reached 300 >= 250 at evaluation 8
  EXPECT_DOUBLE_EQ(at(a, 5, 10), 0.5);  // the best-known of window 1000 only
  EXPECT_DOUBLE_EQ(at(b, 5, 2), 0.0);
  EXPECT_DOUBLE_EQ(at(b, 5, 3), 1.0);
  // L's answers: +20 % of window 0's +50 % (0.4 of it), none of window 1000's +50 %.
  EXPECT_DOUBLE_EQ(at(l, 0, 1), 0.0);
  EXPECT_DOUBLE_EQ(at(l, 0, 10), 0.0);
  AnytimeRowInput better = Rows()[2];
  better.runs[0].scored_area_mv_ps = 125.0;
  const AnytimeView with_better = BuildAnytime({Rows()[0], Rows()[1], better}, 4);
  EXPECT_DOUBLE_EQ(with_better.rows[2].reached[0][0], 0.5) << "reached at its one evaluation, and kept";
  EXPECT_DOUBLE_EQ(with_better.rows[2].reached[0].back(), 0.5);
}

TEST(AnytimeTest, AWindowNoRowImprovedHasNoTarget) {
  AnytimeRowInput flat{.label = "Flat",
                       .learning = false,
                       .training_evaluations = {},
                       .runs = {MakeRun(0, 100, 90, 5, {{1, 80}, {4, 90}}), MakeRun(1000, 200, 300, 5, {{2, 300}})}};
  const AnytimeView view = BuildAnytime({flat}, 8);
  EXPECT_EQ(view.windows_without_target, 1u);
  EXPECT_EQ(view.rows[0].target_runs, 1u);
  EXPECT_DOUBLE_EQ(view.rows[0].reached[5].back(), 1.0);
  EXPECT_DOUBLE_EQ(view.rows[0].at_budget[0]->median, 20.0) << "-10 % and +50 %";
  EXPECT_NE(view.caption.find("1 of 2 windows"), std::string::npos) << view.caption;
}

}  // namespace
}  // namespace eqbench::report::internal
