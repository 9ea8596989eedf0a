// The eye figure: one window, raw and equalized by each series with the parameters its first ok
// trial chose for that very window, each a folded-eye hit density (eye_plot.hpp's grid) with the
// mask (filled, under the traces) and the maximal window (dashed) over it, on one voltage range and
// one colour scale. Data: NAME_<k>.dat, panel k's density as a gnuplot nonuniform matrix (see
// DensityMatrix), and NAME_panels.dat, the numbers of every panel's eye (recomputed here) beside the
// stored ones.
#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/equalizers/window_equalizer.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/plots/eye_plot.hpp"
#include "report_figures.hpp"

namespace eqbench::plots {

namespace {

constexpr int kGridColumns = 250;  // 1.25 ps per cell over two UIs of 156.25 ps
constexpr int kGridRows = 160;
constexpr int kPanelWidthPx = 560;
constexpr int kPanelHeightPx = 440;
constexpr int kTitleHeightPx = 50;
constexpr int kMaxColumns = 3;

// Viridis at nine stops, as the cairo eye picture draws it.
constexpr const char* kPalette =
    "0 \"#440154\", 1 \"#472D7B\", 2 \"#3B528B\", 3 \"#2C728E\", 4 \"#21918C\", 5 \"#28AE80\", 6 \"#5EC962\", "
    "7 \"#ADDC30\", 8 \"#FDE725\"";

struct Panel {
  std::string title;
  std::vector<float> window_v;
  eye::EyeResult eye;
  std::optional<int> repetition;  // of the trial whose answer it is; none for the raw window
  std::optional<double> stored_area_mv_ps;
};

std::string Rect(const EyeRectangle& r) {
  return fmt::format("from {},{} to {},{}", NumberText(r.left_ps), NumberText(r.bottom_mv), NumberText(r.right_ps),
                     NumberText(r.top_mv));
}

// The grid as gnuplot's nonuniform matrix: a first line of the column count and the cells' times
// (ps), then per row its voltage (mV) and hit counts, NaN for none (drawn transparent: the mask
// under the traces shows). gnuplot maps it with no `using` expression, which is ten times faster.
std::string DensityMatrix(const EyeDensityGrid& grid) {
  const double dt = (grid.t_max_ps - grid.t_min_ps) / grid.columns, dv = (grid.v_max_mv - grid.v_min_mv) / grid.rows;
  std::string text = std::to_string(grid.columns);
  for (int column = 0; column < grid.columns; ++column) {
    text += ' ';
    text += NumberText(grid.t_min_ps + (column + 0.5) * dt);
  }
  text += '\n';
  for (int row = 0; row < grid.rows; ++row) {
    text += NumberText(grid.v_max_mv - (row + 0.5) * dv);
    for (int column = 0; column < grid.columns; ++column) {
      const std::uint32_t hits = grid.hits[static_cast<std::size_t>(row) * grid.columns + column];
      text += ' ';
      text += hits == 0 ? std::string("NaN") : std::to_string(hits);
    }
    text += '\n';
  }
  return text;
}

std::string PanelNumbers(const eye::EyeResult& eye) {
  if (eye.run_length == 0) return fmt::format("no eye, mask {}", eye.mask_pass ? "PASS" : "FAIL");
  return fmt::format("area {:.0f} mV.ps, height {:.1f} mV, width {:.1f} ps, mask {}", eye.window_area_mv_ps,
                     eye.eye_height_mv, eye.eye_width_ps, eye.mask_pass ? "PASS" : "FAIL");
}

}  // namespace

FigureOrSkip EyeFigure(const EqualizerRun& run, const StoredRun& stored, const Dataset& dataset,
                       const ReportPlotOptions& options) {
  const std::string name = "eye_" + run.equalizer;
  if (!run.eye_window) return {std::nullopt, {name, "no ok trial scored a window"}};
  const auto [unit, offset] = *run.eye_window;
  eye::EyeOptions eye_options;
  eye_options.dt_ps = dataset.manifest().dt_ps;
  eye_options.ui_ps = dataset.manifest().ui_ps;

  std::vector<Panel> panels;
  std::vector<std::string> absent;
  try {
    const std::span<const float> raw = dataset.Window(unit, static_cast<std::size_t>(offset), stored.window_length);
    equalizers::WindowEqualizer equalizer(raw, run.equalizer, eye_options);
    panels.push_back(
        {.title = "raw", .window_v = {raw.begin(), raw.end()}, .eye = {}, .repetition = {}, .stored_area_mv_ps = {}});
    for (const Series& s : run.series) {
      if (!s.eye) {
        absent.push_back(s.label);
        continue;
      }
      const std::span<const float> equalized = equalizer.Apply(s.eye->params);
      if (!panels.front().stored_area_mv_ps) panels.front().stored_area_mv_ps = s.eye->stored_raw_area_mv_ps;
      panels.push_back({.title = fmt::format("{} (seed {})", s.label, s.eye->repetition),
                        .window_v = {equalized.begin(), equalized.end()},
                        .eye = {},
                        .repetition = s.eye->repetition,
                        .stored_area_mv_ps = s.eye->stored_equalized_area_mv_ps});
    }
    for (Panel& panel : panels) panel.eye = eye::AnalyzeEye(panel.window_v, eye_options);
  } catch (const InputError& error) {
    return {std::nullopt, {name, error.what()}};
  } catch (const std::invalid_argument& error) {
    return {std::nullopt, {name, fmt::format("unit {} window at {}: {}", unit, offset, error.what())}};
  }
  if (panels.size() == 1) return {std::nullopt, {name, "no method's trial scored the chosen window"}};

  std::vector<std::span<const float>> windows;
  for (const Panel& panel : panels) windows.push_back(panel.window_v);
  const auto [v_min_mv, v_max_mv] = SharedVoltageRangeMv(windows);
  std::vector<EyeDensityGrid> grids;
  std::uint32_t max_hits = 1;
  for (const Panel& panel : panels) {
    grids.push_back(FoldedEyeDensity(panel.window_v, eye_options, panel.eye.center_ps, v_min_mv, v_max_mv, kGridColumns,
                                     kGridRows));
    max_hits = std::max(max_hits, grids.back().max_hits);
  }

  const EyeDensityGrid& g = grids.front();
  const double dt = (g.t_max_ps - g.t_min_ps) / g.columns, dv = (g.v_max_mv - g.v_min_mv) / g.rows;
  const int columns = std::min<int>(kMaxColumns, static_cast<int>(panels.size()));
  const int rows = static_cast<int>((panels.size() + columns - 1) / columns);
  std::string body =
      fmt::format("  set multiplot layout {},{} title {}\n", rows, columns,
                  GnuplotQuote(fmt::format("Eye of unit {}, window at sample {} ({} samples): raw and equalized, {}",
                                           unit, offset, stored.window_length, EqualizerTitle(run.equalizer))));
  body += fmt::format(
      "  set xrange [{}:{}]\n  set yrange [{}:{}]\n  set xlabel \"time from eye centre (ps)\"\n"
      "  set ylabel \"voltage (mV)\"\n  set palette defined ({})\n  set logscale cb\n  set cbrange [1:{}]\n"
      "  set cblabel \"hits per cell\"\n  set key top left opaque\n",
      NumberText(g.t_min_ps), NumberText(g.t_max_ps), NumberText(v_min_mv), NumberText(v_max_mv), kPalette, max_hits);
  std::string numbers =
      "# panel repetition area_mv_ps stored_area_mv_ps height_mv width_ps mask_pass mask_margin_mv label\n";
  std::vector<std::pair<std::string, std::string>> data;
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const Panel& panel = panels[k];
    const std::string file = fmt::format("{}_{}.dat", name, k);
    data.emplace_back(file, DensityMatrix(grids[k]));
    numbers += fmt::format(
        "{} {} {} {} {} {} {} {} {}\n", k, panel.repetition ? std::to_string(*panel.repetition) : "NaN",
        NumberText(panel.eye.window_area_mv_ps), panel.stored_area_mv_ps ? NumberText(*panel.stored_area_mv_ps) : "NaN",
        NumberText(panel.eye.eye_height_mv), NumberText(panel.eye.eye_width_ps), panel.eye.mask_pass ? 1 : 0,
        NumberText(panel.eye.mask_margin_mv), GnuplotQuote(panel.title));
    body += fmt::format("  unset object\n  set title {}\n", GnuplotQuote(panel.title + "\n" + PanelNumbers(panel.eye)));
    std::string legend;
    if (panel.eye.run_length > 0) {
      const std::string mask = Rect(MaskRectangle(panel.eye, eye_options));
      body += fmt::format("  set object 1 rect {} fc rgb \"#F4C2BC\" fs solid 1.0 noborder behind\n", mask);
      body += fmt::format("  set object 2 rect {} fs empty border lc rgb \"#B03A2E\" lw 1.5 front\n", mask);
      body += fmt::format("  set object 3 rect {} fs empty border lc rgb \"#E07B00\" lw 2 dt 2 front\n",
                          Rect(*MaximalWindowRectangle(panel.eye, eye_options)));
      legend =
          ", \\\n       NaN with lines lc rgb \"#E07B00\" lw 2 dt 2 title \"maximal window\", \\\n"
          "       NaN with boxes fs solid 1.0 fc rgb \"#F4C2BC\" title \"mask\"";
    }
    body += fmt::format("  plot \"{}\" nonuniform matrix with image notitle{}\n", file, legend);
  }
  body += "  unset multiplot";
  data.emplace_back(name + "_panels.dat", numbers);

  std::string caption = fmt::format(
      "Unit {}, the window at sample {} ({} samples; {}). Each panel: the window equalized with the parameters the "
      "method's first ok trial chose for it, equalized and analyzed again here (areas in {}_panels.dat beside the "
      "stored "
      "ones); hit density per {:.2g} ps x {:.2g} mV cell on a log scale shared by the panels, the maximal window "
      "dashed, the mask filled under the traces.",
      unit, offset, stored.window_length,
      options.eye_window ? "as asked"
                         : "of median raw area among the windows of " + run.series.front().label + "'s first ok trial",
      name, dt, dv);
  if (!absent.empty()) {
    caption += " Not shown (their trials did not score this window):";
    for (const std::string& label : absent) caption += " " + label;
    caption += ".";
  }
  Figure figure{.name = name,
                .title = fmt::format("Eye diagrams, {}", EqualizerTitle(run.equalizer)),
                .caption = caption,
                .script = {},
                .data = std::move(data)};
  return WithScript(std::move(figure), stored, kPanelWidthPx * columns, kTitleHeightPx + kPanelHeightPx * rows, body);
}

}  // namespace eqbench::plots
