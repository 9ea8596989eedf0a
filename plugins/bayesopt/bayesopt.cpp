// Bayesian optimization, the paper's baseline (appendix "Bayesian Optimization Baseline
// Implementation": a Gaussian-process surrogate, 200 iterations; the paper used GPflowOpt).
//
//   1. Initial design: a Latin hypercube of 2d + 1 points (each coordinate's range cut into as many
//      equal strata as points, one point per stratum, uniform within it, the strata of the
//      coordinates paired by independent random permutations), evaluated as one batch.
//   2. Then, one evaluation per iteration until max_evaluations (the design included) or the budget:
//      a. fit the GP's hyperparameters (gaussian_process.hpp: Matérn-5/2 ARD kernel with a noise
//         term, on standardized values) by maximizing the log marginal likelihood with Ceres'
//         L-BFGS, from the previous fit, a fixed guess and hyperparameter_starts random starts in
//         the box below (the previous fit alone can carry a poor local optimum of the likelihood on),
//         whenever the observations have grown by refit_growth since the last fit (in between, the
//         GP takes the new points at the last fit's hyperparameters; a fit costs O(n³) per
//         likelihood evaluation, so the geometric schedule keeps their total a few times the last);
//      b. maximize the expected improvement over the best observed value, in log form (the same
//         maximizer; the log does not underflow where the model is sure, so its gradient still
//         points somewhere): score ei_candidates uniform random points, then run NLopt's LD_LBFGS
//         (bounded, with the analytic gradient) from the best ei_starts of them;
//      c. evaluate the maximizer.
//   The answer is the best point evaluated. A value that is not finite (an evaluator that failed
//   there) enters the GP as the worst finite value observed, so that the search moves away from it;
//   while no value is finite, the next point is uniform random.
//
// Every random number (the design, the hyperparameter starts, the EI candidates) comes from the
// task's RNG; Ceres, NLopt's L-BFGS and Eigen are deterministic, so a seed gives one run.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <exception>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlopt.hpp>

#include "eqbench/bayesopt/gaussian_process.hpp"
#include "eqbench/sdk/fields.hpp"
#include "eqbench/sdk/plugin.hpp"
#include "eqbench/search/tracked_objective.hpp"

namespace eqbench::plugins {

// Hyperparameters.
struct BayesianOptimizationConfig {
  std::size_t max_evaluations = 200;  // the paper's 200 iterations
  std::size_t initial_points = 0;
  double margin = 0.0;
  Eigen::Index ei_candidates = 256;
  Eigen::Index ei_starts = 4;
  int ei_evaluations = 25;
  Eigen::Index hyperparameter_starts = 2;
  int hyperparameter_iterations = 50;  // Ceres' default
  double refit_growth = 1.25;
};

const sdk::FieldTable<BayesianOptimizationConfig>& BayesianOptimizationFields() {
  using C = BayesianOptimizationConfig;
  constexpr sdk::OptionOrigin kPaper = sdk::OptionOrigin::kPaper, kOurs = sdk::OptionOrigin::kOurs;
  static const auto fields =
      sdk::FieldTable<C>()
          .Int(&C::max_evaluations, "max_evaluations", 0, {}, kPaper,
               "evaluations at most, the initial design included (the paper's 200 iterations); 0: the whole budget")
          .Int(&C::initial_points, "initial_points", 0, {}, kOurs,
               "points of the initial Latin-hypercube design; 0: 2d + 1")
          .Double(&C::margin, "margin", 0.0, 10.0, kOurs,
                  "EI's improvement margin xi, in standard deviations of the observed values")
          .Int(&C::ei_candidates, "ei_candidates", 1, 1'000'000, kOurs,
               "uniform random points scored by EI to choose the starts of its maximization")
          .Int(&C::ei_starts, "ei_starts", 1, 1000, kOurs,
               "L-BFGS maximizations of EI (NLopt LD_LBFGS), from the best-scored candidates")
          .Int(&C::ei_evaluations, "ei_evaluations", 1, 100000, kOurs, "EI evaluations per L-BFGS maximization")
          .Int(&C::hyperparameter_starts, "hyperparameter_starts", 0, 1000, kOurs,
               "random starts of the likelihood maximization, besides the previous fit and the fixed guess")
          .Int(&C::hyperparameter_iterations, "hyperparameter_iterations", 1, 100000, kOurs,
               "L-BFGS iterations (Ceres) per start of the likelihood maximization")
          .Double(&C::refit_growth, "refit_growth", 1.0, {}, kOurs,
                  "refit the hyperparameters when the observations have grown by this factor (1: every evaluation)");
  return fields;
}

sdk::OptionsSchema BayesianOptimizationSchema() { return BayesianOptimizationFields().Schema(); }

// The box of the hyperparameters, for inputs in [0, 1] and standardized values: length-scales from
// a hundredth of the range (a finer structure 200 points cannot resolve) to ten ranges (the input
// barely matters); signal variance around the observed variance 1; noise variance from 1e-6 (a
// deterministic evaluator, and a floor that keeps K_y well conditioned) to the whole variance.
constexpr double kMinLengthScale = 0.01;
constexpr double kMaxLengthScale = 10.0;
constexpr double kMinSignalVariance = 0.05;
constexpr double kMaxSignalVariance = 20.0;
constexpr double kMinNoiseVariance = 1e-6;
constexpr double kMaxNoiseVariance = 1.0;
// The fixed guess every fit also starts from (and the GP's hyperparameters before the first fit):
// a length-scale of a fifth of the range, the observed variance, little noise.
constexpr double kGuessLengthScale = 0.2;
constexpr double kGuessNoiseVariance = 1e-3;

class BayesianOptimization final : public sdk::Optimizer {
 public:
  explicit BayesianOptimization(const sdk::Options& options) : config_(BayesianOptimizationFields().Read(options)) {}

