// [report] and the reference values of its columns (docs/experiments.md, "[report]").
#pragma once

#include <string>
#include <vector>

#include <toml++/toml.h>

#include "eqbench/experiments/experiment.hpp"
#include "toml_reader.hpp"

namespace eqbench::experiments::internal {

// Reads [report] (`table` at `path`): every column a known kind, "@split" a split of `splits`,
// relative_to a label of `row_labels`; each problem an InputError at its key's line.
// With objectives_as_rows, relative_to names a label of ObjectiveRowLabels(row_labels, objectives).
ReportSettings ReadReportSettings(const TomlReader& reader, const toml::table& table, const KeyPath& path,
                                  const std::vector<DataSplit>& splits, const std::vector<std::string>& row_labels,
                                  const std::vector<std::string>& objectives);

// "<row> [<objective>]" for every objective, then every row (the order of the report's rows).
std::vector<std::string> ObjectiveRowLabels(const std::vector<std::string>& row_labels,
                                            const std::vector<std::string>& objectives);

// One [reference.values."<row>".<equalizer>] table: the keys of Tables I and II (mean, worst10, std,
// time_us, rel_time) and the specs of [report] columns, any other key refused.
ReferenceValues ReadReferenceValues(const TomlReader& reader, const toml::table& table, const KeyPath& path,
                                    const ReportSettings& report);

}  // namespace eqbench::experiments::internal
