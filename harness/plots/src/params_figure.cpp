// The parameters figure: which normalized parameters each method chose, per unit -- one panel per
// parameter, the units along x, one point per series (mean over the unit's windows and the
// series' seeds) with a bar of +-1 SD, so that one sees at a glance whether methods agree.
// Data: NAME.dat, one block per series, one line per unit: unit x n mean_1 sd_1 ... mean_d sd_d
// (x: the unit shifted by the series' offset; sd is NaN for a single window).
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include "report_figures.hpp"

namespace eqbench::plots {

namespace {

// Two columns of panels, one per parameter; one key in the right margin, drawn with the last panel
// (gnuplot wraps a key into columns where it would reach below its panel's bottom).
constexpr PanelGrid kPanel{.rows = 1,
                           .columns = 2,
                           .panel_width_px = 420,
                           .panel_height_px = 200,
                           .left_px = 70,
                           .right_px = 230,
                           .bottom_px = 55,
                           .top_px = 60,
                           .gap_x_px = 80,
                           .gap_y_px = 100};
constexpr double kSeriesSpread = 0.7;  // of the unit spacing, shared by the series' offsets

// A parameter's title in words (docs/physics.md maps each to its physical range).
std::string ParamWords(const std::string& param) {
  if (param.size() == 2 && param[0] == 't' && std::isdigit(static_cast<unsigned char>(param[1])))
    return fmt::format("DFE tap {} ({})", param[1], param);
  if (param == "G_dc") return "CTLE DC gain (G_dc)";
  if (param == "f_z") return "CTLE zero frequency (f_z)";
  if (param == "f_p") return "CTLE pole frequency (f_p)";
  if (param == "G_p") return "CTLE peaking gain (G_p)";
  return param;
}

}  // namespace

FigureOrSkip ParamsFigure(const EqualizerRun& run, const StoredRun& stored, const ReportPlotOptions& /*options*/) {
  const std::string name = "params_" + run.equalizer;
  if (run.series.empty()) return {std::nullopt, {name, "no ok trial"}};
  const std::size_t d = run.param_names.size();
  const std::size_t series_count = run.series.size();
  int min_unit = std::numeric_limits<int>::max(), max_unit = std::numeric_limits<int>::min();
  std::string data =
      "# Normalized parameters chosen per unit: mean and sample SD over the unit's windows and seeds.\n"
      "# unit x n";
  for (const std::string& param : run.param_names) data += fmt::format(" mean_{0} sd_{0}", param);
  data += "\n";
  std::size_t windows = 0;
  for (std::size_t k = 0; k < series_count; ++k) {
    const Series& s = run.series[k];
    const double offset = series_count == 1 ? 0.0 : kSeriesSpread * (static_cast<double>(k) / (series_count - 1) - 0.5);
    if (k > 0) data += "\n\n";
    data += fmt::format("# series {}: {}\n", k, s.label);
    for (const auto& [unit, moments] : s.params_by_unit) {
      min_unit = std::min(min_unit, unit);
      max_unit = std::max(max_unit, unit);
      data += fmt::format("{} {} {}", unit, NumberText(unit + offset), moments.front().n);
      for (const RunningMoments& m : moments)
        data += fmt::format(" {} {}", NumberText(m.mean), NumberText(m.SampleStd()));
      data += "\n";
    }
    windows += s.windows;
  }
  if (windows == 0) return {std::nullopt, {name, "the ok trials scored no window"}};

  PanelGrid grid = kPanel;
  grid.rows = static_cast<int>((d + grid.columns - 1) / grid.columns);
  grid.FitKey(series_count);
  std::string body = grid.Start(
      fmt::format("Parameters chosen per unit, {} (mean +- SD over windows and seeds)", EqualizerTitle(run.equalizer)));
  body += fmt::format(
      "  set xrange [{}:{}]\n  set xtics 1\n  set yrange [0:1]\n  set xlabel \"DRAM unit\"\n"
      "  set ylabel \"normalized value (0 to 1)\"\n  set grid ytics lc rgb \"#E6E6E6\"\n{}",
      min_unit - 0.5, max_unit + 0.5, grid.KeyBesideTheFigure());
  for (std::size_t p = 0; p < d; ++p) {
    const std::size_t mean_column = 4 + 2 * p;
    body += fmt::format("  set title {}\n  plot ", GnuplotQuote(ParamWords(run.param_names[p])));
    for (std::size_t k = 0; k < series_count; ++k) {
      if (k > 0) body += ", \\\n       ";
      body += fmt::format(
          "\"{}.dat\" index {} using 2:{}:(valid({}) ? column({}) : 0) with yerrorbars ps 0.9 "
          "{} {}",
          name, k, mean_column, mean_column + 1, mean_column + 1, StyleOf(k).Line(),
          p + 1 == d ? "title " + GnuplotQuote(run.series[k].label) : std::string("notitle"));
    }
    body += "\n";
  }
  body += "  unset multiplot";

  Figure figure{
      .name = name,
      .title = fmt::format("Parameters chosen per unit, {}", EqualizerTitle(run.equalizer)),
      .caption = fmt::format(
          "Each panel one normalized parameter in [0, 1] (docs/physics.md maps it to its physical range); per "
          "unit and method, the mean over the unit's scored windows and the method's ok trials with a bar of "
          "+-1 sample SD ({} windows in all). Methods that agree sit at the same height.",
          windows),
      .script = {},
      .data = {{name + ".dat", data}}};
  return WithScript(std::move(figure), stored, grid.width_px(), grid.height_px(), body);
}

}  // namespace eqbench::plots
