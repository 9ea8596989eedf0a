// Any derivative-free NLopt algorithm by name, maximizing the objective over [0,1]^d from the centre
// of the box (for the DFE, the no-equalization point). NLopt asks for one point at a time, so each
// evaluation is a batch of one. The budget reaches NLopt twice: as its maxeval, and as a forced
// stop should NLopt ask for a point once the objective's budget is spent.
#include <algorithm>
#include <climits>
#include <cstddef>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlopt.hpp>

#include "eqbench/sdk/fields.hpp"
#include "eqbench/sdk/plugin.hpp"
#include "eqbench/search/tracked_objective.hpp"

namespace eqbench::plugins {

// The algorithms accepted: NLopt's derivative-free ones that honour bounds. Not LN_NEWUOA (it
// ignores bounds), not the AUGLAG family (it exists for constraints), nothing that needs gradients.
const std::vector<std::string> kNloptAlgorithms = {"GN_DIRECT",        "GN_DIRECT_L",        "GN_DIRECT_L_RAND",
                                                   "GN_DIRECT_NOSCAL", "GN_DIRECT_L_NOSCAL", "GN_DIRECT_L_RAND_NOSCAL",
                                                   "GN_ORIG_DIRECT",   "GN_ORIG_DIRECT_L",   "GN_CRS2_LM",
                                                   "GN_MLSL",          "GN_MLSL_LDS",        "G_MLSL",
                                                   "G_MLSL_LDS",       "GN_ISRES",           "GN_ESCH",
                                                   "LN_PRAXIS",        "LN_COBYLA",          "LN_NEWUOA_BOUND",
                                                   "LN_NELDERMEAD",    "LN_SBPLX",           "LN_BOBYQA"};
const std::vector<std::string> kNloptLocalAlgorithms = {"LN_PRAXIS",     "LN_COBYLA", "LN_NEWUOA_BOUND",
                                                        "LN_NELDERMEAD", "LN_SBPLX",  "LN_BOBYQA"};

// Hyperparameters: the algorithms' own are NLopt's defaults.
struct NloptConfig {
  std::string algorithm = "GN_DIRECT_L";
  std::string local_algorithm = "LN_COBYLA";  // NLopt's default for GN_MLSL
  double xtol_rel = 1e-4;
  unsigned population = 0;
};

const sdk::FieldTable<NloptConfig>& NloptFields() {
  using C = NloptConfig;
  constexpr sdk::OptionOrigin kOurs = sdk::OptionOrigin::kOurs;
  static const auto fields =
      sdk::FieldTable<C>()
          .String(&C::algorithm, "algorithm", kNloptAlgorithms, kOurs,
                  "NLopt algorithm, named without the NLOPT_ prefix")
          .String(&C::local_algorithm, "local_algorithm", kNloptLocalAlgorithms, kOurs,
                  "local searches of the MLSL algorithms (LN_COBYLA: NLopt's default for GN_MLSL)")
          .Double(&C::xtol_rel, "xtol_rel", 0.0, 1.0, kOurs,
                  "relative step below which a search (and each MLSL local search) has converged; 0: off")
          .Int(&C::population, "population", 0, 100000, kOurs,
               "points per iteration of CRS2, ISRES, ESCH and MLSL; 0: NLopt's choice");
  return fields;
}

sdk::OptionsSchema NloptSchema() { return NloptFields().Schema(); }

nlopt::algorithm AlgorithmNamed(const std::string& name) {
  const nlopt_algorithm algorithm = nlopt_algorithm_from_string(name.c_str());
  if (algorithm < 0) throw std::invalid_argument("nlopt: this NLopt build has no algorithm " + name);
  return static_cast<nlopt::algorithm>(algorithm);
}

constexpr bool UsesLocalAlgorithm(nlopt::algorithm algorithm) {
  return algorithm == nlopt::GN_MLSL || algorithm == nlopt::GN_MLSL_LDS || algorithm == nlopt::G_MLSL ||
         algorithm == nlopt::G_MLSL_LDS;
}

class NloptSearch final : public sdk::Optimizer {
 public:
  explicit NloptSearch(const sdk::Options& options)
      : config_(NloptFields().Read(options)),
        algorithm_(AlgorithmNamed(config_.algorithm)),
        local_algorithm_(AlgorithmNamed(config_.local_algorithm)) {}

