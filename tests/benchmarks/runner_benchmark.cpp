// Harness overhead per trial (target <= 200 ms, issue 3 §7): a run of cells that do almost no
// work (the random plugin, one window, a budget of one evaluation), so a cell's time is what the
// harness adds to every trial: writing the request, starting the worker with exec, loading the
// dataset and the plugin, scoring, writing the result, and the store's transaction. The counter
// s_per_trial is wall time per cell with one job.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>
#include <string>

#include <fmt/format.h>

#include "../harness/experiment_file.hpp"
#include "eqbench/datasets/dataset.hpp"
#include "eqbench/eye/eye_labeler.hpp"
#include "eqbench/runner/runner.hpp"

namespace eqbench::runner {
namespace {

namespace fs = std::filesystem;

constexpr int kCells = 8;

// A folder with a 2-unit dataset and an experiment of kCells near-empty trials, made once.
const fs::path& BenchmarkFolder() {
  static const fs::path folder = [] {
    const fs::path dir = fs::temp_directory_path() / fmt::format("eqbench-runner-bench-{}", std::random_device{}());
    fs::create_directories(dir);
    GeneratorConfig config;
    config.units = 2;
    config.samples_per_unit = 40000;
    config.mask_margin_probe = eye::MakeMaskMarginProbe(eye::EyeOptions{});
    WriteSyntheticDataset(dir / "data", config);
    eqbench::testing::ExperimentFile("overhead")
        .Repetitions(kCells)
        .Budget(1)
        .DatasetPath(dir / "data")
        .Split("bench", {1}, {2})
        .EyeObjective()
        .Method("random", "Random")
        .Write(dir / "overhead.toml");
    return dir;
  }();
  return folder;
}

class Quiet final : public RunObserver {};

void BM_HarnessOverheadPerTrial(benchmark::State& state) {
  const fs::path& folder = BenchmarkFolder();
  RunOptions options;
  options.experiment = folder / "overhead.toml";
  options.worker_executable = EQBENCH_WORKER;
  options.plugin_folders = {EQBENCH_PLUGIN_DIR};
  std::size_t cells = 0;
  int iteration = 0;
  for (auto _ : state) {
    options.out = folder / fmt::format("run{}", iteration++);
    Run run = Run::Prepare(options);
    Quiet quiet;
    const RunSummary summary = run.Execute(quiet);
    if (summary.ok != static_cast<std::size_t>(kCells)) state.SkipWithError("a cell did not finish ok");
    cells += summary.ok;
    state.PauseTiming();
    fs::remove_all(options.out);
    state.ResumeTiming();
  }
  state.counters["s_per_trial"] =
      benchmark::Counter(static_cast<double>(cells), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_HarnessOverheadPerTrial)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace
}  // namespace eqbench::runner
