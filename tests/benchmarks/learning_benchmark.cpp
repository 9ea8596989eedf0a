// Cost of the learning plugins (issue 6, target: inference per window <= 2 ms on one thread).
//
// BM_LearningAnswer: one Optimize of a fitted plugin on a 10,000-sample window of a generated
// unit: the state handling (the 22 window features when the task has no latent state, or the
// copy and standardization of a 22-value latent state) and the policy's forward pass, plus the
// answer's one objective evaluation, here of a constant objective so that the time is the plugin's
// (the harness's per-window time_us adds the evaluator: ~20 µs for the true eye).
//
// BM_LearningEpoch: the training time of one epoch (K = the plugin's episodes on windows of the
// generated unit with the true eye as objective, its updates, the validation) at the defaults,
// from the elapsed_s curve of a 6-epoch Fit (epochs 2-6); calibration_s is the rest of the Fit.
#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "eqbench/datasets/generator.hpp"
#include "eqbench/eye/eye_labeler.hpp"
#include "eqbench/plugin_host/plugin_host.hpp"
#include "eqbench/runner/eye_objective.hpp"
#include "eqbench/runner/window_model.hpp"
#include "eqbench/sdk/metrics.hpp"
#include "eqbench/sdk/objective.hpp"
#include "eqbench/sdk/rng.hpp"
#include "eqbench/sdk/task.hpp"

namespace {

using eqbench::sdk::Rng;
using eqbench::sdk::Task;

constexpr std::size_t kSamples = 40000;  // 31 windows on a stride of 1000
constexpr std::size_t kStride = 1000;

const eqbench::UnitRecord& Unit() {
  static const eqbench::UnitRecord unit = [] {
    eqbench::GeneratorConfig config;
    config.samples_per_unit = kSamples;
    config.mask_margin_probe = eqbench::eye::MakeMaskMarginProbe({});
    // Unit 7 of the shifted corner (lossier than the nominal units): the same record as when the
    // preset's units 7-8 were the corner (a record depends only on seed, unit and corner).
    config.units = 6;
    config.shifted_units = 2;
    return eqbench::GenerateUnit(config, 7);
  }();
  return unit;
}

const eqbench::plugin_host::PluginHost& Host() {
  static const eqbench::plugin_host::PluginHost host({EQBENCH_PLUGIN_DIR});
  return host;
}

// A stand-in latent state for a window: 22 numbers that depend on where it starts.
std::vector<float> FakeState(std::size_t offset) {
  Rng rng(offset + 1);
  std::vector<float> state(22);
  for (float& x : state) x = static_cast<float>(rng.Normal());
  return state;
}

// Windows of the unit, the true eye (DFE-4) as objective, with or without a latent state.
class UnitTrainingSet final : public eqbench::sdk::TrainingSet {
 public:
  explicit UnitTrainingSet(bool with_state) : with_state_(with_state), rng_(1) {}
  std::size_t units() const override { return 1; }
  std::size_t windows() const override { return kTrainingStarts; }
  Rng& rng() override { return rng_; }
  Task& SampleTask(Rng& rng) override { return TaskAt(kStride * rng.UniformInt(kTrainingStarts), rng); }
  std::size_t validation_windows() const override { return kValidationWindows; }
  Task& ValidationTask(std::size_t index, Rng& rng) override {
    return TaskAt(kStride * kTrainingStarts + eqbench::kWindowSamples + index * kStride, rng);
  }

 private:
  // Training windows start on the first kTrainingStarts stride points; the validation windows
  // start after the last training window ends.
  static constexpr std::size_t kValidationWindows = 8;
  static constexpr std::size_t kTrainingStarts =
      (kSamples - 2 * eqbench::kWindowSamples - kValidationWindows * kStride) / kStride;

