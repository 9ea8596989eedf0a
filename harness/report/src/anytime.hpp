// Inside BuildReport: the anytime view of one table (report.hpp, AnytimeView) from the scored
// windows of each row's ok trials.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "eqbench/report/report.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::report::internal {

// One scored window of one ok trial.
struct AnytimeRun {
  int unit = 0;
  std::int64_t offset = 0;
  double raw_area_mv_ps = 0.0;
  double scored_area_mv_ps = 0.0;  // of the answer, on the true eye
  std::int64_t evaluations = 0;
  std::vector<store::TracePoint> trace;
};

struct AnytimeRowInput {
  std::string label;
  bool learning = false;                     // some trial fitted on training windows
  std::vector<double> training_evaluations;  // per learning trial: its evaluations outside the scored windows
  std::vector<AnytimeRun> runs;              // only windows with an improvement (raw area above the floor)
};

AnytimeView BuildAnytime(const std::vector<AnytimeRowInput>& rows, std::size_t dimension);

}  // namespace eqbench::report::internal
