// Timing of the true eye diagram on one realistic DDR5-6400 window (the target: median
// <= 50 us for 10,000 samples at dt = 10 ps, r = 1 ps, UI = 156.25 ps, one core).

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "eqbench/eye/eye.hpp"
#include "nrz_window.hpp"

namespace {

using eqbench::benchmarks::RealisticNrzWindow;

void BM_EyeAnalyze(benchmark::State& state) {
  const std::vector<float> window = RealisticNrzWindow(static_cast<std::size_t>(state.range(0)));
  eqbench::eye::EyeAnalyzer analyzer;  // default options: dt 10 ps, UI 156.25 ps, r 1 ps
  eqbench::eye::EyeResult result = analyzer.Analyze(window);
  for (auto _ : state) {
    result = analyzer.Analyze(window);
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["samples"] = static_cast<double>(window.size());
  state.counters["columns"] = result.n_columns;
  state.counters["area_mv_ps"] = result.window_area_mv_ps;
  state.counters["mask_pass"] = result.mask_pass ? 1.0 : 0.0;
  state.counters["windows_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EyeAnalyze)->Arg(eqbench::kWindowSamples)->Unit(benchmark::kMicrosecond);

}  // namespace
