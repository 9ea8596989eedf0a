// Uniform random search: independent points drawn uniformly from [0,1]^d, evaluated a batch at a
// time until the budget (or max_evaluations) is spent; the answer is the best point seen. The
// simplest baseline, and the smallest complete plugin: read it first when writing one.
#include <cstddef>
#include <span>
#include <string>

#include "eqbench/sdk/fields.hpp"
#include "eqbench/sdk/plugin.hpp"

namespace eqbench::plugins {

// Hyperparameters.
struct RandomSearchConfig {
  std::size_t batch = 64;
  std::size_t max_evaluations = 0;
};

const sdk::FieldTable<RandomSearchConfig>& RandomSearchFields() {
  using C = RandomSearchConfig;
  constexpr sdk::OptionOrigin kOurs = sdk::OptionOrigin::kOurs;
  static const auto fields = sdk::FieldTable<C>()
                                 .Int(&C::batch, "batch", 1, 1'000'000, kOurs,
                                      "points per objective call (a batch costs less than its points one by one)")
                                 .Int(&C::max_evaluations, "max_evaluations", 0, {}, kOurs,
                                      "stop after this many evaluations; 0: spend the objective's whole budget");
  return fields;
}

sdk::OptionsSchema RandomSearchSchema() { return RandomSearchFields().Schema(); }

class RandomSearch final : public sdk::Optimizer {
 public:
  explicit RandomSearch(const sdk::Options& options) : config_(RandomSearchFields().Read(options)) {}

  sdk::OptimizeResult Optimize(sdk::Task& task) override {
    sdk::Objective& objective = task.objective;
    const bool capped = config_.max_evaluations != 0 && config_.max_evaluations < objective.remaining();
    const std::size_t total = capped ? config_.max_evaluations : objective.remaining();

    sdk::BestPoint best(objective.dim());
    sdk::EvaluateInBatches(objective, total, config_.batch, best, [&](std::span<double> points) {
      for (double& x : points) x = task.rng.Uniform();
    });
    return best.Answer(capped ? sdk::Status::kMaxIterations : sdk::Status::kBudgetSpent,
                       "best of " + std::to_string(total) + " uniform random points");
  }

 private:
  const RandomSearchConfig config_;
};

}  // namespace eqbench::plugins

EQBENCH_PLUGIN(eqbench::plugins::RandomSearch, "random", "1.0.0",
               "Uniform random search: the best of independent uniform points in [0,1]^d",
               eqbench::plugins::RandomSearchSchema)
