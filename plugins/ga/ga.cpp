// Genetic algorithm, as in the paper's appendix "Genetic Algorithm Implementation": a population of
// 25 chromosomes (one gene per normalized parameter), roulette-wheel selection, crossover at fixed
// genes (single-point at gene 2 for DFE, d = 4; two-point at genes 3 and 6 for CTLE+DFE, d = 8),
// uniform additive mutation in [-0.1, 0.1], and a stop when the population's best fitness zeta_t
// changes by at most 0.0025 for 10 generations in a row. Each generation's offspring are evaluated
// as one batch.
//
// The stop rule's tolerance is relative: the appendix's fitness is the window-area improvement of
// its experimental setup, in percent of the raw window's area, so its 0.0025 is 0.0025 % of that
// area; the objective here returns the area itself (mV·ps for the true eye) and the plugin does not
// know the raw area, so a change counts as a stall when it is at most tolerance_percent % of
// |zeta_{t-1}| (the best area, not the raw one: a rule more eager to stop by their ratio).
//
// What the appendix leaves open, and the choices made here:
// - mutation probability: each gene mutates with probability mutation_genes / d, one mutated gene
//   per child on average by default (the usual 1/L rule for a chromosome of L genes);
// - elitism: the best chromosome survives unchanged (so zeta_t never falls and the stop rule reads
//   "no gain above the tolerance for 10 generations");
// - the fitness shift that roulette on maximized values of either sign needs: slices of size
//   f_i - min_j f_j ("windowing"), uniform when all fitnesses are equal;
// - crossover is applied to every pair, and any other d crosses over at gene d / 2.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "eqbench/sdk/fields.hpp"
#include "eqbench/sdk/plugin.hpp"
#include "eqbench/search/tracked_objective.hpp"

namespace eqbench::plugins {

// Hyperparameters; the defaults are the appendix's where it gives one (see above for the others).
struct GeneticAlgorithmConfig {
  std::size_t population = 25;
  std::size_t elites = 1;
  double mutation_genes = 1.0;
  double mutation_range = 0.1;
  double tolerance_percent = 0.0025;
  std::int64_t patience = 10;
};

const sdk::FieldTable<GeneticAlgorithmConfig>& GeneticAlgorithmFields() {
  using C = GeneticAlgorithmConfig;
  constexpr sdk::OptionOrigin kPaper = sdk::OptionOrigin::kPaper, kOurs = sdk::OptionOrigin::kOurs;
  static const auto fields =
      sdk::FieldTable<C>()
          .Int(&C::population, "population", 2, 100000, kPaper, "chromosomes per generation")
          .Int(&C::elites, "elites", 0, {}, kOurs,
               "best chromosomes copied unchanged into the next generation (fewer than population)")
          .Double(&C::mutation_genes, "mutation_genes", 0.0, {}, kOurs,
                  "expected mutated genes per child: each gene mutates with probability mutation_genes / d")
          .Double(&C::mutation_range, "mutation_range", 0.0, 1.0, kPaper,
                  "a mutation adds U(-mutation_range, mutation_range) to the gene, then clamps to [0, 1]")
          .Double(&C::tolerance_percent, "tolerance_percent", 0.0, {}, kPaper,
                  "a change of the best fitness of at most this percentage of |best| is a stall")
          .Int(&C::patience, "patience", 1, {}, kPaper, "stop after this many stalled generations in a row");
  return fields;
}

sdk::OptionsSchema GeneticAlgorithmSchema() { return GeneticAlgorithmFields().Schema(); }

// The genes at which crossover switches from one parent to the other.
std::vector<std::size_t> CrossoverPoints(std::size_t dim) {
  if (dim == 8) return {3, 6};  // CTLE+DFE: two-point crossover
  return {dim / 2};             // DFE (d = 4): single-point crossover at gene 2
}

// Roulette wheel over windowed fitness: slice i is f_i - min_j f_j (over the finite fitnesses), so
// values of either sign give non-negative slices, the worst chromosome's empty; a chromosome without
// a finite fitness gets an empty slice too. Uniform when every slice is empty.
class RouletteWheel {
 public:
  explicit RouletteWheel(const std::vector<double>& fitness) : cumulative_(fitness.size()) {
    double worst = std::numeric_limits<double>::infinity();
    for (double f : fitness) {
      if (std::isfinite(f)) worst = std::min(worst, f);
    }
    double total = 0.0;
    for (std::size_t i = 0; i < fitness.size(); ++i)
      cumulative_[i] = total += std::isfinite(fitness[i]) ? fitness[i] - worst : 0.0;
    if (!(total > 0.0)) std::iota(cumulative_.begin(), cumulative_.end(), 1.0);
  }

  std::size_t Spin(sdk::Rng& rng) const {
    const double ball = rng.Uniform() * cumulative_.back();
    const auto slice = std::upper_bound(cumulative_.begin(), cumulative_.end(), ball) - cumulative_.begin();
    return std::min(static_cast<std::size_t>(slice), cumulative_.size() - 1);
  }

 private:
  std::vector<double> cumulative_;
};

class GeneticAlgorithm final : public sdk::Optimizer {
 public:
  explicit GeneticAlgorithm(const sdk::Options& options)
      : config_(GeneticAlgorithmFields().Read(options)), tolerance_(config_.tolerance_percent / 100.0) {
    if (config_.elites >= config_.population) {
      throw std::invalid_argument("ga: elites (" + std::to_string(config_.elites) +
                                  ") must be fewer than population (" + std::to_string(config_.population) + ")");
    }
  }

