// The anytime figures of a report table (report::AnytimeView; docs/reports.md, "Anytime analysis"):
//   fixed_budget_<table>  the improvement after each number of evaluations: median over the runs
//                         (windows x seeds) with a band between the quartiles, log axis; learning rows
//                         as one point at their inference cost with a quartile bar;
//   runtime_<table>       (a) the runtime ECDF over every target (fraction of (run, target) pairs
//                         reached), (b, c) Moré-Wild data profiles at tau = 0.1 and 0.01 against
//                         evaluations / (n_p + 1).
// Data: NAME.dat, one block per row: evaluations median q1 q3 n (fixed budget), or evaluations
// simplex_gradients ecdf reached_<target>... (runtime).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "report_figures.hpp"

namespace eqbench::plots {

namespace {

constexpr PanelGrid kFixedBudgetPanel{.rows = 1,
                                      .columns = 1,
                                      .panel_width_px = 640,
                                      .panel_height_px = 400,
                                      .left_px = 80,
                                      .right_px = 400,
                                      .bottom_px = 70,
                                      .top_px = 60,
                                      .gap_x_px = 0,
                                      .gap_y_px = 0};
constexpr PanelGrid kRuntimePanels{.rows = 1,
                                   .columns = 3,
                                   .panel_width_px = 380,
                                   .panel_height_px = 320,
                                   .left_px = 80,
                                   .right_px = 400,
                                   .bottom_px = 70,
                                   .top_px = 100,
                                   .gap_x_px = 70,
                                   .gap_y_px = 0};
constexpr int kPointInterval = 10;     // a marker every 10 grid points (two per decade)
constexpr std::size_t kMostBands = 4;  // more rows' quartile bands hide each other: medians only

bool Drawn(const report::AnytimeRow& row) { return row.kind != report::AnytimeKind::kNoTrace; }

std::string Grouped(double value) {
  std::string digits = fmt::format("{:.0f}", value);
  for (int i = static_cast<int>(digits.size()) - 3; i > 0; i -= 3) digits.insert(static_cast<std::size_t>(i), ",");
  return digits;
}

// The key entry of a row: learning rows say what their one point costs.
std::string KeyTitle(const report::AnytimeRow& row) {
  if (row.kind != report::AnytimeKind::kLearning) return row.label;
  return fmt::format("{} (learning: {}{} eval.)", row.label, Grouped(static_cast<double>(row.evaluations)),
                     row.training_evaluations ? " + " + Grouped(*row.training_evaluations) + " training" : "");
}

std::size_t TargetIndex(double fraction) {
  for (std::size_t t = 0; t < report::kAnytimeTargets.size(); ++t)
    if (std::abs(report::kAnytimeTargets[t] - fraction) < 1e-12) return t;
  return report::kAnytimeTargets.size() - 1;
}

// Dotted lines at the table's budgets that lie inside the drawn range.
std::string BudgetMarks(std::int64_t last) {
  std::string marks;
  int arrow = 1;
  for (std::int64_t budget : report::kAnytimeBudgets)
    if (budget <= last)
      marks += fmt::format(
          "  set arrow {0} from first {1}, graph 0 to first {1}, graph 1 nohead lc rgb \"#999999\" dt 3 back\n",
          arrow++, budget);
  return marks;
}

// The table in a figure title, named as the other figures name equalizers: "DFE-4", or its block
// and objective too ("Learning methods on the true eye, DFE-4").
std::string TableWords(const report::Table& table) {
  std::string words = EqualizerTitle(table.equalizer);
  if (!table.block.empty()) words = table.block + ", " + words;
  if (table.title.find("(objective: ") != std::string::npos) words += " (objective: " + table.objective + ")";
  return words;
}

std::string NoSearchReason(const report::AnytimeView& view) {
  if (view.empty()) return "no row with results";
  return "no row with a stored best-so-far trace or a learning answer (a search that evaluates no eye or optimizes a "
         "latent objective records none; stores written before schema version 5 hold no per-window traces)";
}

}  // namespace

FigureOrSkip FixedBudgetFigure(const report::Table& table, const std::string& suffix, const StoredRun& stored) {
  const std::string name = "fixed_budget_" + suffix;
  const report::AnytimeView& view = table.anytime;
  if (std::none_of(view.rows.begin(), view.rows.end(), Drawn)) return {std::nullopt, {name, NoSearchReason(view)}};
  std::string data = "# Improvement (%) of the best point evaluated within `evaluations`: median, quartiles, runs.\n";
  std::string plot;
  const bool bands = std::count_if(view.rows.begin(), view.rows.end(), [](const report::AnytimeRow& r) {
                       return r.kind == report::AnytimeKind::kSearch;
                     }) <= static_cast<std::ptrdiff_t>(kMostBands);
  std::size_t block = 0, runs = 0;
  for (std::size_t k = 0; k < view.rows.size(); ++k) {
    const report::AnytimeRow& row = view.rows[k];
    if (!Drawn(row)) continue;
    if (block > 0) data += "\n\n";
    data += fmt::format("# block {}: {} ({}), {} runs\n# evaluations median q1 q3 n\n", block, row.label,
                        report::ToString(row.kind), row.runs);
    const SeriesStyle style = StyleOf(k);
    if (!plot.empty()) plot += ", \\\n       ";
    if (row.kind == report::AnytimeKind::kLearning) {
      const report::Quartiles& q = *row.curve.front();
      data += fmt::format("{} {} {} {} {}\n", row.evaluations, NumberText(q.median), NumberText(q.q1), NumberText(q.q3),
                          q.n);
      plot += fmt::format("\"{}.dat\" index {} using 1:2:3:4 with yerrorbars {} ps 1.5 lw 1.5 title {}", name, block,
                          style.Line(), GnuplotQuote(KeyTitle(row)));
    } else {
      for (std::size_t g = 0; g < view.grid.size() && view.grid[g] <= row.evaluations; ++g) {
        if (!row.curve[g]) continue;
        const report::Quartiles& q = *row.curve[g];
        data += fmt::format("{} {} {} {} {}\n", view.grid[g], NumberText(q.median), NumberText(q.q1), NumberText(q.q3),
                            q.n);
      }
      if (bands)
        plot += fmt::format("\"{}.dat\" index {} using 1:3:4 with filledcurves lc rgb \"{}\" notitle, \\\n       ",
                            name, block, style.colour);
      plot += fmt::format("\"{}.dat\" index {} using 1:2 with linespoints {} lw 2 pi {} ps 0.9 title {}", name, block,
                          style.Line(), kPointInterval, GnuplotQuote(KeyTitle(row)));
    }
    runs += row.runs;
    ++block;
  }
  PanelGrid grid = kFixedBudgetPanel;
  grid.FitKey(block);
  std::string body = grid.Start(fmt::format("Fixed-budget improvement, {}", TableWords(table)));
  body += grid.KeyBesideTheFigure();
  body += fmt::format(
      "  set logscale x 10\n  set xrange [0.8:{}]\n  set format x \"%.0f\"\n  set grid lc rgb \"#E6E6E6\"\n"
      "  set style fill transparent solid 0.15 noborder\n"
      "  set xlabel \"objective evaluations per window (log scale; dotted: the table's budgets)\"\n"
      "  set ylabel {}\n{}  plot {}\n  unset multiplot",
      NumberText(1.25 * static_cast<double>(view.grid.back())),
      GnuplotQuote(bands ? "window-area improvement (%): median, quartile band"
                         : "window-area improvement (%): median"),
      BudgetMarks(view.grid.back()), plot);
  Figure figure{
      .name = name,
      .title = fmt::format("Fixed-budget improvement, {}", TableWords(table)),
      .caption = fmt::format(
          "For each search row, the window-area improvement (%) of the best point it had evaluated after each "
          "number of objective evaluations: the median over its runs ({} in all; a run: one scored window of "
          "one seed){}; a row's line ends at its own budget. "
          "Learning rows: one point at their inference cost (the evaluations each window cost, at least 1) "
          "with a bar between the quartiles; their training evaluations are in the key. Dotted lines: the "
          "budgets of the anytime table, which also gives the quartiles.",
          runs,
          bands ? " with a band between the first and third quartiles"
                : fmt::format(
                      " (with more than {} search rows the quartile bands would hide each other and are left out)",
                      kMostBands)),
      .script = {},
      .data = {{name + ".dat", data}}};
  return WithScript(std::move(figure), stored, grid.width_px(), grid.height_px(), body);
}

FigureOrSkip RuntimeProfilesFigure(const report::Table& table, const std::string& suffix, const StoredRun& stored) {
  const std::string name = "runtime_" + suffix;
  const report::AnytimeView& view = table.anytime;
  if (std::none_of(view.rows.begin(), view.rows.end(),
                   [](const report::AnytimeRow& r) { return Drawn(r) && r.target_runs > 0; }))
    return {std::nullopt,
            {name, view.windows_without_target == view.windows && !view.empty()
                       ? "no window was improved by any row: there is no target"
                       : NoSearchReason(view)}};
  const double simplex = static_cast<double>(view.dimension + 1);
  std::string data =
      "# Fraction of a row's runs that had reached each target within `evaluations` (targets: fractions "
      "of the window's best-known improvement).\n# evaluations simplex_gradients ecdf_all_targets";
  for (double t : report::kAnytimeTargets) data += fmt::format(" reached_{}", NumberText(t));
  data += "\n";
  std::string panels[3];
  std::size_t block = 0;
  for (std::size_t k = 0; k < view.rows.size(); ++k) {
    const report::AnytimeRow& row = view.rows[k];
    if (!Drawn(row) || row.target_runs == 0) continue;
    if (block > 0) data += "\n\n";
    data += fmt::format("# block {}: {} ({}), {} runs with a target\n", block, row.label, report::ToString(row.kind),
                        row.target_runs);
    for (std::size_t g = 0; g < view.grid.size(); ++g) {
      if (row.kind == report::AnytimeKind::kSearch && view.grid[g] > row.evaluations) break;  // its own budget
      double all = 0.0;
      for (const std::vector<double>& fractions : row.reached) all += fractions[g];
      data += fmt::format("{} {} {}", view.grid[g], NumberText(static_cast<double>(view.grid[g]) / simplex),
                          NumberText(all / static_cast<double>(row.reached.size())));
      for (const std::vector<double>& fractions : row.reached) data += " " + NumberText(fractions[g]);
      data += "\n";
    }
    const std::string line = fmt::format("with linespoints {} lw 2 pi {} ps 0.9", StyleOf(k).Line(), kPointInterval);
    const std::size_t columns[3] = {3, 4 + TargetIndex(1.0 - report::kDataProfileTolerances[0]),
                                    4 + TargetIndex(1.0 - report::kDataProfileTolerances[1])};
    for (int p = 0; p < 3; ++p) {
      if (!panels[p].empty()) panels[p] += ", \\\n       ";
      panels[p] += fmt::format("\"{}.dat\" index {} using {}:{} {} {}", name, block, p == 0 ? 1 : 2, columns[p], line,
                               p == 0 ? "title " + GnuplotQuote(KeyTitle(row)) : std::string("notitle"));
    }
    ++block;
  }
  std::string targets;
  for (double t : report::kAnytimeTargets) targets += (targets.empty() ? "" : ", ") + NumberText(t);
  PanelGrid grid = kRuntimePanels;
  grid.FitKey(block);
  std::string body = grid.Start(fmt::format("Runtime distributions, {}", TableWords(table)));
  body += grid.KeyBesideTheFigure();
  body += "  set logscale x 10\n  set format x \"%g\"\n  set yrange [0:1.02]\n  set grid lc rgb \"#E6E6E6\"\n";
  body += fmt::format(
      "  set title \"(a) runtime ECDF over the targets {}\\nof each window's best-known improvement\"\n"
      "  set xlabel \"objective evaluations per window (log scale)\"\n"
      "  set ylabel \"fraction of (run, target) pairs reached\"\n  plot {}\n",
      targets, panels[0]);
  for (int p = 1; p < 3; ++p)
    body += fmt::format(
        "  set title \"({}) data profile, τ = {}: runs reaching\\n{} % of the best-known improvement\"\n"
        "  set xlabel \"evaluations / (n_p + 1), n_p = {} (log scale)\"\n  set ylabel \"fraction of runs solved\"\n"
        "  plot {}\n",
        p == 1 ? 'b' : 'c', NumberText(report::kDataProfileTolerances[p - 1]),
        NumberText(100.0 * (1.0 - report::kDataProfileTolerances[p - 1])), view.dimension, panels[p]);
  body += "  unset multiplot";
  Figure figure{
      .name = name,
      .title = fmt::format("Runtime distributions, {}", TableWords(table)),
      .caption = fmt::format(
          "Targets per window: the fractions {} of its best-known improvement (the best area any row of this table "
          "found for it minus the raw area); {} of {} windows had no improvement by any row and no target. (a) Runtime "
          "ECDF: the fraction of (run, target) pairs a row had reached after each number of objective evaluations. "
          "(b, c) Moré–Wild data profiles: the fraction of runs that reached 1 - tau of the best-known improvement "
          "within the budget in simplex gradients (evaluations / (n_p + 1)). A learning row reaches what it reaches "
          "with its one answer, so its lines are flat; a search row's line ends at its own budget.",
          targets, view.windows_without_target, view.windows),
      .script = {},
      .data = {{name + ".dat", data}}};
  return WithScript(std::move(figure), stored, grid.width_px(), grid.height_px(), body);
}

}  // namespace eqbench::plots