  sdk::OptimizeResult Optimize(sdk::Task& task) override {
    search::TrackedObjective objective(task.objective);
    const auto dim = static_cast<Eigen::Index>(objective.dim());
    const bool capped = config_.max_evaluations != 0 && config_.max_evaluations < objective.remaining();
    const std::size_t total = capped ? config_.max_evaluations : objective.remaining();

    // 1. The initial design, one batch.
    const std::size_t design_size =
        std::min(total, config_.initial_points != 0 ? config_.initial_points : 2 * objective.dim() + 1);
    std::vector<double> design = LatinHypercube(design_size, objective.dim(), task.rng);
    std::vector<double> values(design_size);
    std::size_t spent = objective.Evaluate(design, values);
    Observations observed(dim);
    for (std::size_t i = 0; i < spent; ++i) observed.Add(design.data() + i * objective.dim(), values[i]);

    // 2. One point per iteration, where the expected improvement is largest.
    const bayesopt::HyperparameterFitOptions fit_options = FitOptions(dim);
    Eigen::VectorXd theta = GuessTheta(dim);
    double fitted_at = 0.0;  // observations at the last fit; 0: never fitted
    int fits = 0;
    while (spent < total && !objective.budget_spent()) {
      std::vector<double> next;
      if (!observed.any_finite()) {
        next = search::UniformPoints(1, objective.dim(), task.rng);
      } else {
        const Eigen::VectorXd values_for_model = observed.ValuesForModel();
        if (fitted_at == 0.0 || static_cast<double>(observed.size()) >= config_.refit_growth * fitted_at) {
          theta = FitHyperparameters(observed.points(), values_for_model, fits > 0 ? &theta : nullptr, fit_options,
                                     task.rng);
          fitted_at = static_cast<double>(observed.size());
          ++fits;
        }
        next = MaximizeExpectedImprovement(bayesopt::GaussianProcess(observed.points(), values_for_model, theta),
                                           task.rng);
      }
      double value = 0.0;
      if (objective.Evaluate(next, std::span(&value, 1)) == 0) break;
      ++spent;
      observed.Add(next.data(), value);
    }

    const std::string done = std::to_string(spent) + " evaluations (" + std::to_string(std::min(spent, design_size)) +
                             " of the initial design), " + std::to_string(fits) + " hyperparameter fits";
    if (objective.budget_spent()) return objective.Answer(sdk::Status::kBudgetSpent, "budget spent after " + done);
    return objective.Answer(sdk::Status::kMaxIterations, done);
  }

