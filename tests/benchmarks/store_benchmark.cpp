// Store writes per window result: trials of 300 windows, each trial one transaction, as a run
// writes them (target <= 5 us per window result, issue 3 §7). The store lives in the temporary
// folder, on the disk a run's DIR/results.db would use. s_per_window_result is CPU time (the
// writer's and the kernel's on its behalf); the Time column is wall time, which on a loaded
// machine also counts the wait for a core.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "eqbench/store/store.hpp"

namespace eqbench::store {
namespace {

namespace fs = std::filesystem;

TrialRecord BenchmarkTrial() {
  TrialRecord trial;
  trial.method_label = "PSO";
  trial.plugin = "pso";
  trial.options_json = R"({"particles":20})";
  trial.equalizer = "ctle-dfe4";
  trial.evaluator = "eye";
  trial.scoring_evaluator = "eye";
  trial.data_split = "test";
  trial.seed = 0xC0FFEE0123456789ull;
  trial.status = TrialStatus::kOk;
  trial.total_time_s = 60.0;
  trial.evaluations = 300 * 200;
  trial.started_at = Now();
  trial.finished_at = trial.started_at;
  return trial;
}

// Windows as a CTLE+DFE-4 trial stores them: eight parameters of full precision each.
std::vector<WindowRecord> BenchmarkWindows(std::size_t count) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<WindowRecord> windows(count);
  for (std::size_t i = 0; i < count; ++i) {
    WindowRecord& w = windows[i];
    w.unit = 1 + static_cast<int>(i % 8);
    w.offset = static_cast<std::int64_t>(1000 * (i / 8));
    w.raw_area_mv_ps = 1000.0 * unit(rng);
    w.equalized_area_mv_ps = 1500.0 * unit(rng);
    w.improvement_percent = 100.0 * unit(rng);
    w.raw_mask_pass = unit(rng) < 0.5;
    w.equalized_mask_pass = true;
    w.params.resize(8);
    for (double& p : w.params) p = unit(rng);
    w.evaluations = 200;
    w.time_us = 1e5 * unit(rng);
  }
  return windows;
}

void BM_StoreWriteTrial(benchmark::State& state) {
  const fs::path dir =
      fs::temp_directory_path() / ("eqbench-store-benchmark-" + std::to_string(std::random_device{}()));
  fs::create_directories(dir);
  {
    Store store = Store::Open(dir / "results.db", OpenMode::kReadWrite);
    store.BeginRun("benchmark", "name = \"benchmark\"\n");
    const std::vector<WindowRecord> windows = BenchmarkWindows(static_cast<std::size_t>(state.range(0)));
    TrialRecord trial = BenchmarkTrial();
    std::int64_t trials = 0;
    for (auto _ : state) {
      trial.run_id = "cell-" + std::to_string(trials++);
      store.WriteTrial(trial, windows, {});
    }
    const auto window_results = static_cast<double>(trials * state.range(0));
    state.SetItemsProcessed(static_cast<std::int64_t>(window_results));
    state.counters["s_per_window_result"] =
        benchmark::Counter(window_results, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_StoreWriteTrial)->Arg(300)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace eqbench::store
