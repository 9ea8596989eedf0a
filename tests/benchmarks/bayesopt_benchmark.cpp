// Cost of the bayesopt plugin: one Optimize call with the paper's 200 evaluations on a cheap smooth
// objective (so the time is the GP's: hyperparameter fits and expected-improvement searches), for
// the DFE (d = 4) and CTLE+DFE (d = 8), and one log-marginal-likelihood evaluation with its
// gradient (what a hyperparameter fit repeats) for n observations in 8 dimensions.
#include <benchmark/benchmark.h>

#include <random>
#include <span>
#include <vector>

#include "eqbench/bayesopt/gaussian_process.hpp"
#include "eqbench/plugin_host/plugin_host.hpp"
#include "eqbench/sdk/objective.hpp"
#include "eqbench/sdk/rng.hpp"
#include "eqbench/sdk/task.hpp"

namespace {

// −Σ_k (x_k − c_k)², c_k alternating 0.3 and 0.7.
class Quadratic final : public eqbench::sdk::Objective {
 public:
  Quadratic(std::size_t dim, std::size_t budget) : eqbench::sdk::Objective(dim, budget) {}

 protected:
  void EvaluateBatch(std::span<const double> points, std::span<double> values, std::span<double>) override {
    for (std::size_t i = 0; i < values.size(); ++i) {
      values[i] = 0.0;
      for (std::size_t k = 0; k < dim(); ++k) {
        const double offset = points[i * dim() + k] - (k % 2 == 0 ? 0.3 : 0.7);
        values[i] -= offset * offset;
      }
    }
  }
};

void BM_BayesoptOptimize(benchmark::State& state) {
  const eqbench::plugin_host::PluginHost host({EQBENCH_PLUGIN_DIR});
  eqbench::plugin_host::HostedOptimizer optimizer = host.Create("bayesopt", {});
  const auto dim = static_cast<std::size_t>(state.range(0));
  std::uint64_t seed = 1;
  std::size_t evaluations = 0;
  for (auto _ : state) {
    Quadratic objective(dim, 200);
    eqbench::sdk::Rng rng(seed++);
    eqbench::sdk::Task task{
        .window_v = {}, .input_v = {}, .dt_ps = 10.0, .ui_ps = 156.25, .state = {}, .objective = objective, .rng = rng};
    const eqbench::sdk::OptimizeResult result = optimizer.Optimize(task);
    if (result.status == eqbench::sdk::Status::kFailed) state.SkipWithError(result.message.c_str());
    evaluations = result.evaluations;
  }
  state.counters["evaluations"] = static_cast<double>(evaluations);
  // Seconds of GP work per objective evaluation.
  state.counters["s_per_evaluation"] = benchmark::Counter(
      static_cast<double>(evaluations), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BayesoptOptimize)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond)->MinTime(3.0);

void BM_GpLogMarginalLikelihoodGradient(benchmark::State& state) {
  const auto n = static_cast<Eigen::Index>(state.range(0));
  constexpr Eigen::Index kDim = 8;
  std::mt19937_64 engine(1);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Eigen::MatrixXd points = Eigen::MatrixXd::NullaryExpr(kDim, n, [&] { return uniform(engine); });
  const Eigen::VectorXd y = eqbench::bayesopt::Standardize(points.colwise().squaredNorm().transpose()).values;
  Eigen::VectorXd theta = Eigen::VectorXd::Constant(kDim + 2, std::log(0.5));
  theta[eqbench::bayesopt::SignalIndex(kDim)] = 0.0;
  theta[eqbench::bayesopt::NoiseIndex(kDim)] = std::log(1e-4);
  eqbench::bayesopt::LikelihoodWorkspace workspace;
  Eigen::VectorXd gradient;
  for (auto _ : state)
    benchmark::DoNotOptimize(eqbench::bayesopt::LogMarginalLikelihood(points, y, theta, &gradient, workspace));
}
BENCHMARK(BM_GpLogMarginalLikelihoodGradient)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMicrosecond);

}  // namespace
