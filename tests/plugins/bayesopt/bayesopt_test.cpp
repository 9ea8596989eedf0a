// The bayesopt plugin: the initial design as one Latin-hypercube batch then one point per
// iteration, the paper's 200 evaluations, the budget, determinism, values that are not finite, and
// that it finds the optimum of a smooth function far better than random search at the same budget.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <span>
#include <vector>

#include "../common/search_test_support.hpp"
#include "eqbench/plugin_host/plugin_host.hpp"
#include "eqbench/sdk/rng.hpp"
#include "eqbench/sdk/task.hpp"

namespace eqbench::search_test {
namespace {

TEST(Bayesopt, TheInitialDesignIsOneLatinHypercubeBatchThenOnePointPerIteration) {
  for (std::size_t dim : {4u, 8u}) {
    const SearchRun run = RunSearch("bayesopt", {}, OffCentreOptimum(dim), 30, 1);
    const std::size_t design = 2 * dim + 1;
    ASSERT_EQ(run.batch_sizes.size(), 1 + 30 - design) << run.result.message;
    EXPECT_EQ(run.batch_sizes[0], design);
    for (std::size_t i = 1; i < run.batch_sizes.size(); ++i) EXPECT_EQ(run.batch_sizes[i], 1u);
    // Each coordinate of the design has one point in each of its 2d + 1 strata.
    for (std::size_t k = 0; k < dim; ++k) {
      std::set<std::size_t> strata;
      for (std::size_t i = 0; i < design; ++i)
        strata.insert(static_cast<std::size_t>(run.points[i * dim + k] * design));
      EXPECT_EQ(strata.size(), design) << "d = " << dim << ", coordinate " << k;
    }
  }
}

TEST(Bayesopt, StopsAfterThePapersTwoHundredEvaluations) {
  const SearchRun run = RunSearch("bayesopt", {}, OffCentreOptimum(4), 4000, 2);
  EXPECT_EQ(run.result.status, sdk::Status::kMaxIterations) << run.result.message;
  EXPECT_EQ(run.result.evaluations, 200u);
  EXPECT_LT(run.distance_to_optimum, 0.01) << run.result.message;
}

TEST(Bayesopt, SpendsExactlyTheBudgetWhenItIsShort) {
  const SearchRun run = RunSearch("bayesopt", {}, OffCentreOptimum(4), 25, 3);
  EXPECT_EQ(run.result.status, sdk::Status::kBudgetSpent) << run.result.message;
  EXPECT_EQ(run.result.evaluations, 25u);
  // A budget below the design: the design is cut to it.
  const SearchRun tiny = RunSearch("bayesopt", {}, OffCentreOptimum(4), 5, 3);
  EXPECT_EQ(tiny.result.status, sdk::Status::kBudgetSpent);
  EXPECT_EQ(tiny.batch_sizes, std::vector<std::size_t>{5});
  // max_evaluations 0 spends the whole budget.
  const SearchRun whole = RunSearch("bayesopt", {{"max_evaluations", std::int64_t{0}}}, OffCentreOptimum(2), 210, 3);
  EXPECT_EQ(whole.result.status, sdk::Status::kBudgetSpent);
  EXPECT_EQ(whole.result.evaluations, 210u);
}

TEST(Bayesopt, SameSeedSameRun) {
  ExpectSameRunForSameSeed("bayesopt", {}, 4, 40, 7);
  ExpectSameRunForSameSeed("bayesopt", {}, 8, 40, 7);
}

TEST(Bayesopt, FindsTheOptimumFarBetterThanRandomSearchAtTheSameBudget) {
  constexpr std::size_t kBudget = 50;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const SearchRun bayes = RunSearch("bayesopt", {}, OffCentreOptimum(4), kBudget, seed);
    const SearchRun random = RunSearch("random", {}, OffCentreOptimum(4), kBudget, seed);
    EXPECT_EQ(bayes.result.evaluations, kBudget);
    EXPECT_EQ(random.result.evaluations, kBudget);
    // Random search on [0,1]^4 with 50 points ends ~0.25 away; the GP model closes in.
    EXPECT_LT(bayes.distance_to_optimum, 0.05) << "seed " << seed << ": " << bayes.result.message;
    EXPECT_LT(bayes.distance_to_optimum, 0.25 * random.distance_to_optimum) << "seed " << seed;
  }
}

// NaN where x0 > 0.5 (an evaluator that fails there), the shifted quadratic elsewhere.
class PartlyUndefined final : public sdk::Objective {
 public:
  explicit PartlyUndefined(std::size_t budget) : sdk::Objective(3, budget) {}

 protected:
  void EvaluateBatch(std::span<const double> points, std::span<double> values, std::span<double>) override {
    for (std::size_t i = 0; i < values.size(); ++i) {
      const std::span<const double> p = points.subspan(i * 3, 3);
      values[i] =
          p[0] > 0.5 ? std::nan("") : -(std::pow(p[0] - 0.3, 2) + std::pow(p[1] - 0.6, 2) + std::pow(p[2] - 0.7, 2));
    }
  }
};

TEST(Bayesopt, ValuesThatAreNotFiniteCountAsTheWorst) {
  const plugin_host::PluginHost host({EQBENCH_PLUGIN_DIR});
  plugin_host::HostedOptimizer optimizer = host.Create("bayesopt", {});
  PartlyUndefined objective(40);
  sdk::Rng rng(4);
  sdk::Task task{
      .window_v = {}, .input_v = {}, .dt_ps = 10.0, .ui_ps = 156.25, .state = {}, .objective = objective, .rng = rng};
  const sdk::OptimizeResult result = optimizer.Optimize(task);
  ASSERT_EQ(result.status, sdk::Status::kBudgetSpent) << result.message;
  ASSERT_EQ(result.params.size(), 3u);
  EXPECT_LE(result.params[0], 0.5);
  EXPECT_LT(std::hypot(result.params[0] - 0.3, result.params[1] - 0.6, result.params[2] - 0.7), 0.1);
}

}  // namespace
}  // namespace eqbench::search_test
