// Records of a synthetic run, shared by the store tests and the crash writer: trial k and its
// windows are a function of k, so a reader can check every stored value.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "eqbench/store/store.hpp"

namespace eqbench::store::testing {

inline constexpr char kExperimentName[] = "store-test";
inline constexpr char kExperimentText[] = "name = \"store-test\"\nseeds = [1, 2]\n";

inline std::string RunIdOf(int k) { return "cell-" + std::to_string(k); }

inline TrialRecord MakeTrial(int k) {
  TrialRecord trial;
  trial.run_id = RunIdOf(k);
  trial.method_label = "PSO";
  trial.plugin = "pso";
  trial.options_json = R"({"particles":20,"variant":"paper"})";
  trial.equalizer = "dfe4";
  trial.evaluator = "eye";
  trial.scoring_evaluator = "eye";
  trial.data_split = "test";
  trial.repetition = k % 5;
  trial.seed = 0x9E3779B97F4A7C15ull * static_cast<unsigned>(k + 1);  // top bit set for k = 0
  trial.status = TrialStatus::kOk;
  trial.fit_time_s = 0.0;
  trial.total_time_s = 1.5 + k;
  trial.evaluations = 1000 + k;
  trial.started_at = Now();
  trial.finished_at = trial.started_at + std::chrono::milliseconds(1500);
  return trial;
}

inline std::vector<WindowRecord> MakeWindows(int k, int count) {
  std::vector<WindowRecord> windows(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    WindowRecord& w = windows[static_cast<std::size_t>(i)];
    w.unit = 1 + i / 100;  // in (unit, offset) order, as the store returns them
    w.offset = 1000LL * (i % 100);
    w.raw_area_mv_ps = 100.0 + i + k / 3.0;
    w.equalized_area_mv_ps = w.raw_area_mv_ps * 1.25;
    if (i % 7 != 3) w.improvement_percent = 25.0;  // every seventh window: below the floor
    w.raw_mask_pass = i % 2 == 0;
    w.equalized_mask_pass = true;
    w.params = {1.0 / 3.0, 0.1, std::nextafter(1.0, 0.0), 1e-300, 0.0, 0.5, 0.25 * k / (k + 1.0), 1.0};
    w.evaluations = 50 + i;
    w.time_us = 12.5 * (i + 1);
    if (i % 5 != 4)  // every fifth window: no trace (a latent objective's)
      w.best_so_far = {
          {1, w.raw_area_mv_ps * 0.9}, {2 + i, w.raw_area_mv_ps * 1.1}, {w.evaluations, w.equalized_area_mv_ps}};
  }
  return windows;
}

// The windows as a store older than version 4 holds them: without a best-so-far trace.
inline std::vector<WindowRecord> WithoutTraces(std::vector<WindowRecord> windows) {
  for (WindowRecord& w : windows) w.best_so_far.clear();
  return windows;
}

}  // namespace eqbench::store::testing
