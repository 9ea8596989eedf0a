// The cells the Markdown and LaTeX renderers print: one layout of a Table into grids (the main
// table, the tests, the intervals, the generalization rows), so both formats show the same text
// in the same columns. Numbers are formatted here, once.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "eqbench/report/report.hpp"

namespace eqbench::report::internal {

struct Cell {
  std::string text;  // "—" for a value that does not exist
  bool bold = false;
};

struct ColumnGroup {
  std::string title;  // empty: the columns under it have no group title
  std::size_t span = 1;
};

// One printed table.
struct Grid {
  std::string title;                // a heading
  std::string caption;              // a paragraph before the table (may be empty)
  std::vector<ColumnGroup> groups;  // spans add up to the column count; empty: no group row
  std::vector<std::string> headers;
  std::vector<bool> numeric;  // right-aligned columns
  std::vector<std::vector<Cell>> rows;
  std::vector<std::string> notes;  // paragraphs after the table
};

// The grids of one table, in print order.
std::vector<Grid> Layout(const Table& table);

// The paragraph under the report's heading: description, profile, provenance.
std::string Introduction(const Report& report);

// How the files of each format begin: the renderers write it, ReportFilesIn recognizes a report's
// file by it.
std::string MarkdownTitle(std::string_view experiment);  // "# <experiment>: comparison tables"
inline constexpr std::string_view kLatexFirstLine =
    "% Written by eqbench report; docs/reports.md explains every column and test.";
inline constexpr std::string_view kCsvFixedColumns =
    "table,equalizer,objective,method,plugin,baseline,mean,worst10,std,time_us,rel_time,n_windows,n_failed,"
    "n_excluded,n_units,n_seeds,cells,trials_ok,trials_incomplete,cells_not_run,mean_ci_low,mean_ci_high,"
    "worst10_ci_low,worst10_ci_high,rank,rank_kept,ref_mean,ref_worst10,ref_std,ref_time_us,ref_rel_time,no_results_"
    "reason";
inline constexpr std::string_view kJsonFormat = "eqbench-report/1";  // the JSON's "format"

// Number formats shared by every text renderer.
std::string Missing();  // "—"
std::string Fixed(const std::optional<double>& value, int decimals);
std::string PValue(double p);                           // 0.0038, 3.2e-05; "—" for NaN
std::string Ratio(const std::optional<double>& value);  // "2.04×"

}  // namespace eqbench::report::internal
