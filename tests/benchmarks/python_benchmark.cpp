// What Python costs (docs/timing.md, docs/python.md): eqbench.eye called from a Python loop on
// the window BM_EyeAnalyze times in C++, and a random search in batches of 20 run by the plugin
// `python` (the shipped docs/examples/python/random_search.py) beside the same search run by the
// C++ plugin `random`: the difference per evaluation is the Python plugin's overhead.
#include <benchmark/benchmark.h>

#include <pybind11/embed.h>
#include <pybind11/numpy.h>

#include <cstddef>
#include <string>
#include <vector>

#include "eqbench/plugin_host/plugin_host.hpp"
#include "eqbench/runner/eye_objective.hpp"
#include "nrz_window.hpp"

namespace {

namespace py = pybind11;
using eqbench::benchmarks::RealisticNrzWindow;

constexpr std::size_t kCallsPerBatch = 100;  // eye() calls per timed Python loop
constexpr std::size_t kSearchBudget = 400;   // evaluations per searched window
constexpr std::size_t kSearchBatch = 20;     // points per objective call (a PSO swarm)

// The interpreter with build/python on its path; started once (or found started by the plugin).
void EnsurePython() {
  if (Py_IsInitialized()) return;
  py::initialize_interpreter(/*init_signal_handlers=*/false);
  py::module_::import("sys").attr("path").attr("insert")(0, EQBENCH_PYTHON_DIR);
  PyEval_SaveThread();  // every benchmark (and the plugin) takes the GIL for itself
}

void BM_PythonEye(benchmark::State& state) {
  EnsurePython();
  py::gil_scoped_acquire gil;
  const std::vector<float> samples = RealisticNrzWindow(static_cast<std::size_t>(state.range(0)));
  py::module_ eqbench = py::module_::import("eqbench");
  py::array_t<float> window(static_cast<py::ssize_t>(samples.size()), samples.data());
  py::dict scope;
  py::exec("def loop(eye, window, n):\n    for _ in range(n):\n        result = eye(window)\n    return result\n",
           scope);
  const py::object loop = scope["loop"];
  py::object result = loop(eqbench.attr("eye"), window, 1);
  while (state.KeepRunningBatch(kCallsPerBatch)) result = loop(eqbench.attr("eye"), window, kCallsPerBatch);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
  state.counters["area_mv_ps"] = result.attr("window_area_mv_ps").cast<double>();
  state.counters["windows_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PythonEye)->Arg(eqbench::kWindowSamples)->Unit(benchmark::kMicrosecond);

// One plugin searching a fresh objective of the DFE-4-equalized window per iteration.
void TimeSearch(benchmark::State& state, const char* plugin, const eqbench::sdk::OptionValues& options) {
  const eqbench::plugin_host::PluginHost host({EQBENCH_PLUGIN_DIR});
  eqbench::plugin_host::HostedOptimizer optimizer = host.Create(plugin, options);
  const std::vector<float> window = RealisticNrzWindow(eqbench::kWindowSamples);
  std::size_t evaluations = 0;
  for (auto _ : state) {
    eqbench::runner::EyeObjective objective(window, "dfe4", eqbench::eye::EyeOptions{}, kSearchBudget);
    eqbench::sdk::Rng rng(evaluations);
    eqbench::sdk::Task task{
        .window_v = window, .dt_ps = 10.0, .ui_ps = 156.25, .state = {}, .objective = objective, .rng = rng};
    const eqbench::sdk::OptimizeResult result = optimizer.Optimize(task);
    if (result.status == eqbench::sdk::Status::kFailed) state.SkipWithError(result.message.c_str());
    evaluations += result.evaluations;
  }
  state.counters["us_per_evaluation"] =
      benchmark::Counter(static_cast<double>(evaluations), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["evaluations_per_window"] = static_cast<double>(kSearchBudget);
  state.counters["batch"] = static_cast<double>(kSearchBatch);
}

void BM_CppRandomSearch(benchmark::State& state) {
  TimeSearch(state, "random", {{"batch", static_cast<std::int64_t>(kSearchBatch)}});
}
BENCHMARK(BM_CppRandomSearch)->Unit(benchmark::kMillisecond);

void BM_PythonRandomSearch(benchmark::State& state) {
  EnsurePython();
  TimeSearch(state, "python",
             {{"script", std::string(EQBENCH_SOURCE_DIR) + "/docs/examples/python/random_search.py"},
              {"class", std::string("RandomSearch")},
              {"args", "{\"batch\": " + std::to_string(kSearchBatch) + "}"}});
}
BENCHMARK(BM_PythonRandomSearch)->Unit(benchmark::kMillisecond);

}  // namespace
