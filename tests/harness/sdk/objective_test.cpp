// The SDK's Objective (budget, batches, checks), Rng (fixed values, unbiased mappings) and BestPoint.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "eqbench/sdk/best_point.hpp"
#include "eqbench/sdk/objective.hpp"
#include "eqbench/sdk/rng.hpp"

namespace {

using namespace eqbench::sdk;

// Value = sum of the coordinates; remembers the batch sizes it was asked for.
class SumObjective final : public Objective {
 public:
  SumObjective(std::size_t dim, std::size_t budget, bool with_uncertainty = false)
      : Objective(dim, budget), with_uncertainty_(with_uncertainty) {}
  bool has_uncertainty() const override { return with_uncertainty_; }
  std::vector<std::size_t> batches;

 protected:
  void EvaluateBatch(std::span<const double> points, std::span<double> values, std::span<double> uncertainty) override {
    batches.push_back(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
      values[i] = 0.0;
      for (std::size_t k = 0; k < dim(); ++k) values[i] += points[i * dim() + k];
      if (!uncertainty.empty()) uncertainty[i] = 0.1 * static_cast<double>(i);
    }
  }

 private:
  bool with_uncertainty_;
};

std::string InvalidArgumentOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::invalid_argument";
  return "";
}

TEST(ObjectiveTest, EvaluatesABatchAndCountsIt) {
  SumObjective objective(2, 10);
  const std::vector<double> points = {0.1, 0.2, 0.3, 0.4, 1.0, 1.0};
  std::vector<double> values(3);
  EXPECT_EQ(objective.Evaluate(points, values), 3u);
  EXPECT_NEAR(values[0], 0.3, 1e-15);
  EXPECT_NEAR(values[1], 0.7, 1e-15);
  EXPECT_EQ(values[2], 2.0);
  EXPECT_EQ(objective.evaluations(), 3u);
  EXPECT_EQ(objective.remaining(), 7u);
  EXPECT_FALSE(objective.budget_spent());
  EXPECT_EQ(objective.batches, std::vector<std::size_t>{3});
}

TEST(ObjectiveTest, StopsAtTheBudgetAndLeavesTheRestAlone) {
  SumObjective objective(1, 3);
  const std::vector<double> points = {0.1, 0.2, 0.3, 0.4, 0.5};
  std::vector<double> values(5, -7.0);
  EXPECT_EQ(objective.Evaluate(points, values), 3u);
  EXPECT_EQ(values, (std::vector<double>{0.1, 0.2, 0.3, -7.0, -7.0}));
  EXPECT_TRUE(objective.budget_spent());
  EXPECT_EQ(objective.Evaluate(points, values), 0u);
  EXPECT_EQ(objective.EvaluateOne(std::vector<double>{0.5}), std::nullopt);
  EXPECT_EQ(objective.evaluations(), 3u);
  EXPECT_EQ(objective.batches, std::vector<std::size_t>{3});  // never called with nothing to do
}

TEST(ObjectiveTest, EvaluateOne) {
  SumObjective objective(2, 2);
  EXPECT_EQ(objective.EvaluateOne(std::vector<double>{0.25, 0.5}), 0.75);
  EXPECT_EQ(objective.evaluations(), 1u);
}

TEST(ObjectiveTest, UncertaintyIsNanWithoutAnEstimateAndFilledWithOne) {
  const std::vector<double> points = {0.1, 0.2};
  std::vector<double> values(2);
  std::vector<double> uncertainty(2, 5.0);
  SumObjective without(1, 10);
  without.Evaluate(points, values, uncertainty);
  EXPECT_TRUE(std::isnan(uncertainty[0]) && std::isnan(uncertainty[1]));
  SumObjective with(1, 10, true);
  with.Evaluate(points, values, uncertainty);
  EXPECT_EQ(uncertainty, (std::vector<double>{0.0, 0.1}));
}

TEST(ObjectiveTest, MisuseIsAPreciseInvalidArgument) {
  SumObjective objective(2, 10);
  std::vector<double> values(2);
  EXPECT_EQ(InvalidArgumentOf([&] {
              objective.Evaluate(std::vector<double>{0.1, 0.2, 0.3}, values);
            }),
            "Objective::Evaluate: 3 coordinates for 2 values of dimension 2");
  std::vector<double> uncertainty(1);
  EXPECT_EQ(InvalidArgumentOf([&] { objective.Evaluate(std::vector<double>(4, 0.5), values, uncertainty); }),
            "Objective::Evaluate: 1 uncertainties for 2 values");
  EXPECT_EQ(InvalidArgumentOf([&] {
              objective.Evaluate(std::vector<double>{0.1, 0.2, 0.3, 1.5}, values);
            }),
            "Objective::Evaluate: point 1, parameter 1 = 1.5 is outside [0, 1]");
  EXPECT_EQ(InvalidArgumentOf([&] {
              objective.Evaluate(std::vector<double>{std::numeric_limits<double>::quiet_NaN(), 0.2, 0.3, 0.4}, values);
            }),
            "Objective::Evaluate: point 0, parameter 0 = nan is outside [0, 1]");
  EXPECT_EQ(objective.evaluations(), 0u);  // a refused call costs nothing
  EXPECT_EQ(InvalidArgumentOf([] { SumObjective(0, 1); }), "Objective: dim must be at least 1");
  EXPECT_EQ(InvalidArgumentOf([] { SumObjective(1, 0); }), "Objective: budget must be at least 1 evaluation");
}

