// A stochastic hill climber, as a complete eqbench plugin. From the centre of the box it tries
// `batch` Gaussian steps of size `step` around the current point (one objective call per batch),
// moves to the best of them when it beats the current point, and halves the step when none does.
// It stops when the budget is spent or the step falls below `min_step`.
#include <algorithm>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <eqbench/sdk/fields.hpp>
#include <eqbench/sdk/plugin.hpp>

namespace hill_climb {

// Hyperparameters, with their defaults.
struct HillClimbConfig {
  std::size_t batch = 16;
  double step = 0.2;
  double min_step = 1e-3;
};

// Each option once: the member it sets, its name, range, where its default comes from, its doc.
const eqbench::sdk::FieldTable<HillClimbConfig>& Fields() {
  using C = HillClimbConfig;
  constexpr auto kOurs = eqbench::sdk::OptionOrigin::kOurs;
  static const auto fields =
      eqbench::sdk::FieldTable<C>()
          .Int(&C::batch, "batch", 1, 10000, kOurs, "candidate steps per objective call")
          .Double(&C::step, "step", 0.0, 1.0, kOurs, "initial standard deviation of a step, per parameter")
          .Double(&C::min_step, "min_step", 0.0, 1.0, kOurs, "stop when the step falls below this");
  return fields;
}

eqbench::sdk::OptionsSchema Schema() { return Fields().Schema(); }

class HillClimb final : public eqbench::sdk::Optimizer {
 public:
  explicit HillClimb(const eqbench::sdk::Options& options) : config_(Fields().Read(options)) {
    // A rule the schema cannot express: the constructor says what is wrong, the host shows it.
    if (!(config_.min_step < config_.step)) throw std::invalid_argument("hill_climb: min_step must be below step");
  }

  eqbench::sdk::OptimizeResult Optimize(eqbench::sdk::Task& task) override {
    eqbench::sdk::Objective& objective = task.objective;
    const std::size_t dim = objective.dim();
    eqbench::sdk::BestPoint best(dim);  // the current point: starts at the centre of the box

    std::vector<double> centre(dim, 0.5);
    double value = 0.0;
    objective.Evaluate(centre, std::span(&value, 1));
    best.Update(centre, std::span(&value, 1), 1);

    std::vector<double> candidates(config_.batch * dim);
    std::vector<double> values(config_.batch);
    double step = config_.step;
    while (!objective.budget_spent() && step >= config_.min_step) {
      for (std::size_t i = 0; i < candidates.size(); ++i)
        candidates[i] = std::clamp(best.point()[i % dim] + step * task.rng.Normal(), 0.0, 1.0);
      const double before = best.value();
      best.Update(candidates, values, objective.Evaluate(candidates, values));
      if (!(best.value() > before)) step /= 2;
    }
    return best.Answer(objective.budget_spent() ? eqbench::sdk::Status::kBudgetSpent : eqbench::sdk::Status::kConverged,
                       "stopped at a step of " + eqbench::sdk::NumberText(step));
  }

 private:
  const HillClimbConfig config_;
};

}  // namespace hill_climb

EQBENCH_PLUGIN(hill_climb::HillClimb, "hill_climb", "1.0.0",
               "Stochastic hill climbing with batched Gaussian steps and a halving step size", hill_climb::Schema)
