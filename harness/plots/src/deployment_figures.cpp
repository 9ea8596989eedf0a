// Data: deployment_<eq>.dat (one block per class: sigma_unc cvar05 cvar10 worst method_index),
// deployment_<eq>_classes.dat (method_index class_index count share label), risk_return_<eq>.dat
// (series n mean_pct worst_pct std_pct label; one block per series).
#include "deployment_figures.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "eqbench/stats/descriptive.hpp"

namespace eqbench::plots {

namespace {

constexpr PanelGrid kDeploymentPanels{.rows = 1,
                                      .columns = 2,
                                      .panel_width_px = 520,
                                      .panel_height_px = 380,
                                      .left_px = 80,
                                      .right_px = 230,
                                      .bottom_px = 70,
                                      .top_px = 60,
                                      .gap_x_px = 90,
                                      .gap_y_px = 0};
constexpr PanelGrid kRiskReturnPanel{.rows = 1,
                                     .columns = 1,
                                     .panel_width_px = 560,
                                     .panel_height_px = 420,
                                     .left_px = 80,
                                     .right_px = 300,
                                     .bottom_px = 70,
                                     .top_px = 60,
                                     .gap_x_px = 0,
                                     .gap_y_px = 0};
// Green, amber, red: the paper's colours of the three classes.
constexpr const char* kClassColours[report::kDeploymentClasses] = {"#2E8B57", "#E0A100", "#B03A2E"};

}  // namespace

FigureOrSkip DeploymentFigure(const report::DeploymentTable& table, const StoredRun& stored) {
  // A second objective's table gets its own file ("latent:ib" -> "_latent-ib").
  std::string suffix;
  if (table.title.find("(objective") != std::string::npos) {
    suffix = "_" + table.objective;
    std::replace(suffix.begin(), suffix.end(), ':', '-');
  }
  const std::string name = "deployment_" + table.equalizer + suffix;
  if (table.rows.empty())
    return {std::nullopt, {name, "no stored deployment row (no ok trial with [evaluators.deployment])"}};
  const report::DeploymentThresholds& t = table.thresholds;
  std::string points = "# sigma_unc cvar05_pct cvar10_pct worst_pct method_index; one block per class\n";
  std::size_t drawn = 0, without_cvar = 0, total = 0;
  double sigma_max = t.moderate_sigma;
  for (std::size_t c = 0; c < report::kDeploymentClasses; ++c) {
    points += fmt::format("{}# class {}: {}\n", c > 0 ? "\n\n" : "", c,
                          report::ToString(static_cast<report::DeploymentClass>(c)));
    for (std::size_t m = 0; m < table.rows.size(); ++m)
      for (const report::DeploymentPoint& p : table.rows[m].points) {
        if (static_cast<std::size_t>(p.cls) != c) continue;
        ++total;
        sigma_max = std::max(sigma_max, p.sigma_unc);
        if (!p.cvar05) {
          ++without_cvar;
          continue;
        }
        ++drawn;
        points += fmt::format("{} {} {} {} {}\n", NumberText(p.sigma_unc), NumberText(*p.cvar05),
                              NumberText(p.cvar10.value_or(*p.cvar05)), NumberText(p.worst.value_or(*p.cvar05)), m);
      }
    points += "NaN NaN NaN NaN -1\n";  // an empty class still has a block (its key entry)
  }
  std::string classes = "# method_index class_index count share label\n";
  for (std::size_t m = 0; m < table.rows.size(); ++m) {
    const report::DeploymentRow& row = table.rows[m];
    for (std::size_t c = 0; c < report::kDeploymentClasses; ++c)
      classes += fmt::format("{} {} {} {} {}\n", m, c, row.counts[c],
                             NumberText(static_cast<double>(row.counts[c]) / static_cast<double>(row.points.size())),
                             GnuplotQuote(row.label));
  }

  PanelGrid grid = kDeploymentPanels;
  std::string body = grid.Start(fmt::format("Deployment classification, {}", EqualizerTitle(table.equalizer)));
  body += grid.KeyBesideTheFigure();
  // (a) the scatter with the class regions: High below high_sigma and above the threshold,
  // Moderate between the two sigma cut-offs (its criterion is CVaR_0.1, drawn here at CVaR_0.05).
  body += fmt::format(
      "  set title \"(a) configurations: latent uncertainty against tail improvement\"\n"
      "  set xlabel \"latent uncertainty sigma_unc (norm of the encoder's standard deviations)\"\n"
      "  set ylabel \"lower-tail CVaR at 0.05 of the re-drawn windows (%)\"\n  set xrange [0:{0}]\n  set grid lc rgb "
      "\"#E6E6E6\"\n"
      "  set object 1 rect from first 0, first {1} to first {2}, graph 1 fc rgb \"{4}\" fs transparent solid 0.12 "
      "noborder behind\n"
      "  set object 2 rect from first {2}, first {1} to first {3}, graph 1 fc rgb \"{5}\" fs transparent solid 0.12 "
      "noborder behind\n"
      "  set arrow 1 from graph 0, first {1} to graph 1, first {1} nohead lc rgb \"#444444\" dt 2\n"
      "  set arrow 2 from first {2}, graph 0 to first {2}, graph 1 nohead lc rgb \"#444444\" dt 2\n"
      "  set arrow 3 from first {3}, graph 0 to first {3}, graph 1 nohead lc rgb \"#444444\" dt 2\n",
      NumberText(1.05 * sigma_max), NumberText(t.threshold_pct), NumberText(t.high_sigma), NumberText(t.moderate_sigma),
      kClassColours[0], kClassColours[1]);
  body += "  plot ";
  for (std::size_t c = 0; c < report::kDeploymentClasses; ++c)
    body += fmt::format("{}\"{}.dat\" index {} using 1:2 with points pt 7 ps 0.7 lc rgb \"{}\" title {}",
                        c > 0 ? ", \\\n       " : "", name, c, kClassColours[c],
                        GnuplotQuote(std::string(report::ToString(static_cast<report::DeploymentClass>(c)))));
  body += "\n  unset object\n  unset arrow\n";
  // (b) the share of each class per method: clustered bars.
  body += fmt::format(
      "  set title \"(b) share of each class per method\"\n  set xlabel \"\"\n  set ylabel \"configurations (%)\"\n"
      "  set xrange [-0.6:{}]\n  set yrange [0:105]\n  set style fill solid 0.8 noborder\n  set boxwidth 0.25\n",
      NumberText(table.rows.size() - 0.4));
  body += "  set xtics (";
  for (std::size_t m = 0; m < table.rows.size(); ++m)
    body += fmt::format("{}{} {}", m > 0 ? ", " : "", GnuplotQuote(table.rows[m].label), m);
  body += ")\n  plot ";
  for (std::size_t c = 0; c < report::kDeploymentClasses; ++c)
    body += fmt::format(
        "{}\"{}_classes.dat\" using ($2 == {} ? $1 + ({} - 1) * 0.27 : NaN):(100 * $4) with boxes lc rgb "
        "\"{}\" notitle",
        c > 0 ? ", \\\n       " : "", name, c, c, kClassColours[c]);
  body += "\n  unset multiplot";

  Figure figure{
      .name = name,
      .title = fmt::format("Deployment classification, {}", EqualizerTitle(table.equalizer)),
      .caption = fmt::format(
          "(a) Every test configuration (a test window and the parameters its method chose), {} drawn, at its "
          "sigma_unc "
          "and the CVaR_0.05 of the true-eye improvements on {} re-drawn windows, coloured by class; dashed: the "
          "threshold {} % and the sigma cut-offs {} and {}; green region: High Reliability, amber: the sigma band of "
          "Moderate Confidence (whose criterion is CVaR_0.1). {} configurations had no scored re-draw and are not "
          "drawn. "
          "(b) The share of each class per method ({} configurations in all).",
          drawn, table.draws, NumberText(t.threshold_pct), NumberText(t.high_sigma), NumberText(t.moderate_sigma),
          without_cvar, total),
      .script = {},
      .data = {{name + ".dat", points}, {name + "_classes.dat", classes}}};
  return WithScript(std::move(figure), stored, grid.width_px(), grid.height_px(), body);
}

FigureOrSkip RiskReturnFigure(const EqualizerRun& run, const StoredRun& stored, const ReportPlotOptions& options) {
  const std::string name = "risk_return_" + run.equalizer;
  std::string data =
      "# series n mean_pct worst_pct std_pct label  (worst: lower-tail CVaR at alpha); one block per series\n";
  std::string plot;
  std::size_t drawn = 0;
  for (std::size_t k = 0; k < run.series.size(); ++k) {
    const Series& s = run.series[k];
    if (s.improvements.size() < 2) continue;
    data += fmt::format("{}{} {} {} {} {} {}\n", drawn > 0 ? "\n\n" : "", k, s.improvements.size(),
                        NumberText(stats::Mean(s.improvements)),
                        NumberText(stats::LowerTailCvar(s.improvements, options.tail_alpha)),
                        NumberText(stats::SampleStd(s.improvements)), GnuplotQuote(s.label));
    // One marker per row, named in the key: labels beside the points overlap where rows are close.
    plot += fmt::format("{}\"{}.dat\" index {} using 4:3 with points {} ps 1.8 lw 1.5 title {}",
                        drawn > 0 ? ", \\\n       " : "", name, drawn, StyleOf(k).Line(), GnuplotQuote(s.label));
    ++drawn;
  }
  if (drawn == 0) return {std::nullopt, {name, "no method row with two or more scored windows"}};
  const std::string alpha_pct = NumberText(100.0 * options.tail_alpha);
  PanelGrid grid = kRiskReturnPanel;
  grid.FitKey(drawn);
  std::string body = grid.Start(fmt::format("Risk-return trade-off, {}", EqualizerTitle(run.equalizer)));
  body += fmt::format(
      "{}  set xlabel \"Worst-{} %: lower-tail CVaR of the per-window improvement (%)\"\n"
      "  set ylabel \"mean window-area improvement (%)\"\n  set grid lc rgb \"#E6E6E6\"\n"
      "  set offsets graph 0.08, graph 0.08, graph 0.08, graph 0.08\n  plot {}\n  unset multiplot",
      grid.KeyBesideTheFigure(), alpha_pct, plot);
  Figure figure{
      .name = name,
      .title = fmt::format("Risk-return trade-off, {}", EqualizerTitle(run.equalizer)),
      .caption = fmt::format("One marker per method row (named in the key): the mean window-area improvement of "
                             "its scored windows against their Worst-{} % (lower-tail CVaR at alpha = {}), the "
                             "tables' columns; up and right is better. {} rows.",
                             alpha_pct, NumberText(options.tail_alpha), drawn),
      .script = {},
      .data = {{name + ".dat", data}}};
  return WithScript(std::move(figure), stored, grid.width_px(), grid.height_px(), body);
}

}  // namespace eqbench::plots