  sdk::OptimizeResult Optimize(sdk::Task& task) override {
    search::TrackedObjective objective(task.objective);
    const auto dim = static_cast<unsigned>(objective.dim());

    // NLopt's random numbers are per thread: seed them here, on the thread that optimizes.
    nlopt::srand(static_cast<unsigned long>(task.rng.engine()()));

    nlopt::opt optimizer(algorithm_, dim);
    optimizer.set_lower_bounds(sdk::Objective::kLowerBound);
    optimizer.set_upper_bounds(sdk::Objective::kUpperBound);
    CallbackState state{&objective, nullptr};
    optimizer.set_max_objective(EvaluateForNlopt, &state);
    // A spent budget would make maxeval 0, "no limit" to NLopt: the callback's forced stop holds then.
    optimizer.set_maxeval(static_cast<int>(std::min<std::size_t>(objective.remaining(), INT_MAX)));
    optimizer.set_xtol_rel(config_.xtol_rel);
    if (config_.population > 0) optimizer.set_population(config_.population);
    if (UsesLocalAlgorithm(algorithm_)) {
      nlopt::opt local(local_algorithm_, dim);
      local.set_xtol_rel(config_.xtol_rel);
      optimizer.set_local_optimizer(local);
    }

    std::vector<double> x(dim, 0.5);
    double value = 0.0;
    nlopt::result result = nlopt::FAILURE;
    try {
      result = optimizer.optimize(x, value);
    } catch (const nlopt::forced_stop&) {
      result = nlopt::FORCED_STOP;
    } catch (const nlopt::roundoff_limited&) {
      result = nlopt::ROUNDOFF_LIMITED;
    } catch (const std::exception& e) {
      return objective.Answer(sdk::Status::kFailed, config_.algorithm + ": " + e.what());
    }
    if (state.error) std::rethrow_exception(state.error);

    const std::string outcome =
        config_.algorithm + " (" + nlopt_result_to_string(static_cast<nlopt_result>(result)) + ")";
    if (objective.budget_spent()) return objective.Answer(sdk::Status::kBudgetSpent, "budget spent: " + outcome);
    if (result == nlopt::MAXEVAL_REACHED)
      return objective.Answer(sdk::Status::kMaxIterations, outcome);  // maxeval capped at INT_MAX
    return objective.Answer(sdk::Status::kConverged, "converged: " + outcome);
  }

 private:
  // What the callback shares with Optimize: the objective, and the first exception it met (NLopt
  // swallows exceptions thrown by callbacks, so it is carried out by hand).
  struct CallbackState {
    search::TrackedObjective* objective;
    std::exception_ptr error;
  };

  static double EvaluateForNlopt(unsigned dim, const double* x, double* /*gradient: never asked for*/, void* data) {
    auto& state = *static_cast<CallbackState*>(data);
    std::optional<double> value;
    try {
      // NLopt keeps these algorithms within the bounds up to rounding, which the objective would refuse.
      std::vector<double> point(x, x + dim);
      for (double& coordinate : point)
        coordinate = std::clamp(coordinate, sdk::Objective::kLowerBound, sdk::Objective::kUpperBound);
      value = state.objective->EvaluateOne(point);
    } catch (...) {
      state.error = std::current_exception();
    }
    if (!value) throw nlopt::forced_stop();
    return *value;
  }

  const NloptConfig config_;
  nlopt::algorithm algorithm_;
  nlopt::algorithm local_algorithm_;
};

}  // namespace eqbench::plugins

EQBENCH_PLUGIN(eqbench::plugins::NloptSearch, "nlopt", "1.0.0",
               "NLopt's derivative-free algorithms by name (DIRECT-L by default), on [0,1]^d from the centre",
               eqbench::plugins::NloptSchema)
