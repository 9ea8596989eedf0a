// Timing of the latent proxy on one thread, beside the true eye on the same windows (the issue's
// targets: MC-dropout proxy with M = 100 in batches of 20 candidates <= 1.5 ms per candidate;
// deterministic encoder in batches of 64 <= 0.4 ms per window; one window unbatched and an
// encoder training epoch on 10,000 windows reported). Each runs on two models of the paper's
// hidden sizes (512 -> 256 -> 22): input 0 the paper's raw samples (10,000 -> 512, decoder to
// 10,000, no area head), input 1 the default (the 314 eye-envelope features, decoder to 314, the
// eye-area head). Their weights come from one short training run, which does not change the cost
// of a pass. The training epoch also reports its FLOP count (forward + backward, counted from the
// layer shapes) and the rate it reached.
#include <benchmark/benchmark.h>

#include <ctime>
#include <filesystem>
#include <limits>
#include <random>
#include <vector>

#include <fmt/format.h>

#include "eqbench/datasets/dataset.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/eye/eye_labeler.hpp"
#include "eqbench/latent/latent_model.hpp"
#include "eqbench/latent/training_data.hpp"
#include "eqbench/runner/eye_objective.hpp"
#include "eqbench/runner/latent_objective.hpp"

namespace {

namespace fs = std::filesystem;
using namespace eqbench;

constexpr std::size_t kCandidates = 20;  // a PSO swarm of the paper

// One default unit (310,000 samples) in a temporary dataset, kept for the whole binary.
const Dataset& BenchDataset() {
  struct Holder {
    fs::path root = fs::temp_directory_path() / ("eqbench-latent-bench-" + std::to_string(std::random_device{}()));
    Dataset dataset = Make(root / "data");
    ~Holder() { fs::remove_all(root); }
    static Dataset Make(const fs::path& dir) {
      GeneratorConfig config;
      config.units = 1;
      config.mask_margin_probe = eye::MakeMaskMarginProbe(eye::EyeOptions{});
      WriteSyntheticDataset(dir, config);
      return Dataset::Load(dir);
    }
  };
  static const Holder holder;
  return holder.dataset;
}

latent::TrainingWindows Windows(std::size_t count) {
  latent::WindowSetOptions options;
  options.units = {1};
  options.windows_per_unit = count;
  options.equalized_per_window = 0;
  options.validation_fraction = 0.0;
  return latent::BuildTrainingWindows(BenchDataset(), options);
}

latent::DatasetProvenance Provenance() {
  latent::DatasetProvenance p;
  p.checksum = BenchDataset().manifest().Checksum();
  p.train_units = {1};
  p.dt_ps = BenchDataset().manifest().dt_ps;
  p.ui_ps = BenchDataset().manifest().ui_ps;
  return p;
}

// Benchmark argument `input`: 0 the paper's encoder (raw samples, no area head), 1 the default.
latent::EncoderConfig ConfigOf(std::int64_t input) {
  latent::EncoderConfig config;  // the paper's hidden sizes
  if (input == 0) {
    config.input = latent::InputTransform::kRaw;
    config.lambda_area = 0.0;
  }
  return config;
}

const char* InputName(std::int64_t input) { return input == 0 ? "raw (paper)" : "envelopes (default)"; }

// The model of `input`, trained for one epoch on 256 windows.
const latent::LatentModel& PaperSizedModel(std::int64_t input) {
  auto train = [](std::int64_t which) {
    latent::EncoderConfig config = ConfigOf(which);
    config.epochs = 1;
    return latent::LatentModel::Train(config, Windows(256), Provenance()).model;
  };
  static const latent::LatentModel raw = train(0);
  static const latent::LatentModel envelopes = train(1);
  return input == 0 ? raw : envelopes;
}

// Multiply-adds of one training step's forward pass per window, from the layer shapes of `model`.
double ForwardMacsPerWindow(const latent::ModelHeader& header) {
  double macs = 0.0;
  for (const latent::TensorEntry& t : header.tensors)
    if (t.shape.size() == 2) macs += static_cast<double>(t.shape[0]) * static_cast<double>(t.shape[1]);
  return macs;
}

// Distinct candidates in [0, 1]^d.
std::vector<double> Candidates(std::size_t dim, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> points(kCandidates * dim);
  for (double& x : points) x = u(rng);
  return points;
}

const char* EqualizerName(std::int64_t index) { return index == 0 ? "dfe4" : "ctle-dfe4"; }

// The latent objective as a plugin sees it: equalize 20 candidates, M = 100 MC-dropout passes of
// the batch, distances and rewards.
void BM_LatentProxyBatch(benchmark::State& state) {
  latent::SetTorchThreads(1);
  const runner::LatentEvaluator evaluator(PaperSizedModel(state.range(1)), runner::LatentObjectiveOptions{});
  const std::span<const float> window = BenchDataset().Window(1, 0);
  runner::LatentObjective objective(window, EqualizerName(state.range(0)), eye::EyeOptions{}, evaluator, 1,
                                    std::numeric_limits<std::size_t>::max() / 2);
  const std::vector<double> points = Candidates(objective.dim(), 7);
  std::vector<double> values(kCandidates), sigma(kCandidates);
  for (auto _ : state) {
    objective.Evaluate(points, values, sigma);
    benchmark::DoNotOptimize(values.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kCandidates));
  state.counters["us_per_candidate"] = benchmark::Counter(static_cast<double>(state.iterations() * kCandidates),
                                                          benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["mc_samples"] = 100;
  state.SetLabel(fmt::format("{}, {}", EqualizerName(state.range(0)), InputName(state.range(1))));
}
BENCHMARK(BM_LatentProxyBatch)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);

// The true eye objective on the same window and candidates (what the proxy replaces).
void BM_EyeObjectiveBatch(benchmark::State& state) {
  const std::span<const float> window = BenchDataset().Window(1, 0);
  runner::EyeObjective objective(window, EqualizerName(state.range(0)), eye::EyeOptions{},
                                 std::numeric_limits<std::size_t>::max() / 2);
  const std::vector<double> points = Candidates(objective.dim(), 7);
  std::vector<double> values(kCandidates);
  for (auto _ : state) {
    objective.Evaluate(points, values);
    benchmark::DoNotOptimize(values.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kCandidates));
  state.counters["us_per_candidate"] = benchmark::Counter(static_cast<double>(state.iterations() * kCandidates),
                                                          benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(EqualizerName(state.range(0)));
}
BENCHMARK(BM_EyeObjectiveBatch)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// MC dropout alone (M = 100) on a batch of already equalized windows.
void BM_LatentMcDropout(benchmark::State& state) {
  latent::SetTorchThreads(1);
  const latent::TrainingWindows windows = Windows(static_cast<std::size_t>(state.range(0)));
  const latent::McDropout dropout(PaperSizedModel(state.range(1)), 100, 1);
  for (auto _ : state) benchmark::DoNotOptimize(dropout.Encode(windows.train.samples));
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["us_per_window"] = benchmark::Counter(static_cast<double>(state.iterations() * state.range(0)),
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(InputName(state.range(1)));
}
BENCHMARK(BM_LatentMcDropout)->ArgsProduct({{1, 20}, {0, 1}})->Unit(benchmark::kMillisecond);

// The deterministic encoder (dropout off): batches of 64, and one window at a time (memory-bound:
// the first layer's 20 MB of weights are read for a single window).
void BM_LatentEncode(benchmark::State& state) {
  latent::SetTorchThreads(1);
  const latent::TrainingWindows windows = Windows(static_cast<std::size_t>(state.range(0)));
  const latent::LatentModel& model = PaperSizedModel(state.range(1));
  for (auto _ : state) benchmark::DoNotOptimize(model.Encode(windows.train.samples));
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["us_per_window"] = benchmark::Counter(static_cast<double>(state.iterations() * state.range(0)),
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(InputName(state.range(1)));
}
BENCHMARK(BM_LatentEncode)->ArgsProduct({{1, 64}, {0, 1}})->Unit(benchmark::kMillisecond);

// The true eye of the same windows, one at a time (it has no batch form).
void BM_EyeOfTheSameWindows(benchmark::State& state) {
  const latent::TrainingWindows windows = Windows(64);
  eye::EyeAnalyzer analyzer;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(analyzer.Analyze(windows.train.window(i)));
    i = (i + 1) % windows.train.count();
  }
  state.counters["us_per_window"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_EyeOfTheSameWindows)->Unit(benchmark::kMicrosecond);

// One training epoch of the ib encoder on 10,000 windows (batch 256, the paper's hidden sizes),
// once, against its FLOP count: the matrix products only (activations, losses, Adam and the power
// iterations are not counted), 2 FLOPs per multiply-add. Per window the epoch does every layer's
// forward product, its input gradient and its weight gradient (the first layer's input gradient
// is not needed); Train then encodes every window once more (the encoder's forward products) for
// the anchor. `cpu_s` is the whole Train call's CPU time (std::clock: one thread), which also
// holds the features (the envelopes' eye analysis) and the normalization; `epoch_s` is the
// epoch's wall time.
void BM_LatentTrainingEpoch(benchmark::State& state) {
  const latent::TrainingWindows windows = Windows(10000);
  latent::EncoderConfig config = ConfigOf(state.range(0));
  config.epochs = 1;
  double epoch_seconds = 0.0, cpu_seconds = 0.0, epoch_flops = 0.0, anchor_flops = 0.0;
  for (auto _ : state) {
    const std::clock_t start = std::clock();
    const latent::TrainingOutcome outcome = latent::LatentModel::Train(config, windows, Provenance());
    cpu_seconds = static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
    epoch_seconds = outcome.epochs.front().seconds;
    const std::vector<latent::TensorEntry>& t = outcome.model.header().tensors;
    auto macs = [&](std::size_t i) { return static_cast<double>(t[i].shape[0]) * static_cast<double>(t[i].shape[1]); };
    const double encoder = macs(0) + macs(2) + macs(4);  // the weights of encoder.1-3 (tensors 0, 2, 4)
    const auto count = static_cast<double>(windows.train.count());
    epoch_flops = 2.0 * (3.0 * ForwardMacsPerWindow(outcome.model.header()) - macs(0)) * count;
    anchor_flops = 2.0 * encoder * count;
  }
  state.counters["windows"] = static_cast<double>(windows.train.count());
  state.counters["epoch_s"] = epoch_seconds;
  state.counters["cpu_s"] = cpu_seconds;
  state.counters["GFLOP_epoch"] = epoch_flops * 1e-9;
  state.counters["GFLOP_anchor"] = anchor_flops * 1e-9;
  state.counters["GFLOP_per_cpu_s"] = (epoch_flops + anchor_flops) * 1e-9 / cpu_seconds;
  state.SetLabel(InputName(state.range(0)));
}
BENCHMARK(BM_LatentTrainingEpoch)->Arg(0)->Arg(1)->Iterations(1)->Repetitions(1)->Unit(benchmark::kSecond);

}  // namespace