TEST(EvaluateInBatchesTest, CutsTheLastBatchAndStopsAtTheBudget) {
  SumObjective objective(2, 8);
  BestPoint best(2);
  double next = 0.0;  // points 0.00, 0.01, 0.02, ...: the last one evaluated is the best
  const auto fill = [&](std::span<double> points) {
    EXPECT_EQ(points.size() % 2, 0u);
    for (double& x : points) x = (next += 0.01);
  };
  EXPECT_EQ(EvaluateInBatches(objective, 7, 3, best, fill), 7u);
  EXPECT_EQ(objective.batches, (std::vector<std::size_t>{3, 3, 1}));
  EXPECT_NEAR(best.point()[1], 0.14, 1e-12);
  EXPECT_EQ(EvaluateInBatches(objective, 5, 4, best, fill), 1u);  // one evaluation was left
  EXPECT_EQ(objective.batches, (std::vector<std::size_t>{3, 3, 1, 1}));
  EXPECT_NEAR(best.point()[1], 0.16, 1e-12);
}

TEST(RngTest, ValuesDependOnlyOnTheSeed) {
  Rng a(2024);
  Rng b(2024);
  Rng c(2025);
  for (int i = 0; i < 100; ++i) {
    const double x = a.Uniform();
    EXPECT_EQ(x, b.Uniform());
    EXPECT_NE(x, c.Uniform());
  }
  // The engine is the standard's: its 10000th output from the default seed is fixed by [rand.predef].
  Rng standard(5489u);
  standard.engine().discard(9999);
  EXPECT_EQ(standard.engine()(), 9981545732273789042ULL);
}

TEST(RngTest, UniformIsAFixedMappingOfTheEngine) {
  Rng rng(7);
  std::mt19937_64 engine(7);
  EXPECT_EQ(rng.Uniform(), static_cast<double>(engine() >> 11) * 0x1.0p-53);
  EXPECT_EQ(rng.Uniform(2.0, 4.0), 2.0 + 2.0 * (static_cast<double>(engine() >> 11) * 0x1.0p-53));
}

TEST(RngTest, UniformIntIsUnbiasedAndInRange) {
  Rng rng(11);
  EXPECT_EQ(rng.UniformInt(1), 0u);
  EXPECT_THROW(rng.UniformInt(0), std::invalid_argument);
  constexpr int kDraws = 60000;
  std::vector<int> counts(6);
  for (int i = 0; i < kDraws; ++i) ++counts[rng.UniformInt(6)];
  for (int count : counts) EXPECT_NEAR(count, kDraws / 6, 5 * std::sqrt(kDraws / 6.0));  // 5 sigma
  // n just above 2^63: a plain modulo would give the lower half twice the weight.
  const std::uint64_t n = (1ULL << 63) + (1ULL << 62);
  int low = 0;
  for (int i = 0; i < 20000; ++i) low += rng.UniformInt(n) < n / 2;
  EXPECT_NEAR(low, 10000, 5 * std::sqrt(5000.0));
}

TEST(RngTest, NormalHasMeanZeroAndUnitVariance) {
  Rng rng(3);
  constexpr int kDraws = 200000;
  double sum = 0.0;
  double sum_sq = 0.0;
  for (int i = 0; i < kDraws; ++i) {
    const double x = rng.Normal();
    sum += x;
    sum_sq += x * x;
  }
  const double mean = sum / kDraws;
  EXPECT_NEAR(mean, 0.0, 5.0 / std::sqrt(kDraws));
  EXPECT_NEAR(sum_sq / kDraws - mean * mean, 1.0, 5.0 * std::sqrt(2.0 / kDraws));
}

TEST(BestPointTest, KeepsTheLargestFiniteValueAndTheEarlierOnATie) {
  BestPoint best(2);
  EXPECT_FALSE(best.found());
  EXPECT_EQ(best.point(), (std::vector<double>{0.5, 0.5}));
  const std::vector<double> points = {0.1, 0.1, 0.2, 0.2, 0.3, 0.3, 0.4, 0.4};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  best.Update(points, std::vector<double>{1.0, nan, 3.0, 3.0}, 4);
  EXPECT_EQ(best.value(), 3.0);
  EXPECT_EQ(best.point(), (std::vector<double>{0.3, 0.3}));
  best.Update(points, std::vector<double>{1.0, 9.0, 0.0, 0.0}, 1);  // only the first point counts
  EXPECT_EQ(best.value(), 3.0);
  const OptimizeResult answer = best.Answer(Status::kBudgetSpent, "done");
  EXPECT_EQ(answer.params, (std::vector<double>{0.3, 0.3}));
  EXPECT_EQ(answer.status, Status::kBudgetSpent);
  EXPECT_EQ(answer.message, "done");
}

TEST(BestPointTest, NoValueAtAllIsAFailure) {
  BestPoint best(1);
  best.Update(std::vector<double>{0.2}, std::vector<double>{std::numeric_limits<double>::quiet_NaN()}, 1);
  const OptimizeResult answer = best.Answer(Status::kConverged, "done");
  EXPECT_EQ(answer.status, Status::kFailed);
  EXPECT_EQ(answer.message, "no evaluated point had a value");
}

}  // namespace
