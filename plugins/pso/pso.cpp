// Particle swarm optimization, as in the paper's appendix "Particle Swarm Optimization Baseline
// Implementation": a global-best swarm whose inertia falls linearly, velocities and positions
// clamped, the whole swarm evaluated as one batch per iteration. For particle i, coordinate k:
//
//   v_ik <- clamp(w v_ik + c1 r1 (p_ik - x_ik) + c2 r2 (g_k - x_ik), -v_max, v_max),  r1, r2 ~ U(0, 1)
//   x_ik <- clamp(x_ik + v_ik, 0, 1)
//
// with p_i the particle's best position and g the swarm's best.
//
// The stop rule's tolerance is relative: the appendix's fitness is the window-area improvement as a
// fraction of the raw window's area, so its 0.001 is a thousandth of that area; the objective here
// returns the area itself (mV·ps for the true eye) and the plugin does not know the raw area, so an
// improvement counts as a stall when it is below tolerance x |best so far| (the best area, not the
// raw one: a rule more eager to stop by their ratio).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "eqbench/sdk/fields.hpp"
#include "eqbench/sdk/plugin.hpp"
#include "eqbench/search/tracked_objective.hpp"

namespace eqbench::plugins {

// Hyperparameters; every default is the appendix's.
struct ParticleSwarmConfig {
  std::size_t particles = 20;
  double inertia_start = 0.9;
  double inertia_end = 0.4;
  double c1 = 2.0;
  double c2 = 2.0;
  double max_velocity = 0.2;
  double tolerance = 0.001;
  std::int64_t patience = 15;
  std::int64_t max_iterations = 200;
};

const sdk::FieldTable<ParticleSwarmConfig>& ParticleSwarmFields() {
  using C = ParticleSwarmConfig;
  constexpr sdk::OptionOrigin kPaper = sdk::OptionOrigin::kPaper;
  static const auto fields =
      sdk::FieldTable<C>()
          .Int(&C::particles, "particles", 1, 100000, kPaper, "swarm size")
          .Double(&C::inertia_start, "inertia_start", 0.0, 2.0, kPaper, "inertia weight w at the first iteration")
          .Double(&C::inertia_end, "inertia_end", 0.0, 2.0, kPaper,
                  "inertia weight w at the last iteration (w falls linearly)")
          .Double(&C::c1, "c1", 0.0, 10.0, kPaper, "cognitive coefficient: pull towards the particle's own best")
          .Double(&C::c2, "c2", 0.0, 10.0, kPaper, "social coefficient: pull towards the swarm's best")
          .Double(&C::max_velocity, "max_velocity", 0.0, 1.0, kPaper,
                  "velocity bound per coordinate, as a fraction of the range [0, 1]")
          .Double(&C::tolerance, "tolerance", 0.0, {}, kPaper,
                  "an improvement of the swarm's best below tolerance x |best| is a stall")
          .Int(&C::patience, "patience", 1, {}, kPaper, "stop after this many stalled iterations in a row")
          .Int(&C::max_iterations, "max_iterations", 1, {}, kPaper, "swarm evaluations at most");
  return fields;
}

sdk::OptionsSchema ParticleSwarmSchema() { return ParticleSwarmFields().Schema(); }

class ParticleSwarm final : public sdk::Optimizer {
 public:
  explicit ParticleSwarm(const sdk::Options& options) : config_(ParticleSwarmFields().Read(options)) {
    if (!(config_.max_velocity > 0.0))
      throw std::invalid_argument("pso: max_velocity must be above 0 (particles would never move)");
  }

  sdk::OptimizeResult Optimize(sdk::Task& task) override {
    search::TrackedObjective objective(task.objective);
    const std::size_t dim = objective.dim();
    sdk::Rng& rng = task.rng;

    // Particles start uniformly in the box, velocities uniformly within the bound.
    std::vector<double> positions = search::UniformPoints(config_.particles, dim, rng);
    std::vector<double> velocities(config_.particles * dim);
    for (double& v : velocities) v = rng.Uniform(-config_.max_velocity, config_.max_velocity);
    std::vector<double> values(config_.particles);
    std::vector<double> personal_best = positions;
    std::vector<double> personal_best_value(config_.particles, -std::numeric_limits<double>::infinity());

    std::int64_t stalls = 0;
    for (std::int64_t iteration = 0; iteration < config_.max_iterations; ++iteration) {
      if (iteration > 0) Move(positions, velocities, personal_best, objective.best().point(), Inertia(iteration), rng);

      const double previous_best = objective.best().value();
      const std::size_t evaluated = objective.Evaluate(positions, values);
      for (std::size_t i = 0; i < evaluated; ++i) {
        if (!(values[i] > personal_best_value[i])) continue;
        personal_best_value[i] = values[i];
        std::copy_n(positions.begin() + i * dim, dim, personal_best.begin() + i * dim);
      }
      const std::string done =
          std::to_string(iteration + 1) + " iterations of " + std::to_string(config_.particles) + " particles";
      if (objective.budget_spent()) return objective.Answer(sdk::Status::kBudgetSpent, "budget spent after " + done);

      // The first iteration improves on -infinity, so it never counts as a stall.
      stalls = objective.best().value() - previous_best < config_.tolerance * std::abs(previous_best) ? stalls + 1 : 0;
      if (stalls >= config_.patience) {
        return objective.Answer(sdk::Status::kConverged, "converged after " + done +
                                                             ": the best improved by less than " +
                                                             sdk::NumberText(config_.tolerance) + " x |best| for " +
                                                             std::to_string(config_.patience) + " iterations");
      }
    }
    return objective.Answer(sdk::Status::kMaxIterations, std::to_string(config_.max_iterations) + " iterations");
  }

 private:
  // w at `iteration`: inertia_start at the first, inertia_end at the last.
  double Inertia(std::int64_t iteration) const {
    const double progress =
        static_cast<double>(iteration) / static_cast<double>(std::max<std::int64_t>(1, config_.max_iterations - 1));
    return config_.inertia_start + (config_.inertia_end - config_.inertia_start) * progress;
  }

  void Move(std::vector<double>& positions, std::vector<double>& velocities, const std::vector<double>& personal_best,
            const std::vector<double>& swarm_best, double inertia, sdk::Rng& rng) const {
    const std::size_t dim = swarm_best.size();
    for (std::size_t j = 0; j < positions.size(); ++j) {
      const double r1 = rng.Uniform();
      const double r2 = rng.Uniform();
      const double velocity = inertia * velocities[j] + config_.c1 * r1 * (personal_best[j] - positions[j]) +
                              config_.c2 * r2 * (swarm_best[j % dim] - positions[j]);
      velocities[j] = std::clamp(velocity, -config_.max_velocity, config_.max_velocity);
      positions[j] = std::clamp(positions[j] + velocities[j], 0.0, 1.0);
    }
  }

  const ParticleSwarmConfig config_;
};

}  // namespace eqbench::plugins

EQBENCH_PLUGIN(eqbench::plugins::ParticleSwarm, "pso", "1.0.0",
               "Particle swarm optimization (the paper's appendix: 20 particles, inertia 0.9 to 0.4, c1 = c2 = 2)",
               eqbench::plugins::ParticleSwarmSchema)
