// The ga plugin: the appendix's genetic algorithm (population 25, crossover at genes 2 or 3 and 6,
// the stall rule), its batches, its budget, its determinism and its accuracy on a smooth function.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "../common/search_test_support.hpp"

namespace eqbench::search_test {
namespace {

TEST(Ga, SameSeedSameRun) {
  ExpectSameRunForSameSeed("ga", {}, 4, 800, 11);
  ExpectSameRunForSameSeed("ga", {}, 8, 800, 11);
}

TEST(Ga, EvaluatesThePopulationThenEachGenerationsOffspringAsOneBatch) {
  const SearchRun run =
      RunSearch("ga", {{"tolerance_percent", 0.0}, {"patience", 1000}}, OffCentreOptimum(4), 25 + 24 * 30, 1);
  ASSERT_EQ(run.batch_sizes.size(), 31u);
  EXPECT_EQ(run.batch_sizes.front(), 25u);
  for (std::size_t i = 1; i < run.batch_sizes.size(); ++i)
    EXPECT_EQ(run.batch_sizes[i], 24u);  // the elite is kept, not re-evaluated

  const SearchRun without_elites = RunSearch("ga", {{"elites", 0}}, OffCentreOptimum(4), 200, 1);
  for (std::size_t size : without_elites.batch_sizes) EXPECT_EQ(size, 25u);
}

// Without mutation every gene of every child comes from the initial population, and crossover
// keeps the blocks between the cut genes together: each block of every evaluated point is that
// block of one of the 25 initial chromosomes.
void ExpectBlocksComeFromTheInitialPopulation(std::size_t dim, const std::vector<std::size_t>& block_starts) {
  const SearchRun run = RunSearch("ga", {{"mutation_genes", 0.0}, {"tolerance_percent", 0.0}, {"patience", 1000}},
                                  OffCentreOptimum(dim), 25 + 24 * 20, 3);
  const std::size_t points = run.points.size() / dim;
  ASSERT_EQ(points, 25u + 24u * 20u);
  for (std::size_t b = 0; b < block_starts.size(); ++b) {
    const std::size_t begin = block_starts[b];
    const std::size_t end = b + 1 < block_starts.size() ? block_starts[b + 1] : dim;
    std::set<std::vector<double>> initial_blocks;
    for (std::size_t i = 0; i < 25; ++i) {
      initial_blocks.emplace(run.points.begin() + i * dim + begin, run.points.begin() + i * dim + end);
    }
    for (std::size_t i = 25; i < points; ++i) {
      const std::vector<double> block(run.points.begin() + i * dim + begin, run.points.begin() + i * dim + end);
      ASSERT_TRUE(initial_blocks.contains(block))
          << "d = " << dim << ", point " << i << ", genes " << begin << ".." << end - 1;
    }
  }
  // ...and the cuts do mix parents: some child pairs blocks of two different initial chromosomes.
  std::set<std::vector<double>> initial;
  for (std::size_t i = 0; i < 25; ++i)
    initial.emplace(run.points.begin() + i * dim, run.points.begin() + (i + 1) * dim);
  std::size_t recombined = 0;
  for (std::size_t i = 25; i < points; ++i) {
    recombined +=
        !initial.contains(std::vector<double>(run.points.begin() + i * dim, run.points.begin() + (i + 1) * dim));
  }
  EXPECT_GT(recombined, 0u) << "d = " << dim;
}

TEST(Ga, SinglePointCrossoverAtGeneTwoForTheDfe) { ExpectBlocksComeFromTheInitialPopulation(4, {0, 2}); }

TEST(Ga, TwoPointCrossoverAtGenesThreeAndSixForCtleDfe) { ExpectBlocksComeFromTheInitialPopulation(8, {0, 3, 6}); }

TEST(Ga, StopsWhenTheBestStallsForTenGenerations) {
  // A tolerance every change is within: generations 1 to 10 all stall.
  const SearchRun run = RunSearch("ga", {{"tolerance_percent", 1e9}}, OffCentreOptimum(4), 100000, 4);
  EXPECT_EQ(run.result.status, sdk::Status::kConverged) << run.result.message;
  EXPECT_EQ(run.result.evaluations, 25u + 10u * 24u);
}

TEST(Ga, TheStallToleranceIsRelativeToTheBest) {
  // The same search on an objective in other units (an exact power of two: the same arithmetic).
  const SearchRun unit = RunSearch("ga", {{"tolerance_percent", 0.1}}, OffCentreOptimum(4), 100000, 9);
  const SearchRun scaled = RunSearch("ga", {{"tolerance_percent", 0.1}}, OffCentreOptimum(4), 100000, 9, 1024.0);
  EXPECT_EQ(unit.result.status, sdk::Status::kConverged);
  EXPECT_EQ(unit.result.evaluations, scaled.result.evaluations);
  EXPECT_EQ(unit.result.params, scaled.result.params);
}

TEST(Ga, SpendsExactlyTheBudgetAndCutsTheLastGeneration) {
  const SearchRun run = RunSearch("ga", {{"tolerance_percent", 0.0}, {"patience", 1000}}, OffCentreOptimum(4), 100, 5);
  EXPECT_EQ(run.result.status, sdk::Status::kBudgetSpent);
  EXPECT_EQ(run.result.evaluations, 100u);
  EXPECT_EQ(run.batch_sizes.back(), 100u - 25u - 3u * 24u);
}

TEST(Ga, ABudgetOfOneGivesTheOnePointEvaluated) {
  const SearchRun run = RunSearch("ga", {}, OffCentreOptimum(4), 1, 6);
  EXPECT_EQ(run.result.status, sdk::Status::kBudgetSpent);
  EXPECT_EQ(run.result.evaluations, 1u);
  EXPECT_EQ(run.result.params, std::vector<double>(run.points.begin(), run.points.begin() + 4));
}

TEST(Ga, GetsCloseToTheOptimumOfAShiftedQuadratic) {
  for (std::size_t dim : {4u, 8u}) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      // The appendix's stall rule stops early on a function this flat near its top...
      const SearchRun paper = RunSearch("ga", {}, OffCentreOptimum(dim), 3000, seed);
      EXPECT_EQ(paper.result.status, sdk::Status::kConverged) << paper.result.message;
      EXPECT_LT(paper.distance_to_optimum, 0.08) << "d = " << dim << ", seed " << seed;
      // ...and without it the search keeps closing in.
      const SearchRun longer =
          RunSearch("ga", {{"tolerance_percent", 0.0}, {"patience", 1000}}, OffCentreOptimum(dim), 3000, seed);
      EXPECT_LT(longer.distance_to_optimum, 0.035) << "d = " << dim << ", seed " << seed;
    }
  }
}

TEST(Ga, RefusesAsManyElitesAsChromosomes) {
  EXPECT_NE(
      CreationError("ga", {{"population", 10}, {"elites", 10}}).find("elites (10) must be fewer than population (10)"),
      std::string::npos);
  EXPECT_EQ(CreationError("ga", {{"population", 10}, {"elites", 9}}), "");
}

}  // namespace
}  // namespace eqbench::search_test
