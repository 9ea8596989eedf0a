// The column kinds an experiment's [report] columns may name (docs/reports.md, "Columns of the
// ablation tables"): one table, whose names ReportColumnKinds() lists for the
// experiment reader and from which the report takes its headers, captions and decimals; a test
// holds the docs' lists to it.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace eqbench::experiments {

struct ReportColumnKind {
  std::string_view kind;    // as [report] columns names it ("worst5")
  std::string_view header;  // the table's header ("Worst-5% (%)")
  int decimals = 2;         // of the printed values
  // The training curve it is computed from (eqbench/sdk/metrics.hpp); empty: from the scored
  // windows or from another column.
  std::string_view metric;
  std::string_view definition;  // what it is and how it is computed: the caption's sentence after "<header>: "
};

// Every kind, in docs/reports.md's order.
std::span<const ReportColumnKind> ReportColumnKindTable();

// The names of every kind, in the table's order (what the experiment reader accepts).
const std::vector<std::string>& ReportColumnKinds();

// The kind named `kind`, or nullptr.
const ReportColumnKind* FindReportColumnKind(std::string_view kind);

}  // namespace eqbench::experiments
