// The grid plugin: the whole grid in lexicographic order when it fits the budget, distinct random
// grid points when it does not, in batches of `batch`; its options.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "../common/search_test_support.hpp"

namespace eqbench::search_test {
namespace {

TEST(Grid, EvaluatesTheWholeGridInLexicographicOrderWhenItFits) {
  const SearchRun run =
      RunSearch("grid", {{"levels", std::int64_t{3}}, {"batch", std::int64_t{4}}}, OffCentreOptimum(2), 100, 1);
  EXPECT_EQ(run.result.status, sdk::Status::kConverged) << run.result.message;
  EXPECT_EQ(run.result.evaluations, 9u);
  EXPECT_EQ(run.batch_sizes, (std::vector<std::size_t>{4, 4, 1}));
  EXPECT_EQ(run.points, (std::vector<double>{0, 0, 0, 0.5, 0, 1, 0.5, 0, 0.5, 0.5, 0.5, 1, 1, 0, 1, 0.5, 1, 1}));
  // The optimum is near (0.2, 0.8): the grid's best point is (0, 1).
  EXPECT_EQ(run.result.params, (std::vector<double>{0.0, 1.0}));
}

TEST(Grid, EvaluatesDistinctRandomGridPointsWhenTheGridExceedsTheBudget) {
  const SearchRun run = RunSearch("grid", {}, OffCentreOptimum(4), 200, 2);  // 5^4 = 625 points
  EXPECT_EQ(run.result.status, sdk::Status::kBudgetSpent) << run.result.message;
  EXPECT_EQ(run.result.evaluations, 200u);
  std::set<std::vector<double>> distinct;
  bool first_parameter_varies = false;
  for (std::size_t i = 0; i < 200; ++i) {
    const std::vector<double> point(run.points.begin() + 4 * i, run.points.begin() + 4 * (i + 1));
    for (double x : point) EXPECT_EQ(x * 4, std::round(x * 4)) << x;  // on the grid 0, 0.25, ..., 1
    distinct.insert(point);
    first_parameter_varies = first_parameter_varies || point[0] != run.points[0];
  }
  EXPECT_EQ(distinct.size(), 200u);
  EXPECT_TRUE(first_parameter_varies);  // not the corner a lexicographic prefix would be
}

TEST(Grid, SpendsAnExactBudgetOnTheWholeGrid) {
  const SearchRun run = RunSearch("grid", {{"levels", std::int64_t{2}}}, OffCentreOptimum(3), 8, 3);
  EXPECT_EQ(run.result.status, sdk::Status::kConverged);
  EXPECT_EQ(run.result.evaluations, 8u);
}

TEST(Grid, SameSeedSameRunWhenTheGridIsTruncated) { ExpectSameRunForSameSeed("grid", {}, 8, 300, 4); }

TEST(Grid, OptionsAreChecked) {
  EXPECT_EQ(CreationError("grid", {{"levels", std::int64_t{1}}}),
            "plugin 'grid': option 'levels': 1 is outside [2, 1001]");
  EXPECT_EQ(CreationError("grid", {{"batch", std::int64_t{0}}}),
            "plugin 'grid': option 'batch': 0 is outside [1, 1000000]");
}

}  // namespace
}  // namespace eqbench::search_test
