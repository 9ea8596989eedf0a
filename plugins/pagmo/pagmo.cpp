// pagmo2's single-objective, box-constrained algorithms by name (CMA-ES by default), on a pagmo
// problem that wraps the objective, negated because pagmo minimizes. The initial population is
// evaluated as one batch, and so is every generation of pso_gen (the one algorithm here that takes
// a batch evaluator); the others ask pagmo's problem for one point at a time.
//
// pagmo cannot stop an algorithm from inside a fitness call, so the budget is kept twice: the
// number of generations is what the budget pays for, and a fitness call once the budget is spent
// unwinds the algorithm with a signal that Optimize catches.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/bee_colony.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/de.hpp>
#include <pagmo/algorithms/de1220.hpp>
#include <pagmo/algorithms/gwo.hpp>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/algorithms/xnes.hpp>
#include <pagmo/batch_evaluators/member_bfe.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/threading.hpp>

#include "eqbench/sdk/fields.hpp"
#include "eqbench/sdk/plugin.hpp"
#include "eqbench/search/tracked_objective.hpp"

namespace eqbench::plugins {

// One pagmo algorithm: its name, the smallest population it accepts, the evaluations one
// individual costs per generation, and how to build it for a number of generations. Everything
// else is pagmo's default, except that CMA-ES and xNES keep their samples inside the bounds.
struct PagmoAlgorithm {
  std::string name;
  std::int64_t min_population;
  std::int64_t evaluations_per_individual;
  std::function<pagmo::algorithm(unsigned generations)> make;
};

const std::vector<PagmoAlgorithm>& PagmoAlgorithms() {
  static const std::vector<PagmoAlgorithm> algorithms = {
      {"cmaes", 5, 1,
       [](unsigned g) { return pagmo::algorithm{pagmo::cmaes(g, -1, -1, -1, -1, 0.5, 1e-6, 1e-6, false, true)}; }},
      {"xnes", 4, 1,
       [](unsigned g) { return pagmo::algorithm{pagmo::xnes(g, -1, -1, -1, -1, 1e-6, 1e-6, false, true)}; }},
      {"de", 5, 1, [](unsigned g) { return pagmo::algorithm{pagmo::de(g)}; }},
      {"sade", 7, 1, [](unsigned g) { return pagmo::algorithm{pagmo::sade(g)}; }},
      {"de1220", 7, 1, [](unsigned g) { return pagmo::algorithm{pagmo::de1220(g)}; }},
      {"pso", 2, 1, [](unsigned g) { return pagmo::algorithm{pagmo::pso(g)}; }},
      {"pso_gen", 2, 1,
       [](unsigned g) {
         pagmo::pso_gen swarm(g);
         swarm.set_bfe(pagmo::bfe{pagmo::member_bfe{}});  // the whole swarm as one batch
         return pagmo::algorithm{swarm};
       }},
      {"sga", 2, 1, [](unsigned g) { return pagmo::algorithm{pagmo::sga(g)}; }},
      {"gwo", 3, 1, [](unsigned g) { return pagmo::algorithm{pagmo::gwo(g)}; }},
      {"bee_colony", 2, 2, [](unsigned g) { return pagmo::algorithm{pagmo::bee_colony(g)}; }},
  };
  return algorithms;
}

std::vector<std::string> PagmoAlgorithmNames() {
  std::vector<std::string> names;
  for (const PagmoAlgorithm& algorithm : PagmoAlgorithms()) names.push_back(algorithm.name);
  return names;
}

// Hyperparameters: the algorithms' own are pagmo's defaults.
struct PagmoConfig {
  std::string algorithm = "cmaes";
  std::int64_t population = 20;
  std::int64_t generations = 0;
};

const sdk::FieldTable<PagmoConfig>& PagmoFields() {
  using C = PagmoConfig;
  constexpr sdk::OptionOrigin kOurs = sdk::OptionOrigin::kOurs;
  static const auto fields =
      sdk::FieldTable<C>()
          .String(&C::algorithm, "algorithm", PagmoAlgorithmNames(), kOurs, "pagmo algorithm")
          .Int(&C::population, "population", 2, 100000, kOurs,
               "individuals (at least 5 for cmaes and de, 7 for sade and de1220, 4 for xnes, 3 for gwo)")
          .Int(&C::generations, "generations", 0, 1 << 30, kOurs,
               "generations at most; 0: as many as the budget pays for");
  return fields;
}

sdk::OptionsSchema PagmoSchema() { return PagmoFields().Schema(); }

// Unwinds pagmo's evolve once the budget is spent. Not a std::exception, so that nothing on the
// way mistakes it for an error.
struct BudgetSpentSignal {};

// The objective as a pagmo problem on [0,1]^d.
class ObjectiveProblem {
 public:
  ObjectiveProblem() = default;  // pagmo requires one
  explicit ObjectiveProblem(search::TrackedObjective& objective) : objective_(&objective) {}

  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const std::optional<double> value = objective_->EvaluateOne(x);
    if (!value) throw BudgetSpentSignal{};
    return {-*value};
  }