 private:
  // The evaluated points, one per column, and their values.
  class Observations {
   public:
    explicit Observations(Eigen::Index dim) : points_(dim, 0) {}
    void Add(const double* point, double value) {
      points_.conservativeResize(Eigen::NoChange, points_.cols() + 1);
      points_.col(points_.cols() - 1) = Eigen::Map<const Eigen::VectorXd>(point, points_.rows());
      values_.conservativeResize(values_.size() + 1);
      values_[values_.size() - 1] = value;
      if (std::isfinite(value)) worst_finite_ = any_finite() ? std::min(worst_finite_, value) : value;
    }
    Eigen::Index size() const { return points_.cols(); }
    bool any_finite() const { return std::isfinite(worst_finite_); }
    const Eigen::MatrixXd& points() const { return points_; }
    // The values, those that are not finite replaced by the worst finite one.
    Eigen::VectorXd ValuesForModel() const {
      return values_.unaryExpr([this](double v) { return std::isfinite(v) ? v : worst_finite_; });
    }

   private:
    Eigen::MatrixXd points_;
    Eigen::VectorXd values_;
    double worst_finite_ = std::numeric_limits<double>::quiet_NaN();
  };

  static std::vector<double> LatinHypercube(std::size_t count, std::size_t dim, sdk::Rng& rng) {
    std::vector<double> points(count * dim);
    std::vector<std::size_t> strata(count);
    for (std::size_t k = 0; k < dim; ++k) {
      std::iota(strata.begin(), strata.end(), std::size_t{0});
      for (std::size_t i = count; i > 1; --i) std::swap(strata[i - 1], strata[rng.UniformInt(i)]);  // Fisher-Yates
      for (std::size_t i = 0; i < count; ++i)
        points[i * dim + k] = (static_cast<double>(strata[i]) + rng.Uniform()) / static_cast<double>(count);
    }
    return points;
  }

  bayesopt::HyperparameterFitOptions FitOptions(Eigen::Index dim) const {
    bayesopt::HyperparameterFitOptions options;
    options.lower.setConstant(dim + 2, std::log(kMinLengthScale));
    options.upper.setConstant(dim + 2, std::log(kMaxLengthScale));
    options.lower[bayesopt::SignalIndex(dim)] = std::log(kMinSignalVariance);
    options.upper[bayesopt::SignalIndex(dim)] = std::log(kMaxSignalVariance);
    options.lower[bayesopt::NoiseIndex(dim)] = std::log(kMinNoiseVariance);
    options.upper[bayesopt::NoiseIndex(dim)] = std::log(kMaxNoiseVariance);
    options.max_iterations = config_.hyperparameter_iterations;
    return options;
  }

  static Eigen::VectorXd GuessTheta(Eigen::Index dim) {
    Eigen::VectorXd theta = Eigen::VectorXd::Constant(dim + 2, std::log(kGuessLengthScale));
    theta[bayesopt::SignalIndex(dim)] = 0.0;
    theta[bayesopt::NoiseIndex(dim)] = std::log(kGuessNoiseVariance);
    return theta;
  }

  // The best fit from the previous fit (when there is one), the fixed guess and random starts
  // uniform in the box (log space); the previous fit, or the guess, when no start could be evaluated.
  Eigen::VectorXd FitHyperparameters(const Eigen::MatrixXd& points, const Eigen::VectorXd& values,
                                     const Eigen::VectorXd* previous, const bayesopt::HyperparameterFitOptions& options,
                                     sdk::Rng& rng) const {
    const Eigen::Index dim = points.rows();
    const Eigen::Index fixed = previous ? 2 : 1;
    Eigen::MatrixXd starts(dim + 2, fixed + config_.hyperparameter_starts);
    starts.col(0) = GuessTheta(dim);
    if (previous) starts.col(1) = *previous;
    for (Eigen::Index s = fixed; s < starts.cols(); ++s)
      for (Eigen::Index j = 0; j < starts.rows(); ++j) starts(j, s) = rng.Uniform(options.lower[j], options.upper[j]);
    const bayesopt::HyperparameterFit fit =
        bayesopt::FitHyperparameters(points, bayesopt::Standardize(values).values, starts, options);
    if (fit.found) return fit.theta;
    return previous ? *previous : GuessTheta(dim);
  }

