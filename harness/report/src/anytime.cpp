// The anytime view of a table (report.hpp, "Anytime analysis"; docs/reports.md): fixed-budget
// quartiles of the improvement, and the runs that reached each target by each evaluation count.
#include "anytime.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "eqbench/eye/eye.hpp"

namespace eqbench::report {

std::string_view ToString(AnytimeKind kind) {
  switch (kind) {
    case AnytimeKind::kSearch: return "search";
    case AnytimeKind::kLearning: return "learning";
    case AnytimeKind::kNoTrace: return "no trace";
  }
  return "search";
}

std::size_t AnytimeView::GridIndex(std::int64_t evaluations) const {
  const auto after = std::upper_bound(grid.begin(), grid.end(), evaluations);
  return after == grid.begin() ? 0 : static_cast<std::size_t>(after - grid.begin()) - 1;
}

namespace internal {

namespace {

constexpr int kGridPointsPerDecade = 20;
constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();

using WindowKey = std::pair<int, std::int64_t>;

double Improvement(double raw, double area) {
  return eye::ImprovementPercent(raw, area).value_or(std::numeric_limits<double>::quiet_NaN());
}

// Quantile with linear interpolation between order statistics (numpy's default) of sorted values.
double SortedQuantile(const std::vector<double>& sorted, double p) {
  const double h = p * static_cast<double>(sorted.size() - 1);
  const std::size_t low = static_cast<std::size_t>(std::floor(h));
  const std::size_t high = std::min(low + 1, sorted.size() - 1);
  return sorted[low] + (h - static_cast<double>(low)) * (sorted[high] - sorted[low]);
}

std::optional<Quartiles> QuartilesOf(std::vector<double> values) {
  std::erase_if(values, [](double v) { return std::isnan(v); });
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  double sum = 0.0;
  for (double v : values) sum += v;
  return Quartiles{.q1 = SortedQuantile(values, 0.25),
                   .median = SortedQuantile(values, 0.5),
                   .q3 = SortedQuantile(values, 0.75),
                   .mean = sum / static_cast<double>(values.size()),
                   .n = values.size()};
}

// 1, then kGridPointsPerDecade log-spaced counts per decade, up to and including `last`.
std::vector<std::int64_t> LogGrid(std::int64_t last) {
  std::vector<std::int64_t> grid;
  for (int k = 0;; ++k) {
    const auto count =
        static_cast<std::int64_t>(std::llround(std::pow(10.0, static_cast<double>(k) / kGridPointsPerDecade)));
    if (count >= last) break;
    if (grid.empty() || count > grid.back()) grid.push_back(count);
  }
  grid.push_back(std::max<std::int64_t>(last, 1));
  return grid;
}

AnytimeKind KindOf(const AnytimeRowInput& row) {
  if (row.learning) return AnytimeKind::kLearning;
  const bool traced =
      std::any_of(row.runs.begin(), row.runs.end(), [](const AnytimeRun& r) { return !r.trace.empty(); });
  return traced ? AnytimeKind::kSearch : AnytimeKind::kNoTrace;
}

// The run's best area after `evaluations` evaluations, or nothing before its first value.
std::optional<double> AreaAfter(const AnytimeRun& run, AnytimeKind kind, std::int64_t evaluations) {
  if (kind == AnytimeKind::kLearning) return evaluations >= 1 ? std::optional(run.scored_area_mv_ps) : std::nullopt;
  const auto after = std::upper_bound(run.trace.begin(), run.trace.end(), evaluations,
                                      [](std::int64_t e, const store::TracePoint& p) { return e < p.evaluation; });
  if (after == run.trace.begin()) return std::nullopt;
  return std::prev(after)->best_area_mv_ps;
}

std::optional<Quartiles> QuartilesAfter(const AnytimeRowInput& row, AnytimeKind kind, std::int64_t evaluations) {
  std::vector<double> values;
  values.reserve(row.runs.size());
  for (const AnytimeRun& run : row.runs)
    if (const std::optional<double> area = AreaAfter(run, kind, evaluations))
      values.push_back(Improvement(run.raw_area_mv_ps, *area));
  return QuartilesOf(std::move(values));
}

// The first evaluation count at which the run's best area reached `area` (kNever: it did not).
std::int64_t FirstHit(const AnytimeRun& run, AnytimeKind kind, double area) {
  if (kind == AnytimeKind::kLearning) return run.scored_area_mv_ps >= area ? 1 : kNever;
  for (const store::TracePoint& p : run.trace)
    if (p.best_area_mv_ps >= area) return p.evaluation;
  return kNever;
}

std::string Caption(const AnytimeView& view) {
  std::vector<std::string> targets, tolerances;
  for (double t : kAnytimeTargets) targets.push_back(fmt::format("{:g}", t));
  for (double t : kDataProfileTolerances) tolerances.push_back(fmt::format("{:g}", t));
  return fmt::format(
      "Anytime analysis from every scored window's stored best-so-far trace (the best true-eye area the objective "
      "had returned after each evaluation). A run is one scored window of one ok trial. Each budget column: the "
      "median [first quartile, third quartile] over the runs of the window-area improvement (%) of the best point "
      "evaluated within that many objective evaluations; † marks a budget above the row's own (its best stays what it "
      "was when it stopped). The best point so far is not always the answer the method returned, so the last budget "
      "need not equal the tables' Mean. Learning rows answer each window at their inference cost (Evaluations, at "
      "least 1) after a Fit whose objective evaluations per trial are stated beside; their value is their scored "
      "answer at every budget. Targets: per window, {} of its best-known improvement (the best area any row of this "
      "table found for it, over every seed, minus the raw area); Targets hit: the share of (run, target) pairs "
      "reached within the row's evaluations. {} of {} windows had no row improving on the raw window and no target. "
      "The figures draw the same data: fixed-budget curves, runtime ECDFs over these targets, and Moré–Wild data "
      "profiles at tau = {} against evaluations / (n_p + 1), n_p = {}.",
      fmt::join(targets, ", "), view.windows_without_target, view.windows, fmt::join(tolerances, ", "), view.dimension);
}

}  // namespace

AnytimeView BuildAnytime(const std::vector<AnytimeRowInput>& rows, std::size_t dimension) {
  AnytimeView view;
  view.dimension = dimension;
  // Per window: its raw area and the best area any row found for it.
  std::map<WindowKey, std::pair<double, double>> best_known;
  std::int64_t last = 1;
  std::vector<AnytimeKind> kinds;
  for (const AnytimeRowInput& row : rows) {
    kinds.push_back(KindOf(row));
    for (const AnytimeRun& run : row.runs) {
      double best = run.scored_area_mv_ps;
      if (!run.trace.empty()) best = std::max(best, run.trace.back().best_area_mv_ps);
      const auto [it, inserted] = best_known.try_emplace({run.unit, run.offset}, run.raw_area_mv_ps, best);
      if (!inserted) it->second.second = std::max(it->second.second, best);
      if (kinds.back() == AnytimeKind::kSearch) last = std::max(last, run.evaluations);
    }
  }
  view.windows = best_known.size();
  for (const auto& [key, areas] : best_known)
    if (!(areas.second > areas.first)) ++view.windows_without_target;
  view.grid = LogGrid(last);

  for (std::size_t r = 0; r < rows.size(); ++r) {
    const AnytimeRowInput& input = rows[r];
    if (input.runs.empty()) continue;
    AnytimeRow row;
    row.label = input.label;
    row.kind = kinds[r];
    row.runs = input.runs.size();
    for (const AnytimeRun& run : input.runs) row.evaluations = std::max(row.evaluations, run.evaluations);
    if (row.kind == AnytimeKind::kLearning) {
      row.evaluations = std::max<std::int64_t>(row.evaluations, 1);
      if (!input.training_evaluations.empty()) {
        double sum = 0.0;
        for (double e : input.training_evaluations) sum += e;
        row.training_evaluations = sum / static_cast<double>(input.training_evaluations.size());
      }
    }
    if (row.kind != AnytimeKind::kNoTrace) {
      for (std::int64_t budget : kAnytimeBudgets) row.at_budget.push_back(QuartilesAfter(input, row.kind, budget));
      for (std::int64_t count : view.grid) row.curve.push_back(QuartilesAfter(input, row.kind, count));
      row.reached.assign(kAnytimeTargets.size(), std::vector<double>(view.grid.size(), 0.0));
      for (const AnytimeRun& run : input.runs) {
        const auto& [raw, best] = best_known.at({run.unit, run.offset});
        if (!(best > raw)) continue;
        ++row.target_runs;
        for (std::size_t t = 0; t < kAnytimeTargets.size(); ++t) {
          const std::int64_t hit = FirstHit(run, row.kind, raw + kAnytimeTargets[t] * (best - raw));
          for (std::size_t g = 0; g < view.grid.size(); ++g)
            if (view.grid[g] >= hit) row.reached[t][g] += 1.0;
        }
      }
      for (std::vector<double>& fractions : row.reached)
        for (double& f : fractions) f = row.target_runs == 0 ? 0.0 : f / static_cast<double>(row.target_runs);
    }
    view.rows.push_back(std::move(row));
  }
  view.caption = Caption(view);
  return view;
}

}  // namespace internal

}  // namespace eqbench::report
