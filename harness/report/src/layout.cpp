#include "layout.hpp"

#include <cmath>

#include <fmt/format.h>

#include "columns.hpp"

namespace eqbench::report::internal {

namespace {

// Decimals of the paper's tables: one for means and times, two for SDs and ratios; we print two
// for the improvements (the differences between methods are often below 0.1 percentage points).
constexpr int kPercentDecimals = 2;
constexpr int kTimeDecimals = 1;
constexpr int kStatisticDecimals = 2;

std::string Count(std::size_t n) { return std::to_string(n); }

std::string WithCi(const std::optional<Interval>& ci) {
  if (!ci) return Missing();
  return fmt::format("[{}, {}]", Fixed(ci->low, kPercentDecimals), Fixed(ci->high, kPercentDecimals));
}

// "t**": Holm-adjusted p below the level; "t*": only the unadjusted p.
std::string Mark(const char* test, double p, double p_holm) {
  if (std::isnan(p)) return "";
  if (p_holm < kSignificance) return std::string(test) + "**";
  if (p < kSignificance) return std::string(test) + "*";
  return "";
}

std::string ColumnText(const std::string& kind, const std::optional<double>& value) {
  return kind == "convergence_rate" ? Ratio(value) : Fixed(value, internal::ColumnDecimals(kind));
}

// A table with the experiment's [report] columns: Method, the columns, Windows, Failed, and the
// reference values of the same columns.
Grid CustomGrid(const Table& table) {
  Grid grid;
  grid.title = table.title;
  grid.caption = table.caption;
  grid.headers = {"Method"};
  for (const experiments::ReportColumn& column : table.columns) grid.headers.push_back(ColumnHeader(column));
  grid.headers.insert(grid.headers.end(), {"Windows", "Failed"});
  if (table.has_reference()) {
    grid.groups = {{"", 1},
                   {"eqbench (this run)", table.columns.size() + 2},
                   {"reference: " + table.reference_source, table.columns.size()}};
    for (const experiments::ReportColumn& column : table.columns)
      grid.headers.push_back("Ref. " + ColumnHeader(column));
  }
  grid.numeric.assign(grid.headers.size(), true);
  grid.numeric[0] = false;
  for (const MethodSummary& s : table.rows) {
    std::vector<Cell> row = {{s.label + (s.baseline ? " (baseline)" : "")}};
    for (std::size_t c = 0; c < table.columns.size(); ++c)
      row.push_back(
          {ColumnText(table.columns[c].kind, c < s.column_values.size() ? s.column_values[c] : std::nullopt)});
    row.insert(row.end(), {{Count(s.n_windows)}, {Count(s.trials_failed)}});
    if (table.has_reference()) {
      for (const experiments::ReportColumn& column : table.columns) {
        std::optional<double> value;
        if (s.reference) {
          const auto found = s.reference->columns.find(column.spec);
          if (found != s.reference->columns.end()) value = found->second;
        }
        row.push_back({ColumnText(column.kind, value)});
      }
    }
    for (Cell& cell : row) cell.bold = s.baseline;
    grid.rows.push_back(std::move(row));
  }
  grid.notes = table.footnotes;
  return grid;
}

Grid MainGrid(const Table& table) {
  if (!table.columns.empty()) return CustomGrid(table);
  Grid grid;
  grid.title = table.title;
  grid.caption = table.caption;
  grid.headers = {"Method", "Mean (%)", "Worst-10% (%)", "Std (%)", "Time (µs)", "Rel. time", "Windows", "Failed"};
  if (table.has_reference()) {
    grid.groups = {{"", 1}, {"eqbench (this run)", 7}, {"reference: " + table.reference_source, 5}};
    grid.headers.insert(grid.headers.end(),
                        {"Ref. mean (%)", "Ref. worst-10% (%)", "Ref. std (%)", "Ref. time (µs)", "Ref. rel. time"});
  }
  grid.numeric.assign(grid.headers.size(), true);
  grid.numeric[0] = false;
  for (const MethodSummary& s : table.rows) {
    std::vector<Cell> row = {{s.label + (s.baseline ? " (baseline)" : "")},
                             {Fixed(s.mean, kPercentDecimals)},
                             {Fixed(s.worst10, kPercentDecimals)},
                             {Fixed(s.std, kPercentDecimals)},
                             {Fixed(s.time_us, kTimeDecimals)},
                             {Ratio(s.rel_time)},
                             {Count(s.n_windows)},
                             {Count(s.trials_failed)}};
    if (table.has_reference()) {
      const experiments::ReferenceValues r = s.reference.value_or(experiments::ReferenceValues{});
      row.insert(row.end(), {{Fixed(r.mean_pct, 1)},
                             {Fixed(r.worst10_pct, 1)},
                             {Fixed(r.std_pct, 2)},
                             {Fixed(r.time_us, 1)},
                             {Ratio(r.rel_time)}});
    }
    for (Cell& cell : row) cell.bold = s.baseline;
    grid.rows.push_back(std::move(row));
  }
  grid.notes = table.footnotes;
  return grid;
}

Grid TestGrid(const Table& table, const TestBlock& block) {
  Grid grid;
  const bool by_unit = block.pairing == Pairing::kUnit;
  grid.title = fmt::format("Tests against the baseline ({}), paired by {}", table.baseline,
                           by_unit ? "DRAM unit" : "(unit, seed)");
  grid.caption = fmt::format(
      "Pairs: the mean improvement of each {} for the row and for the baseline; Δ mean: the mean of the differences "
      "(row minus baseline), percentage points. t: paired t-test, two-sided; W: Wilcoxon signed-rank statistic "
      "min(R+, R−), two-sided, zero differences dropped, exact null when there are no ties or zeros and at most 50 "
      "pairs (scipy 1.15's default rule), else the normal approximation; Bonf. and Holm: p adjusted over the {} "
      "comparisons of this block; d_z: Cohen's d_z, the mean over the SD of the differences. Sig.: ** Holm-adjusted "
      "p < {}, * unadjusted p < {} only (t: t-test, W: Wilcoxon).",
      by_unit ? "DRAM unit (over its windows and seeds)" : "(unit, seed) (over its windows)", block.comparisons,
      kSignificance, kSignificance);
  grid.headers = {"Method", "n",     "Δ mean (pp)", "t",        "p (t)",    "Bonf. (t)", "Holm (t)",
                  "W",      "p (W)", "Bonf. (W)",   "Holm (W)", "W method", "d_z",       "Sig."};
  grid.numeric.assign(grid.headers.size(), true);
  grid.numeric[0] = false;
  grid.numeric[11] = false;
  grid.numeric[13] = false;
  for (const Comparison& c : block.rows) {
    if (!c.tested) {
      std::vector<Cell> row(grid.headers.size(), Cell{Missing()});
      row[0] = {c.label};
      row[1] = {Count(c.n_pairs)};
      row[13] = {""};
      grid.rows.push_back(std::move(row));
      grid.notes.push_back(fmt::format("{}: {}.", c.label, c.note));
      continue;
    }
    const std::string t_mark = Mark("t", c.t_p, c.t_p_holm);
    const std::string w_mark = Mark("W", c.w_p, c.w_p_holm);
    grid.rows.push_back({{c.label},
                         {Count(c.n_pairs)},
                         {Fixed(c.mean_diff, kPercentDecimals)},
                         {Fixed(c.t, kStatisticDecimals)},
                         {PValue(c.t_p)},
                         {PValue(c.t_p_bonferroni)},
                         {PValue(c.t_p_holm)},
                         {Fixed(c.w_statistic, c.w_statistic == std::floor(c.w_statistic) ? 0 : 1)},
                         {PValue(c.w_p)},
                         {PValue(c.w_p_bonferroni)},
                         {PValue(c.w_p_holm)},
                         {c.w_method},
                         {Fixed(c.d_z, kStatisticDecimals)},
                         {t_mark + (t_mark.empty() || w_mark.empty() ? "" : " ") + w_mark}});
    if (!c.note.empty()) grid.notes.push_back(fmt::format("{}: {}.", c.label, c.note));
  }
  grid.notes.insert(grid.notes.begin(), block.notes.begin(), block.notes.end());
  return grid;
}

Grid IntervalGrid(const Table& table) {
  Grid grid;
  grid.title = "95% confidence intervals and rank stability (bootstrap)";
  grid.caption = table.intervals_note;
  grid.headers = {"Method", "Mean (%)", "95% CI", "Worst-10% (%)", "95% CI", "Units", "Rank", "P(rank kept)"};
  grid.numeric = {false, true, true, true, true, true, true, true};
  for (const MethodSummary& s : table.rows) {
    if (!s.has_results()) continue;
    grid.rows.push_back({{s.label},
                         {Fixed(s.mean, kPercentDecimals)},
                         {WithCi(s.mean_ci)},
                         {Fixed(s.worst10, kPercentDecimals)},
                         {WithCi(s.worst10_ci)},
                         {Count(s.n_units)},
                         {s.rank ? Count(static_cast<std::size_t>(*s.rank)) : Missing()},
                         {Fixed(s.rank_kept, kStatisticDecimals)}});
  }
  return grid;
}

Grid GeneralizationGrid(const Table& table) {
  Grid grid;
  grid.title = "Generalization: training units vs held-out units";
  grid.caption = table.generalization_note;
  grid.headers = {"Method",   "Training units mean (%)", "Windows",         "Held-out mean (%)", "Windows",
                  "Gap (pp)", "Epochs to 95%",           "Training windows"};
  grid.numeric = {false, true, true, true, true, true, true, true};
  for (const GeneralizationRow& g : table.generalization) {
    grid.rows.push_back({{g.label},
                         {Fixed(g.train_mean, kPercentDecimals)},
                         {Count(g.n_train_windows)},
                         {Fixed(g.heldout_mean, kPercentDecimals)},
                         {Count(g.n_heldout_windows)},
                         {Fixed(g.gap, kPercentDecimals)},
                         {Fixed(g.epochs_to_95, 1)},
                         {Fixed(g.training_windows, 0)}});
  }
  return grid;
}

// 4000 -> "4,000".
std::string Thousands(double value) {
  std::string digits = fmt::format("{:.0f}", value);
  for (int i = static_cast<int>(digits.size()) - 3; i > (digits.front() == '-' ? 1 : 0); i -= 3) digits.insert(i, ",");
  return digits;
}

std::string QuartilesText(const std::optional<Quartiles>& q, bool beyond_budget) {
  if (!q) return Missing();
  return fmt::format("{} [{}, {}]{}", Fixed(q->median, kPercentDecimals), Fixed(q->q1, kPercentDecimals),
                     Fixed(q->q3, kPercentDecimals), beyond_budget ? " †" : "");
}

Grid AnytimeGrid(const Table& table) {
  const AnytimeView& view = table.anytime;
  Grid grid;
  grid.title = "Anytime: improvement at fixed budgets";
  grid.caption = view.caption;
  grid.headers = {"Method", "Kind", "Evaluations per window", "Fit evaluations"};
  for (std::int64_t budget : kAnytimeBudgets) grid.headers.push_back(fmt::format("At {} (%)", Thousands(budget)));
  grid.headers.insert(grid.headers.end(), {"Targets hit (%)", "Runs"});
  grid.numeric.assign(grid.headers.size(), true);
  grid.numeric[0] = grid.numeric[1] = false;
  for (const AnytimeRow& row : view.rows) {
    std::vector<Cell> cells = {{row.label},
                               {std::string(ToString(row.kind))},
                               {Thousands(row.evaluations)},
                               {row.training_evaluations ? Thousands(*row.training_evaluations) : Missing()}};
    for (std::size_t b = 0; b < kAnytimeBudgets.size(); ++b)
      cells.push_back({QuartilesText(b < row.at_budget.size() ? row.at_budget[b] : std::nullopt,
                                     row.kind == AnytimeKind::kSearch && kAnytimeBudgets[b] > row.evaluations)});
    std::optional<double> hit;
    if (row.target_runs > 0) {
      double sum = 0.0;
      for (const std::vector<double>& fractions : row.reached) sum += fractions[view.GridIndex(row.evaluations)];
      hit = 100.0 * sum / static_cast<double>(row.reached.size());
    }
    cells.insert(cells.end(), {{Fixed(hit, 1)}, {Count(row.runs)}});
    grid.rows.push_back(std::move(cells));
  }
  return grid;
}

}  // namespace

std::vector<Grid> Layout(const Table& table) {
  std::vector<Grid> grids = {MainGrid(table)};
  for (const TestBlock& block : table.tests) grids.push_back(TestGrid(table, block));
  grids.push_back(IntervalGrid(table));
  grids.push_back(GeneralizationGrid(table));
  if (!table.anytime.empty()) grids.push_back(AnytimeGrid(table));
  return grids;
}

std::string Introduction(const Report& report) {
  std::string text;
  if (!report.description.empty()) text += report.description + ". ";
  if (!report.profile.empty()) text += fmt::format("Profile: {}. ", report.profile);
  return text + report.provenance + " Every column and test: docs/reports.md.";
}

std::string MarkdownTitle(std::string_view experiment) { return fmt::format("# {}: comparison tables", experiment); }

std::string Missing() { return "—"; }

std::string Fixed(const std::optional<double>& value, int decimals) {
  if (!value || std::isnan(*value)) return Missing();
  if (std::isinf(*value)) return *value > 0 ? "∞" : "−∞";
  const std::string text = fmt::format("{:.{}f}", *value, decimals);
  // -0.00 would claim a sign the rounded value does not have.
  return text.find_first_not_of("-0.") == std::string::npos ? text.substr(text.front() == '-' ? 1 : 0) : text;
}

std::string PValue(double p) {
  if (std::isnan(p)) return Missing();
  if (p == 0.0) return "0";
  if (p >= 0.001) return fmt::format("{:.4f}", p);
  return fmt::format("{:.1e}", p);
}

std::string Ratio(const std::optional<double>& value) {
  if (!value || !std::isfinite(*value)) return Missing();
  return fmt::format("{:.2f}×", *value);
}

}  // namespace eqbench::report::internal