  sdk::OptimizeResult Optimize(sdk::Task& task) override {
    search::TrackedObjective objective(task.objective);
    const std::size_t dim = objective.dim();
    sdk::Rng& rng = task.rng;

    std::vector<double> population = search::UniformPoints(config_.population, dim, rng);
    std::vector<double> fitness(config_.population);
    Evaluate(objective, population, fitness);
    if (objective.budget_spent())
      return objective.Answer(sdk::Status::kBudgetSpent, "budget spent in the initial population");
    double previous_best = *std::max_element(fitness.begin(), fitness.end());

    std::int64_t stalls = 0;
    for (std::int64_t generation = 1;; ++generation) {
      const std::vector<double> offspring = Offspring(population, fitness, dim, rng);
      std::vector<double> offspring_fitness(config_.population - config_.elites);
      Evaluate(objective, offspring, offspring_fitness);
      const std::string done = std::to_string(generation) + " generations of " + std::to_string(config_.population);
      if (objective.budget_spent()) return objective.Answer(sdk::Status::kBudgetSpent, "budget spent after " + done);
      Survive(offspring, offspring_fitness, dim, population, fitness);

      const double best = *std::max_element(fitness.begin(), fitness.end());
      stalls = std::abs(best - previous_best) <= tolerance_ * std::abs(previous_best) ? stalls + 1 : 0;
      previous_best = best;
      if (stalls >= config_.patience) {
        return objective.Answer(sdk::Status::kConverged, "converged after " + done + ": the best changed by at most " +
                                                             sdk::NumberText(100.0 * tolerance_) + " % for " +
                                                             std::to_string(config_.patience) + " generations");
      }
    }
  }

 private:
  // The children of one generation: parents by roulette, crossover of every pair into two children
  // (the second child of the last pair is dropped when their number is odd), then mutation.
  std::vector<double> Offspring(const std::vector<double>& population, const std::vector<double>& fitness,
                                std::size_t dim, sdk::Rng& rng) const {
    const std::vector<std::size_t> cuts = CrossoverPoints(dim);
    const double mutation_rate = std::min(1.0, config_.mutation_genes / static_cast<double>(dim));
    const RouletteWheel wheel(fitness);
    const std::size_t children = config_.population - config_.elites;
    std::vector<double> offspring(children * dim);
    std::vector<double> dropped(dim);
    for (std::size_t child = 0; child < children; child += 2) {
      const double* mother = &population[wheel.Spin(rng) * dim];
      const double* father = &population[wheel.Spin(rng) * dim];
      double* first = &offspring[child * dim];
      double* second = child + 1 < children ? &offspring[(child + 1) * dim] : dropped.data();
      for (std::size_t gene = 0, cuts_passed = 0; gene < dim; ++gene) {
        while (cuts_passed < cuts.size() && cuts[cuts_passed] <= gene) ++cuts_passed;
        const bool swapped = cuts_passed % 2 == 1;
        first[gene] = swapped ? father[gene] : mother[gene];
        second[gene] = swapped ? mother[gene] : father[gene];
      }
    }
    for (double& gene : offspring) {
      if (rng.Uniform() < mutation_rate)
        gene = std::clamp(gene + rng.Uniform(-config_.mutation_range, config_.mutation_range), 0.0, 1.0);
    }
    return offspring;
  }

  // The next generation, in place: the elites unchanged (not evaluated again), then the offspring.
  void Survive(const std::vector<double>& offspring, const std::vector<double>& offspring_fitness, std::size_t dim,
               std::vector<double>& population, std::vector<double>& fitness) const {
    std::vector<std::size_t> ranking(config_.population);
    std::iota(ranking.begin(), ranking.end(), std::size_t{0});
    std::stable_sort(ranking.begin(), ranking.end(),
                     [&](std::size_t a, std::size_t b) { return fitness[a] > fitness[b]; });
    std::vector<double> next_population;
    std::vector<double> next_fitness;
    for (std::size_t e = 0; e < config_.elites; ++e) {
      next_population.insert(next_population.end(), population.begin() + ranking[e] * dim,
                             population.begin() + (ranking[e] + 1) * dim);
      next_fitness.push_back(fitness[ranking[e]]);
    }
    next_population.insert(next_population.end(), offspring.begin(), offspring.end());
    next_fitness.insert(next_fitness.end(), offspring_fitness.begin(), offspring_fitness.end());
    population = std::move(next_population);
    fitness = std::move(next_fitness);
  }

  // Evaluates a batch; a NaN fitness becomes -infinity, the worst, so that ranking and the
  // roulette stay well defined.
  static void Evaluate(search::TrackedObjective& objective, const std::vector<double>& points,
                       std::vector<double>& fitness) {
    objective.Evaluate(points, fitness);
    for (double& f : fitness) {
      if (std::isnan(f)) f = -std::numeric_limits<double>::infinity();
    }
  }

  const GeneticAlgorithmConfig config_;
  double tolerance_;  // a fraction of |best|
};

}  // namespace eqbench::plugins

EQBENCH_PLUGIN(eqbench::plugins::GeneticAlgorithm, "ga", "1.0.0",
               "Genetic algorithm (the paper's appendix: population 25, roulette wheel, crossover at fixed genes, "
               "mutation in [-0.1, 0.1])",
               eqbench::plugins::GeneticAlgorithmSchema)