  // What the NLopt callback shares: the GP, and the best point any EI evaluation has seen (NLopt's
  // own answer is lost when it stops on an exception such as a roundoff limit).
  struct EiSearch {
    const bayesopt::GaussianProcess* gp;
    double margin;
    std::vector<double> best_point;
    double best_value;
  };

  static double LogEiForNlopt(unsigned /*dim*/, const double* x, double* gradient, void* data) {
    auto& search = *static_cast<EiSearch*>(data);
    const double value = search.gp->LogExpectedImprovement(x, search.margin, gradient);
    if (value > search.best_value) {
      search.best_value = value;
      search.best_point.assign(x, x + search.gp->dim());
    }
    return value;
  }

  std::vector<double> MaximizeExpectedImprovement(const bayesopt::GaussianProcess& gp, sdk::Rng& rng) const {
    const Eigen::Index dim = gp.dim();
    const std::vector<double> draws =
        search::UniformPoints(static_cast<std::size_t>(config_.ei_candidates), static_cast<std::size_t>(dim), rng);
    const Eigen::Map<const Eigen::MatrixXd> candidates(draws.data(), dim, config_.ei_candidates);
    const Eigen::VectorXd scores = gp.LogExpectedImprovement(candidates, config_.margin);

    std::vector<Eigen::Index> order(static_cast<std::size_t>(config_.ei_candidates));
    std::iota(order.begin(), order.end(), Eigen::Index{0});
    const auto starts = static_cast<std::ptrdiff_t>(std::min(config_.ei_starts, config_.ei_candidates));
    // Best first; on equal scores the earlier draw (a NaN score sorts last).
    std::partial_sort(order.begin(), order.begin() + starts, order.end(), [&](Eigen::Index a, Eigen::Index b) {
      const bool a_number = !std::isnan(scores[a]);
      const bool b_number = !std::isnan(scores[b]);
      if (a_number != b_number) return a_number;
      return scores[a] > scores[b] || (!(scores[b] > scores[a]) && a < b);
    });

    EiSearch search{&gp, config_.margin,
                    std::vector<double>(candidates.col(order[0]).data(), candidates.col(order[0]).data() + dim),
                    scores[order[0]]};
    nlopt::opt maximizer(nlopt::LD_LBFGS, static_cast<unsigned>(dim));
    maximizer.set_lower_bounds(sdk::Objective::kLowerBound);
    maximizer.set_upper_bounds(sdk::Objective::kUpperBound);
    maximizer.set_max_objective(LogEiForNlopt, &search);
    maximizer.set_maxeval(config_.ei_evaluations);
    maximizer.set_xtol_rel(1e-6);
    for (std::ptrdiff_t s = 0; s < starts; ++s) {
      std::vector<double> x(candidates.col(order[s]).data(), candidates.col(order[s]).data() + dim);
      double value = 0.0;
      try {
        maximizer.optimize(x, value);
      } catch (const std::exception&) {
        // A roundoff limit or a failed line search: the best point seen is kept in `search`.
      }
    }
    for (double& x : search.best_point) x = std::clamp(x, sdk::Objective::kLowerBound, sdk::Objective::kUpperBound);
    return search.best_point;
  }

  const BayesianOptimizationConfig config_;
};

}  // namespace eqbench::plugins

EQBENCH_PLUGIN(eqbench::plugins::BayesianOptimization, "bayesopt", "1.0.0",
               "Bayesian optimization: GP (Matern-5/2 ARD) with expected improvement, 200 evaluations as in the paper",
               eqbench::plugins::BayesianOptimizationSchema)
