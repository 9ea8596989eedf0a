#include "report_settings.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "eqbench/experiments/report_column_kinds.hpp"

namespace eqbench::experiments {

namespace internal {

namespace {

constexpr std::string_view kTableKeys[] = {"mean", "worst10", "std", "time_us", "rel_time"};

ReportColumn ParseColumn(const TomlReader& reader, const toml::node& element, const KeyPath& at,
                         const std::vector<DataSplit>& splits) {
  ReportColumn column;
  column.spec = reader.StringElement(element, at);
  const std::size_t split_at = column.spec.find('@');
  column.kind = column.spec.substr(0, split_at);
  const std::vector<std::string>& kinds = ReportColumnKinds();
  if (std::find(kinds.begin(), kinds.end(), column.kind) == kinds.end())
    reader.Fail(element, at,
                fmt::format("unknown column kind '{}' (known: {}; any of them may end in @<split label>)", column.kind,
                            fmt::join(kinds, ", ")));
  if (split_at == std::string::npos) return column;
  column.split = column.spec.substr(split_at + 1);
  const bool known =
      std::any_of(splits.begin(), splits.end(), [&](const DataSplit& s) { return s.label == column.split; });
  if (!known) {
    std::vector<std::string> labels;
    for (const DataSplit& s : splits) labels.push_back(s.label);
    reader.Fail(element, at,
                fmt::format("'{}': no split is labelled '{}' (splits: {})", column.spec, column.split,
                            fmt::join(labels, ", ")));
  }
  return column;
}

}  // namespace

std::vector<std::string> ObjectiveRowLabels(const std::vector<std::string>& row_labels,
                                            const std::vector<std::string>& objectives) {
  std::vector<std::string> labels;
  for (const std::string& objective : objectives)
    for (const std::string& row : row_labels) labels.push_back(fmt::format("{} [{}]", row, objective));
  return labels;
}

ReportSettings ReadReportSettings(const TomlReader& reader, const toml::table& table, const KeyPath& path,
                                  const std::vector<DataSplit>& splits, const std::vector<std::string>& method_rows,
                                  const std::vector<std::string>& objectives) {
  reader.RefuseUnknownKeys(table, path, {"columns", "relative_to", "objectives_as_rows"});
  ReportSettings settings;
  settings.objectives_as_rows = reader.OptionalBoolean(table, path, "objectives_as_rows").value_or(false);
  const std::vector<std::string> row_labels =
      settings.objectives_as_rows ? ObjectiveRowLabels(method_rows, objectives) : method_rows;
  const toml::array& columns = reader.RequiredArray(table, path, "columns");
  if (columns.empty())
    reader.Fail(columns, path.Key("columns"), "must not be empty (leave [report] out for Table I's columns)");
  for (std::size_t i = 0; i < columns.size(); ++i) {
    ReportColumn column = ParseColumn(reader, *columns.get(i), path.Key("columns").Index(i), splits);
    const bool repeated = std::any_of(settings.columns.begin(), settings.columns.end(),
                                      [&](const ReportColumn& c) { return c.spec == column.spec; });
    if (repeated)
      reader.Fail(*columns.get(i), path.Key("columns").Index(i), fmt::format("'{}' is listed twice", column.spec));
    settings.columns.push_back(std::move(column));
  }
  if (const std::optional<std::string> relative = reader.OptionalString(table, path, "relative_to")) {
    if (std::find(row_labels.begin(), row_labels.end(), *relative) == row_labels.end())
      reader.Fail(*table.get("relative_to"), path.Key("relative_to"),
                  fmt::format("'{}' is not the label of a method or variant (labels: {})", *relative,
                              fmt::join(row_labels, ", ")));
    settings.relative_to = *relative;
  }
  return settings;
}

ReferenceValues ReadReferenceValues(const TomlReader& reader, const toml::table& table, const KeyPath& path,
                                    const ReportSettings& report) {
  ReferenceValues v;
  for (auto&& [key_node, node] : table) {
    const std::string key(key_node.str());
    const bool table_key = std::find(std::begin(kTableKeys), std::end(kTableKeys), key) != std::end(kTableKeys);
    const bool column =
        std::any_of(report.columns.begin(), report.columns.end(), [&](const ReportColumn& c) { return c.spec == key; });
    if (!table_key && !column) {
      std::vector<std::string> known(std::begin(kTableKeys), std::end(kTableKeys));
      for (const ReportColumn& c : report.columns)
        if (std::find(known.begin(), known.end(), c.spec) == known.end()) known.push_back(c.spec);
      reader.Fail(node, path.Key(key), fmt::format("unknown key (known: {})", fmt::join(known, ", ")));
    }
    const std::optional<double> value = reader.OptionalNumber(table, path, key);
    if (!std::isfinite(*value)) reader.Fail(node, path.Key(key), "must be a finite number");
    if (column) v.columns[key] = *value;
    if (key == "mean") v.mean_pct = value;
    if (key == "worst10") v.worst10_pct = value;
    if (key == "std") v.std_pct = value;
    if (key == "time_us") v.time_us = value;
    if (key == "rel_time") v.rel_time = value;
  }
  return v;
}

}  // namespace internal
}  // namespace eqbench::experiments
