// The cells the Markdown and LaTeX renderers print: one layout of a Table into grids (the main
// table, the tests, the intervals, the generalization rows), so both formats show the same text
// in the same columns. Numbers are formatted here, once.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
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
  std::string title;                 // a heading
  std::string caption;               // a paragraph before the table (may be empty)
  std::vector<ColumnGroup> groups;   // spans add up to the column count; empty: no group row
  std::vector<std::string> headers;
  std::vector<bool> numeric;         // right-aligned columns
  std::vector<std::vector<Cell>> rows;
  std::vector<std::string> notes;    // paragraphs after the table
};

// The grids of one table, in print order.
std::vector<Grid> Layout(const Table& table);

// The paragraph under the report's heading: description, profile, provenance.
std::string Introduction(const Report& report);

// Number formats shared by every text renderer.
std::string Missing();                                   // "—"
std::string Fixed(const std::optional<double>& value, int decimals);
std::string PValue(double p);                            // 0.0038, 3.2e-05; "—" for NaN
std::string Ratio(const std::optional<double>& value);  // "2.04×"

}  // namespace eqbench::report::internal