  Task& TaskAt(std::size_t offset, Rng& rng) {
    task_.reset();
    window_.assign(Unit().d_o.begin() + offset, Unit().d_o.begin() + offset + eqbench::kWindowSamples);
    state_ = with_state_ ? FakeState(offset) : std::vector<float>{};
    objective_ = std::make_unique<eqbench::runner::EyeObjective>(window_, "dfe4", eqbench::eye::EyeOptions{}, 64);
    task_.emplace(Task{.window_v = window_,
                       .input_v = {},
                       .dt_ps = 10.0,
                       .ui_ps = 156.25,
                       .state = state_,
                       .objective = *objective_,
                       .rng = rng});
    return *task_;
  }

  bool with_state_;
  Rng rng_;
  std::vector<float> window_, state_;
  std::unique_ptr<eqbench::runner::EyeObjective> objective_;
  std::optional<Task> task_;
};

class Curve final : public eqbench::sdk::Progress {
 public:
  void Report(double, std::string_view) override {}
  void Record(std::string_view metric, std::int64_t, double value) override {
    if (metric == eqbench::sdk::metrics::kElapsedSeconds) elapsed.push_back(value);
  }
  std::vector<double> elapsed;
};

class Constant final : public eqbench::sdk::Objective {
 public:
  Constant() : eqbench::sdk::Objective(4, 1'000'000'000) {}

 protected:
  void EvaluateBatch(std::span<const double>, std::span<double> values, std::span<double>) override {
    for (double& v : values) v = 0.0;
  }
};

void BM_LearningAnswer(benchmark::State& state, const std::string& plugin, bool with_state) {
  eqbench::plugin_host::HostedOptimizer optimizer = Host().Create(plugin, {{"epochs", std::int64_t{2}}});
  UnitTrainingSet training(with_state);
  Curve curve;
  std::string error;
  if (!optimizer.Fit(training, curve, &error)) {
    state.SkipWithError(error.c_str());
    return;
  }
  const std::vector<float> window(Unit().d_o.begin(), Unit().d_o.begin() + eqbench::kWindowSamples);
  const std::vector<float> latent = with_state ? FakeState(0) : std::vector<float>{};
  Constant objective;
  Rng rng(1);
  Task task{.window_v = window,
            .input_v = {},
            .dt_ps = 10.0,
            .ui_ps = 156.25,
            .state = latent,
            .objective = objective,
            .rng = rng};
  for (auto _ : state) benchmark::DoNotOptimize(optimizer.Optimize(task));  // the time per iteration is per window
}

void BM_LearningEpoch(benchmark::State& state, const std::string& plugin) {
  constexpr std::int64_t kEpochs = 6;
  for (auto _ : state) {
    eqbench::plugin_host::HostedOptimizer optimizer =
        Host().Create(plugin, {{"epochs", kEpochs}, {"patience", std::int64_t{1000}}});
    UnitTrainingSet training(/*with_state=*/true);
    Curve curve;
    std::string error;
    const auto start = std::chrono::steady_clock::now();
    if (!optimizer.Fit(training, curve, &error) || curve.elapsed.size() != kEpochs) {
      state.SkipWithError(error.empty() ? "no elapsed_s curve" : error.c_str());
      return;
    }
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.counters["s_per_epoch"] = (curve.elapsed.back() - curve.elapsed.front()) / (kEpochs - 1);
    state.counters["calibration_s"] = total - curve.elapsed.back();
  }
}

}  // namespace

BENCHMARK_CAPTURE(BM_LearningAnswer, dr_ib_a2c_latent, std::string("dr-ib-a2c"), true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_LearningAnswer, dr_ib_a2c_features, std::string("dr-ib-a2c"), false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_LearningAnswer, a2c_latent, std::string("a2c"), true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_LearningAnswer, bayesian_a2c_latent, std::string("bayesian-a2c"), true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_LearningAnswer, qlearning_latent, std::string("qlearning"), true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_LearningAnswer, ddpg_latent, std::string("ddpg"), true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_LearningEpoch, dr_ib_a2c, std::string("dr-ib-a2c"))->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_LearningEpoch, a2c, std::string("a2c"))->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_LearningEpoch, bayesian_a2c, std::string("bayesian-a2c"))->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_LearningEpoch, qlearning, std::string("qlearning"))->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_LearningEpoch, ddpg, std::string("ddpg"))->Iterations(1)->Unit(benchmark::kSecond);
