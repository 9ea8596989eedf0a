// eqbench export --format iohprofiler: every search trial's per-window best-so-far trace as
// IOHprofiler data, the format IOHanalyzer loads (docs/reports.md, "Export for IOHanalyzer").
//
// Mapping: one IOHprofiler function per (equalizer, unit) (funcId 1.. in the experiment's equalizer
// order, then by unit), DIM = the equalizer's parameter count, one algorithm per search row (algId
// its label, with the objective where the experiment has several and the split where splits score
// the same unit), instances = the unit's scored windows (1.. by offset), runs = the seeds. f(x) is the window-area
// improvement (%) over the raw window, maximized: comparable across windows, as COCO's f - f_opt is across instances.
//
// Layout of OUT (the files IOHanalyzer reads, nothing else it would mistake for another format):
//   OUT/<algorithm>/IOHprofiler_f<F>.info               one block: funcId, DIM, algId, then every run
//   OUT/<algorithm>/data_f<F>/IOHprofiler_f<F>_DIM<D>.dat  one block of lines per run, same order
//   OUT/eqbench-export.md                               what every function and instance is
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "eqbench/store/store.hpp"

namespace eqbench::report {

struct ExportSummary {
  std::size_t algorithms = 0;
  std::size_t functions = 0;
  std::size_t runs = 0;               // (window, seed) pairs written
  std::vector<std::string> left_out;  // rows not exported and why (learning rows, rows without a trace)
  std::filesystem::path index;        // OUT/eqbench-export.md
};

// Writes the export of `store`'s run into `out` (made or replaced as a whole: built beside it and
// renamed into place; an existing `out` must be an earlier export or empty). Throws InputError for a
// store without a run, an `out` holding other files, or a run with no search trial with a trace.
ExportSummary WriteIohProfiler(const store::Store& store, const std::filesystem::path& out);

}  // namespace eqbench::report
