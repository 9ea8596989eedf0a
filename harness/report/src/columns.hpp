// The values of [report] columns (docs/reports.md, "Columns of the ablation tables"): each kind
// computed from a row's scored windows or its trials' training curves, with the header, caption
// and decimals of its entry in experiments::ReportColumnKindTable() (report_column_kinds.hpp).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "eqbench/experiments/experiment.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::report::internal {

// One window of a row's ok trials.
struct ScoredWindow {
  std::optional<double> improvement;  // %, none below the raw-area floor
  double time_us = 0.0;
  std::size_t split = 0;   // index into Experiment::splits
  bool in_sample = false;  // its unit is one the trial's split fits on
};

// One ok trial of a row: its split and training curve (empty for a method that does not learn).
struct TrialCurve {
  std::size_t split = 0;
  std::vector<store::CurvePoint> curve;
};

struct RowData {
  std::vector<ScoredWindow> windows;
  std::vector<TrialCurve> trials;
};

// Decimals a column kind is printed with.
int ColumnDecimals(const std::string& kind);
// "Worst-5% (%)", "Mean (%) [noise-0.01]".
std::string ColumnHeader(const experiments::ReportColumn& column);
// One sentence: what the column is and how it is computed.
std::string ColumnDefinition(const std::string& kind);

// A column kind's value for `row`, restricted to the windows and trials of `split` (an index into
// Experiment::splits) when given; `relative` is the row convergence_rate divides by (nullptr: none,
// the value is missing). nullopt where the value does not exist (no windows, no curve).
std::optional<double> ColumnValue(const std::string& kind, std::optional<std::size_t> split, const RowData& row,
                                  const RowData* relative);

// Per trial: the first epoch whose validation mean improvement reaches 95% of the way from the
// untrained answer (step 0) to the best epoch's; nullopt without step 0 and an epoch better than it.
std::optional<double> EpochsTo95(const std::vector<store::CurvePoint>& curve);

}  // namespace eqbench::report::internal