  pagmo::vector_double batch_fitness(const pagmo::vector_double& points_row_major) const {
    pagmo::vector_double values(points_row_major.size() / objective_->dim());
    if (objective_->Evaluate(points_row_major, values) < values.size()) throw BudgetSpentSignal{};
    for (double& value : values) value = -value;
    return values;
  }

  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {pagmo::vector_double(objective_->dim(), sdk::Objective::kLowerBound),
            pagmo::vector_double(objective_->dim(), sdk::Objective::kUpperBound)};
  }

  // One thread only: the objective is not thread-safe, and the order of calls must be reproducible.
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::none; }
  std::string get_name() const { return "eqbench objective, negated"; }

 private:
  search::TrackedObjective* objective_ = nullptr;
};

class PagmoSearch final : public sdk::Optimizer {
 public:
  explicit PagmoSearch(const sdk::Options& options)
      : config_(PagmoFields().Read(options)), algorithm_(Find(config_.algorithm)) {
    if (config_.population < algorithm_.min_population) {
      throw std::invalid_argument("pagmo: " + algorithm_.name + " needs a population of at least " +
                                  std::to_string(algorithm_.min_population) + ", got " +
                                  std::to_string(config_.population));
    }
  }

  sdk::OptimizeResult Optimize(sdk::Task& task) override {
    search::TrackedObjective objective(task.objective);
    const auto population_seed = static_cast<unsigned>(task.rng.engine()() >> 32);
    const auto algorithm_seed = static_cast<unsigned>(task.rng.engine()() >> 32);

    // Without a generation count: the generations the budget pays for after the initial
    // population, the last one possibly cut short.
    const auto budget = static_cast<std::int64_t>(objective.remaining());
    const std::int64_t per_generation = algorithm_.evaluations_per_individual * config_.population;
    const std::int64_t affordable =
        (std::max<std::int64_t>(0, budget - config_.population) + per_generation - 1) / per_generation;
    const std::int64_t generations =
        config_.generations > 0 ? config_.generations : std::min<std::int64_t>(affordable, 1 << 30);

    const std::string run = algorithm_.name + " with " + std::to_string(config_.population) + " individuals";
    try {
      pagmo::population population(pagmo::problem{ObjectiveProblem(objective)}, pagmo::bfe{pagmo::member_bfe{}},
                                   static_cast<pagmo::population::size_type>(config_.population), population_seed);
      if (generations > 0) {
        pagmo::algorithm algorithm = algorithm_.make(static_cast<unsigned>(generations));
        algorithm.set_seed(algorithm_seed);
        algorithm.evolve(population);
      }
    } catch (const BudgetSpentSignal&) {
      return objective.Answer(sdk::Status::kBudgetSpent,
                              "budget spent: " + run + ", budget " + std::to_string(budget) +
                                  (budget < config_.population ? " below the population" : ""));
    }
    if (objective.budget_spent()) return objective.Answer(sdk::Status::kBudgetSpent, "budget spent: " + run);
    if (config_.generations > 0) {
      return objective.Answer(sdk::Status::kMaxIterations,
                              run + ", at most " + std::to_string(config_.generations) + " generations");
    }
    // Fewer evaluations than the generations would have cost: pagmo's own tolerances stopped it.
    return objective.Answer(sdk::Status::kConverged, "converged: " + run + " (pagmo's tolerances)");
  }

 private:
  static const PagmoAlgorithm& Find(const std::string& name) {
    for (const PagmoAlgorithm& algorithm : PagmoAlgorithms()) {
      if (algorithm.name == name) return algorithm;
    }
    throw std::invalid_argument("pagmo: unknown algorithm " + name);  // the schema's choices refuse it first
  }

  const PagmoConfig config_;
  const PagmoAlgorithm& algorithm_;
};

}  // namespace eqbench::plugins

EQBENCH_PLUGIN(eqbench::plugins::PagmoSearch, "pagmo", "1.0.0",
               "pagmo2's algorithms by name (CMA-ES by default: cmaes, xnes, de, sade, de1220, pso, pso_gen, sga, gwo, "
               "bee_colony)",
               eqbench::plugins::PagmoSchema)
