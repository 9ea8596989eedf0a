// The machine-readable renderings: CSV (one line per method row of every table) and JSON (the
// whole model). Numbers at full precision (shortest round-trip text); a value that does not exist
// is an empty CSV field or a JSON null.
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "columns.hpp"
#include "deployment_layout.hpp"
#include "eqbench/report/report.hpp"
#include "layout.hpp"

namespace eqbench::report {

namespace {

using nlohmann::json;

json Number(const std::optional<double>& value) {
  if (!value || !std::isfinite(*value)) return nullptr;
  return *value;
}

json Number(double value) { return Number(std::optional<double>(value)); }

json IntervalJson(const std::optional<Interval>& ci) {
  if (!ci) return nullptr;
  return json::array({ci->low, ci->high});
}

json ReferenceJson(const std::optional<experiments::ReferenceValues>& r) {
  if (!r) return nullptr;
  json reference = {{"mean", Number(r->mean_pct)},
                    {"worst10", Number(r->worst10_pct)},
                    {"std", Number(r->std_pct)},
                    {"time_us", Number(r->time_us)},
                    {"rel_time", Number(r->rel_time)}};
  if (!r->columns.empty()) reference["columns"] = r->columns;
  return reference;
}

// The [report] columns of a row, by spec.
json ColumnsJson(const Table& table, const MethodSummary& s) {
  json columns = json::object();
  for (std::size_t c = 0; c < table.columns.size() && c < s.column_values.size(); ++c)
    columns[table.columns[c].spec] = Number(s.column_values[c]);
  return columns;
}

json RowJson(const Table& table, const MethodSummary& s) {
  return {{"table", table.id},
          {"equalizer", table.equalizer},
          {"method", s.label},
          {"plugin", s.plugin},
          {"objective", s.objective},
          {"baseline", s.baseline},
          {"mean", Number(s.mean)},
          {"worst10", Number(s.worst10)},
          {"std", Number(s.std)},
          {"time_us", Number(s.time_us)},
          {"rel_time", Number(s.rel_time)},
          {"n_windows", s.n_windows},
          {"n_failed", s.trials_failed},
          {"n_excluded", s.n_excluded},
          {"n_units", s.n_units},
          {"n_seeds", s.n_seeds},
          {"cells", s.cells},
          {"trials_ok", s.trials_ok},
          {"trials_incomplete", s.trials_incomplete},
          {"cells_not_run", s.cells_not_run},
          {"no_results_reason", s.no_results_reason},
          {"mean_ci", IntervalJson(s.mean_ci)},
          {"worst10_ci", IntervalJson(s.worst10_ci)},
          {"rank", s.rank ? json(*s.rank) : json(nullptr)},
          {"rank_kept", Number(s.rank_kept)},
          {"reference", ReferenceJson(s.reference)},
          {"columns", ColumnsJson(table, s)}};
}

json ComparisonJson(const Comparison& c) {
  json row = {{"method", c.label}, {"n_pairs", c.n_pairs}, {"tested", c.tested}, {"note", c.note}};
  if (!c.tested) return row;
  row["mean_diff"] = Number(c.mean_diff);
  row["t_test"] = {{"t", Number(c.t)},
                   {"df", Number(c.df)},
                   {"p", Number(c.t_p)},
                   {"p_bonferroni", Number(c.t_p_bonferroni)},
                   {"p_holm", Number(c.t_p_holm)}};
  row["wilcoxon"] = {{"statistic", Number(c.w_statistic)},
                     {"p", Number(c.w_p)},
                     {"p_bonferroni", Number(c.w_p_bonferroni)},
                     {"p_holm", Number(c.w_p_holm)},
                     {"method", c.w_method}};
  row["cohens_dz"] = Number(c.d_z);
  return row;
}

json QuartilesJson(const std::optional<Quartiles>& q) {
  if (!q) return nullptr;
  return {{"q1", Number(q->q1)},
          {"median", Number(q->median)},
          {"q3", Number(q->q3)},
          {"mean", Number(q->mean)},
          {"n", q->n}};
}

json AnytimeJson(const AnytimeView& view) {
  json rows = json::array();
  for (const AnytimeRow& row : view.rows) {
    json at_budget = json::array();
    for (const std::optional<Quartiles>& q : row.at_budget) at_budget.push_back(QuartilesJson(q));
    json curve = json::array();
    for (const std::optional<Quartiles>& q : row.curve) curve.push_back(QuartilesJson(q));
    rows.push_back({{"method", row.label},
                    {"kind", ToString(row.kind)},
                    {"runs", row.runs},
                    {"evaluations", row.evaluations},
                    {"training_evaluations", Number(row.training_evaluations)},
                    {"at_budget", at_budget},
                    {"curve", curve},
                    {"reached", row.reached},
                    {"target_runs", row.target_runs}});
  }
  return {{"budgets", kAnytimeBudgets},
          {"targets", kAnytimeTargets},
          {"data_profile_tolerances", kDataProfileTolerances},
          {"grid", view.grid},
          {"dimension", view.dimension},
          {"windows", view.windows},
          {"windows_without_target", view.windows_without_target},
          {"caption", view.caption},
          {"rows", rows}};
}

// The anytime row of a table row, if it has one.
const AnytimeRow* AnytimeRowOf(const Table& table, const std::string& label) {
  for (const AnytimeRow& row : table.anytime.rows)
    if (row.label == label) return &row;
  return nullptr;
}

json TableJson(const Table& table) {
  json tests = json::array();
  for (const TestBlock& block : table.tests) {
    json rows = json::array();
    for (const Comparison& c : block.rows) rows.push_back(ComparisonJson(c));
    tests.push_back({{"pairing", ToString(block.pairing)},
                     {"comparisons", block.comparisons},
                     {"significance", kSignificance},
                     {"notes", block.notes},
                     {"rows", rows}});
  }
  json generalization = json::array();
  for (const GeneralizationRow& g : table.generalization)
    generalization.push_back({{"method", g.label},
                              {"train_mean", Number(g.train_mean)},
                              {"heldout_mean", Number(g.heldout_mean)},
                              {"gap", Number(g.gap)},
                              {"epochs_to_95", Number(g.epochs_to_95)},
                              {"training_windows", Number(g.training_windows)},
                              {"n_train_windows", g.n_train_windows},
                              {"n_heldout_windows", g.n_heldout_windows}});
  return {{"id", table.id},
          {"title", table.title},
          {"equalizer", table.equalizer},
          {"objective", table.objective},
          {"caption", table.caption},
          {"baseline", table.baseline},
          {"reference_source", table.reference_source},
          {"footnotes", table.footnotes},
          {"block", table.block},
          {"columns",
           [&] {
             json specs = json::array();
             for (const experiments::ReportColumn& column : table.columns) specs.push_back(column.spec);
             return specs;
           }()},
          {"column_headers",
           [&] {
             json headers = json::array();
             for (const experiments::ReportColumn& column : table.columns)
               headers.push_back(internal::ColumnHeader(column));
             return headers;
           }()},
          {"column_decimals",
           [&] {
             json decimals = json::array();
             for (const experiments::ReportColumn& column : table.columns)
               decimals.push_back(internal::ColumnDecimals(column.kind));
             return decimals;
           }()},
          {"tests", tests},
          {"intervals_note", table.intervals_note},
          {"generalization", generalization},
          {"generalization_note", table.generalization_note},
          {"anytime", AnytimeJson(table.anytime)}};
}

// RFC 4180: a field with a comma, quote or line break is quoted, quotes doubled.
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string CsvNumber(const std::optional<double>& value) {
  return value && std::isfinite(*value) ? fmt::format("{}", *value) : "";
}

}  // namespace

std::string RenderJson(const Report& report) {
  json rows = json::array();
  json tables = json::array();
  for (const Table& table : report.tables) {
    for (const MethodSummary& s : table.rows) rows.push_back(RowJson(table, s));
    tables.push_back(TableJson(table));
  }
  const json document = {{"format", internal::kJsonFormat},
                         {"experiment", report.experiment},
                         {"description", report.description},
                         {"profile", report.profile},
                         {"provenance", report.provenance},
                         {"tail_alpha", kTailAlpha},
                         {"confidence", kConfidence},
                         {"rows", rows},
                         {"tables", tables},
                         {"deployment", internal::DeploymentJson(report.deployment)}};
  return document.dump(2) + "\n";
}

std::string RenderCsv(const Report& report) {
  std::string text(internal::kCsvFixedColumns);
  // The [report] columns (every table of a report has the experiment's), then their reference values.
  const std::vector<experiments::ReportColumn> columns =
      report.tables.empty() ? std::vector<experiments::ReportColumn>{} : report.tables.front().columns;
  for (const experiments::ReportColumn& column : columns) text += "," + CsvField("col:" + column.spec);
  for (const experiments::ReportColumn& column : columns) text += "," + CsvField("ref:" + column.spec);
  for (std::int64_t budget : kAnytimeBudgets) text += fmt::format(",median_at_{}", budget);
  text += "\n";
  for (const Table& table : report.tables) {
    for (const MethodSummary& s : table.rows) {
      const experiments::ReferenceValues r = s.reference.value_or(experiments::ReferenceValues{});
      auto low = [](const std::optional<Interval>& ci) { return ci ? std::optional(ci->low) : std::nullopt; };
      auto high = [](const std::optional<Interval>& ci) { return ci ? std::optional(ci->high) : std::nullopt; };
      const std::vector<std::string> fields = {CsvField(table.id),
                                               CsvField(table.equalizer),
                                               CsvField(table.objective),
                                               CsvField(s.label),
                                               CsvField(s.plugin),
                                               s.baseline ? "1" : "0",
                                               CsvNumber(s.mean),
                                               CsvNumber(s.worst10),
                                               CsvNumber(s.std),
                                               CsvNumber(s.time_us),
                                               CsvNumber(s.rel_time),
                                               std::to_string(s.n_windows),
                                               std::to_string(s.trials_failed),
                                               std::to_string(s.n_excluded),
                                               std::to_string(s.n_units),
                                               std::to_string(s.n_seeds),
                                               std::to_string(s.cells),
                                               std::to_string(s.trials_ok),
                                               std::to_string(s.trials_incomplete),
                                               std::to_string(s.cells_not_run),
                                               CsvNumber(low(s.mean_ci)),
                                               CsvNumber(high(s.mean_ci)),
                                               CsvNumber(low(s.worst10_ci)),
                                               CsvNumber(high(s.worst10_ci)),
                                               s.rank ? std::to_string(*s.rank) : std::string(),
                                               CsvNumber(s.rank_kept),
                                               CsvNumber(r.mean_pct),
                                               CsvNumber(r.worst10_pct),
                                               CsvNumber(r.std_pct),
                                               CsvNumber(r.time_us),
                                               CsvNumber(r.rel_time),
                                               CsvField(s.no_results_reason)};
      for (std::size_t i = 0; i < fields.size(); ++i) text += (i == 0 ? "" : ",") + fields[i];
      for (std::size_t c = 0; c < columns.size(); ++c)
        text += "," + CsvNumber(c < s.column_values.size() ? s.column_values[c] : std::nullopt);
      for (const experiments::ReportColumn& column : columns) {
        const auto found = r.columns.find(column.spec);
        text += "," + CsvNumber(found != r.columns.end() ? std::optional(found->second) : std::nullopt);
      }
      const AnytimeRow* anytime = AnytimeRowOf(table, s.label);
      for (std::size_t b = 0; b < kAnytimeBudgets.size(); ++b) {
        const bool has = anytime != nullptr && b < anytime->at_budget.size() && anytime->at_budget[b];
        text += "," + CsvNumber(has ? std::optional(anytime->at_budget[b]->median) : std::nullopt);
      }
      text += "\n";
    }
  }
  return text;
}

}  // namespace eqbench::report
