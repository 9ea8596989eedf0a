// The convergence figure: every curve the trials stored (the training_curve table), one panel per
// metric, one line per series: the mean over its ok trials (seeds) at each step, with a band from
// the smallest to the largest trial's value. Search trials store the best-so-far improvement
// against evaluations (runner::kBestSoFarMetric); learning methods store their training curves.
// Data: NAME.dat, one block per (metric, series): step mean min max n (n: trials with a finite
// value at that step; a NaN value, a diverged loss, is left out of the mean and the band).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "eqbench/runner/eye_objective.hpp"
#include "report_figures.hpp"
#include "return_distribution_figure.hpp"

namespace eqbench::plots {

namespace {

// One panel per metric, each with its title and x label.
constexpr PanelGrid kPanel{.rows = 1, .columns = 1, .panel_width_px = 700, .panel_height_px = 260,
                           .left_px = 80, .right_px = 230, .bottom_px = 60, .top_px = 70, .gap_x_px = 0, .gap_y_px = 90};

struct StepValues {
  double sum = 0.0, min = 0.0, max = 0.0;
  std::size_t n = 0;
  void Add(double value) {
    if (!std::isfinite(value)) return;
    min = n == 0 ? value : std::min(min, value);
    max = n == 0 ? value : std::max(max, value);
    sum += value;
    ++n;
  }
};

// Every series' steps of `metric`, across its trials.
std::map<std::int64_t, StepValues> CurveOverSeeds(const Series& series, const std::string& metric) {
  std::map<std::int64_t, StepValues> steps;
  for (const std::vector<store::CurvePoint>& curve : series.curves) {
    for (const store::CurvePoint& point : curve)
      if (point.metric == metric) steps[point.step].Add(point.value);
  }
  return steps;
}

std::string AxisLabel(const std::string& metric) {
  return metric == runner::kBestSoFarMetric ? "objective evaluations per window" : "step";
}

std::string MetricTitle(const std::string& metric) {
  return metric == runner::kBestSoFarMetric ? "best-so-far improvement (%), mean over windows" : metric;
}

}  // namespace

FigureOrSkip ConvergenceFigure(const EqualizerRun& run, const StoredRun& stored, const ReportPlotOptions& /*options*/) {
  const std::string name = "convergence_" + run.equalizer;
  std::set<std::string> metrics;
  for (const Series& s : run.series)
    for (const std::vector<store::CurvePoint>& curve : s.curves)
      for (const store::CurvePoint& point : curve)
        if (!IsReturnDistributionMetric(point.metric)) metrics.insert(point.metric);
  if (metrics.empty())
    return {std::nullopt,
            {name, "no trial stored a curve (training curves of learning methods, or the best-so-far trace of search "
                   "trials run since it is recorded)"}};

  std::string data = "# Curves per metric and series over the series' ok trials (seeds).\n# step mean min max n\n";
  std::string panels;
  std::size_t block = 0, panel_count = 0, trials = 0;
  for (const Series& s : run.series) trials += s.curves.size();
  for (const std::string& metric : metrics) {
    std::string lines;
    for (std::size_t k = 0; k < run.series.size(); ++k) {
      const Series& s = run.series[k];
      const std::map<std::int64_t, StepValues> steps = CurveOverSeeds(s, metric);
      // A series without one finite value of the metric has no line (gnuplot refuses an empty plot).
      if (std::none_of(steps.begin(), steps.end(), [](const auto& step) { return step.second.n > 0; })) continue;
      if (block > 0) data += "\n\n";
      data += fmt::format("# block {}: metric {}, series {}: {}, {} trials\n", block, metric, k, s.label, s.curves.size());
      for (const auto& [step, values] : steps) {
        if (values.n == 0) {
          data += fmt::format("{} NaN NaN NaN 0\n", step);
          continue;
        }
        data += fmt::format("{} {} {} {} {}\n", step, NumberText(values.sum / values.n), NumberText(values.min),
                            NumberText(values.max), values.n);
      }
      if (!lines.empty()) lines += ", \\\n       ";
      lines += fmt::format("\"{0}.dat\" index {1} using 1:3:4 with filledcurves lc rgb \"{2}\" notitle, \\\n"
                           "       \"{0}.dat\" index {1} using 1:2 with lines lw 2 lc rgb \"{2}\" title {3}",
                           name, block, SeriesColour(k), GnuplotQuote(s.label));
      ++block;
    }
    if (lines.empty()) continue;
    ++panel_count;
    panels += fmt::format("  set title {}\n  set xlabel {}\n  set ylabel {}\n  plot {}\n", GnuplotQuote(MetricTitle(metric)),
                          GnuplotQuote(AxisLabel(metric)), GnuplotQuote(metric), lines);
  }
  if (panel_count == 0) return {std::nullopt, {name, "every stored curve value is NaN"}};
  PanelGrid grid = kPanel;
  grid.rows = static_cast<int>(panel_count);
  std::string body =
      grid.Start(fmt::format("Convergence, {} (mean over seeds, band: min to max)", EqualizerTitle(run.equalizer)));
  body += grid.KeyBesideThePanel() + "  set grid lc rgb \"#E6E6E6\"\n  set style fill transparent solid 0.2 noborder\n";
  body += panels;
  body += "  unset multiplot";

  Figure figure{.name = name,
                .title = fmt::format("Convergence, {}", EqualizerTitle(run.equalizer)),
                .caption = fmt::format(
                    "Every curve the {} ok trials stored, one panel per metric: the mean over each method's trials (seeds) "
                    "with a band from the smallest to the largest trial. '{}' is the best improvement a search had found "
                    "after each objective evaluation, averaged over the trial's windows; other metrics are the training "
                    "curves learning methods record while fitting.",
                    trials, runner::kBestSoFarMetric),
                .script = {},
                .data = {{name + ".dat", data}}};
  return WithScript(std::move(figure), stored, grid.width_px(), grid.height_px(), body);
}

}  // namespace eqbench::plots
