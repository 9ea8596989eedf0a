// The pagmo plugin: every supported algorithm within the budget and deterministic, generations
// from the budget, batches, the refusal of too small a population, and CMA-ES on a smooth function.
#include <gtest/gtest.h>

#include <string>

#include "../common/search_test_support.hpp"

namespace eqbench::search_test {
namespace {

const std::vector<std::string> kSupported = {"cmaes", "xnes",    "de",  "sade", "de1220",
                                             "pso",   "pso_gen", "sga", "gwo",  "bee_colony"};

TEST(Pagmo, EveryAlgorithmSpendsTheBudgetAndNoMore) {
  for (const std::string& algorithm : kSupported) {
    const SearchRun run = RunSearch("pagmo", {{"algorithm", algorithm}}, OffCentreOptimum(4), 333, 1);
    EXPECT_EQ(run.result.status, sdk::Status::kBudgetSpent) << algorithm << ": " << run.result.message;
    EXPECT_EQ(run.result.evaluations, 333u) << algorithm;
    EXPECT_EQ(run.result.params.size(), 4u) << algorithm;
    EXPECT_EQ(run.batch_sizes.front(), 20u) << algorithm << ": the initial population is one batch";
  }
}

TEST(Pagmo, EveryAlgorithmIsDeterministicForASeed) {
  for (const std::string& algorithm : kSupported) {
    SCOPED_TRACE(algorithm);
    ExpectSameRunForSameSeed("pagmo", {{"algorithm", algorithm}}, 8, 300, 5);
  }
}

TEST(Pagmo, PsoGenEvaluatesEachGenerationAsOneBatch) {
  const SearchRun run =
      RunSearch("pagmo", {{"algorithm", "pso_gen"}, {"population", 16}}, OffCentreOptimum(4), 16 * 10, 2);
  ASSERT_EQ(run.batch_sizes.size(), 10u);
  for (std::size_t size : run.batch_sizes) EXPECT_EQ(size, 16u);
}

TEST(Pagmo, AGivenGenerationCountIsAnUpperLimit) {
  const SearchRun run =
      RunSearch("pagmo", {{"algorithm", "de"}, {"population", 10}, {"generations", 5}}, OffCentreOptimum(4), 1000, 3);
  EXPECT_EQ(run.result.status, sdk::Status::kMaxIterations) << run.result.message;
  EXPECT_EQ(run.result.evaluations, 10u * (1u + 5u));
}

TEST(Pagmo, ABudgetBelowThePopulationGivesTheBestOfWhatItPaidFor) {
  for (std::size_t budget : {1u, 7u}) {
    const SearchRun run = RunSearch("pagmo", {}, OffCentreOptimum(4), budget, 4);
    EXPECT_EQ(run.result.status, sdk::Status::kBudgetSpent) << run.result.message;
    EXPECT_EQ(run.result.evaluations, budget);
    EXPECT_EQ(run.result.params.size(), 4u);
  }
}

TEST(Pagmo, CmaesFindsTheOptimumOfAShiftedQuadratic) {
  for (std::size_t dim : {4u, 8u}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const SearchRun run = RunSearch("pagmo", {}, OffCentreOptimum(dim), 2000, seed);
      EXPECT_LT(run.distance_to_optimum, 1e-3) << "d = " << dim << ", seed " << seed << ": " << run.result.message;
    }
  }
}

TEST(Pagmo, DifferentialEvolutionGetsCloseToTheOptimum) {
  for (const std::string algorithm : {"de", "sade", "xnes", "pso_gen"}) {
    const SearchRun run = RunSearch("pagmo", {{"algorithm", algorithm}}, OffCentreOptimum(4), 2000, 1);
    EXPECT_LT(run.distance_to_optimum, 0.02) << algorithm << ": " << run.result.message;
  }
}

TEST(Pagmo, RefusesAPopulationBelowTheAlgorithmsMinimum) {
  EXPECT_NE(CreationError("pagmo", {{"algorithm", "sade"}, {"population", 6}})
                .find("sade needs a population of at least 7, got 6"),
            std::string::npos);
  EXPECT_EQ(CreationError("pagmo", {{"algorithm", "sade"}, {"population", 7}}), "");
  EXPECT_NE(CreationError("pagmo", {{"algorithm", "nsga2"}}).find("\"cmaes\""), std::string::npos);
}

}  // namespace
}  // namespace eqbench::search_test
