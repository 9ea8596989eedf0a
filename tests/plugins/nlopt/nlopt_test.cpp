// The nlopt plugin: every supported algorithm within the budget and the box, seeding through the
// task's RNG, the refusal of unknown algorithms, and accuracy on a smooth function.
#include <gtest/gtest.h>

#include <string>

#include "../common/search_test_support.hpp"

namespace eqbench::search_test {
namespace {

const std::vector<std::string> kSupported = {"GN_DIRECT",        "GN_DIRECT_L",        "GN_DIRECT_L_RAND",
                                             "GN_DIRECT_NOSCAL", "GN_DIRECT_L_NOSCAL", "GN_DIRECT_L_RAND_NOSCAL",
                                             "GN_ORIG_DIRECT",   "GN_ORIG_DIRECT_L",   "GN_CRS2_LM",
                                             "GN_MLSL",          "GN_MLSL_LDS",        "G_MLSL",
                                             "G_MLSL_LDS",       "GN_ISRES",           "GN_ESCH",
                                             "LN_PRAXIS",        "LN_COBYLA",          "LN_NEWUOA_BOUND",
                                             "LN_NELDERMEAD",    "LN_SBPLX",           "LN_BOBYQA"};

TEST(Nlopt, EveryAlgorithmStaysWithinTheBudgetOnePointAtATime) {
  for (const std::string& algorithm : kSupported) {
    for (std::size_t budget : {1u, 150u}) {
      const SearchRun run =
          RunSearch("nlopt", {{"algorithm", algorithm}, {"xtol_rel", 0.0}}, OffCentreOptimum(4), budget, 1);
      EXPECT_NE(run.result.status, sdk::Status::kFailed) << algorithm << ": " << run.result.message;
      EXPECT_LE(run.result.evaluations, budget) << algorithm;
      EXPECT_EQ(run.result.params.size(), 4u) << algorithm;
      for (std::size_t size : run.batch_sizes) EXPECT_EQ(size, 1u) << algorithm;
    }
  }
}

TEST(Nlopt, TheBudgetStopsALocalSearchThatHasNotConverged) {
  const SearchRun run = RunSearch("nlopt", {{"algorithm", "LN_BOBYQA"}, {"xtol_rel", 0.0}}, OffCentreOptimum(4), 40, 2);
  EXPECT_EQ(run.result.status, sdk::Status::kBudgetSpent) << run.result.message;
  EXPECT_EQ(run.result.evaluations, 40u);
}

TEST(Nlopt, AForcedStopHoldsAnAlgorithmThatOvershootsMaxeval) {
  // The original DIRECT code checks maxeval only between its iterations.
  const SearchRun run = RunSearch("nlopt", {{"algorithm", "GN_ORIG_DIRECT_L"}}, OffCentreOptimum(4), 50, 2);
  EXPECT_EQ(run.result.status, sdk::Status::kBudgetSpent) << run.result.message;
  EXPECT_NE(run.result.message.find("FORCED_STOP"), std::string::npos) << run.result.message;
  EXPECT_EQ(run.result.evaluations, 50u);
}

TEST(Nlopt, ALocalSearchConvergesBeforeTheBudget) {
  const SearchRun run = RunSearch("nlopt", {{"algorithm", "LN_BOBYQA"}}, OffCentreOptimum(8), 5000, 3);
  EXPECT_EQ(run.result.status, sdk::Status::kConverged) << run.result.message;
  EXPECT_LT(run.result.evaluations, 5000u);
  EXPECT_LT(run.distance_to_optimum, 1e-3);
}

TEST(Nlopt, RandomizedAlgorithmsAreSeededByTheTask) {
  for (const std::string algorithm : {"GN_CRS2_LM", "GN_ISRES", "GN_ESCH", "GN_MLSL", "GN_DIRECT_L_RAND"}) {
    SCOPED_TRACE(algorithm);
    ExpectSameRunForSameSeed("nlopt", {{"algorithm", algorithm}}, 4, 300, 21);
  }
}

TEST(Nlopt, DeterministicAlgorithmsGiveTheSameRunForEverySeed) {
  const SearchRun first = RunSearch("nlopt", {}, OffCentreOptimum(4), 300, 1);
  const SearchRun second = RunSearch("nlopt", {}, OffCentreOptimum(4), 300, 2);
  EXPECT_EQ(first.points, second.points);
}

TEST(Nlopt, DefaultDirectLFindsTheOptimumOfAShiftedQuadratic) {
  for (std::size_t dim : {4u, 8u}) {
    const SearchRun run = RunSearch("nlopt", {}, OffCentreOptimum(dim), 2000, 1);
    EXPECT_LT(run.distance_to_optimum, 0.02) << "d = " << dim << ": " << run.result.message;
  }
}

TEST(Nlopt, MlslRunsItsLocalAlgorithm) {
  for (const std::string local : {"LN_BOBYQA", "LN_COBYLA", "LN_SBPLX"}) {
    const SearchRun run =
        RunSearch("nlopt", {{"algorithm", "GN_MLSL_LDS"}, {"local_algorithm", local}}, OffCentreOptimum(4), 1500, 4);
    EXPECT_LT(run.distance_to_optimum, 1e-3) << local << ": " << run.result.message;
  }
}

TEST(Nlopt, RefusesAnUnknownAlgorithmListingTheSupportedOnes) {
  const std::string error = CreationError("nlopt", {{"algorithm", "LD_LBFGS"}});
  EXPECT_NE(error.find("LD_LBFGS"), std::string::npos) << error;
  for (const std::string& algorithm : kSupported)
    EXPECT_NE(error.find('"' + algorithm + '"'), std::string::npos) << error;
  EXPECT_NE(CreationError("nlopt", {{"local_algorithm", "GN_DIRECT"}}), "");
}

}  // namespace
}  // namespace eqbench::search_test
