// The bathtub figure (si_plots.hpp) and WriteSiPlots. Left panel: the vertical opening against
// sampling phase, each window's upper and lower trace edges relative to its eye-centre level, the
// mask and, per violating column, a bar from the traces to the mask edge. Right panel: the
// horizontal opening against decision level on the same voltage axis, the mask's levels and width,
// and the levels at which a mask column is closed. Data per window k: NAME_<k>_columns.dat,
// NAME_<k>_levels.dat, and where the mask is violated NAME_<k>_violations.dat and
// NAME_<k>_failing_levels.dat (gnuplot boxxyerror rows: x y xlow xhigh ylow yhigh).
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/plots/eye_margins.hpp"
#include "eqbench/plots/eye_plot.hpp"
#include "eqbench/plots/si_plots.hpp"
#include "report_figures.hpp"
#include "si_figures.hpp"

namespace eqbench::plots {

namespace {

constexpr const char* kMaskFill = "#F4C2BC";  // the eye picture's mask colours
constexpr const char* kMaskEdge = "#B03A2E";
constexpr const char* kViolation = "#E8000B";  // the eye picture's violation marks
constexpr std::array<const char*, 4> kWindowColours = {"#0072B2", "#D55E00", "#009E73", "#CC79A7"};

std::string Verdict(const EyeMargins& m, const eye::EyeOptions& options) {
  if (m.eye.run_length == 0) return "no eye, mask FAIL";
  if (m.eye.mask_pass)
    return fmt::format("mask PASS, margin {:.1f} mV over the {:g} mV half height",
                       m.eye.mask_margin_mv - 1e3 * options.mask_half_height_v, 1e3 * options.mask_half_height_v);
  return fmt::format(
      "mask FAIL: {} of {} mask columns reached, worst {:.1f} mV into the mask ({} traces at {:+.1f} ps)",
      m.violating_columns, m.eye.mask_columns, m.worst_shortfall_mv, m.worst_is_upper ? "upper" : "lower",
      m.worst_phase_ps);
}

std::string Box(double x, double y, double x_low, double x_high, double y_low, double y_high) {
  return fmt::format("{} {} {} {} {} {}\n", NumberText(x), NumberText(y), NumberText(x_low), NumberText(x_high),
                     NumberText(y_low), NumberText(y_high));
}

void RemoveStaleDataFiles(const std::filesystem::path& out_dir, const Figure& figure) {
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(out_dir, error)) {
    const std::string file = entry.path().filename().string();
    const bool ours = file.rfind(figure.name + "_", 0) == 0 && entry.path().extension() == ".dat";
    const bool written =
        std::any_of(figure.data.begin(), figure.data.end(), [&](const auto& d) { return d.first == file; });
    if (ours && !written) std::filesystem::remove(entry.path(), error);
  }
}

}  // namespace

FigureOrSkip BathtubFigure(const BathtubPlot& plot, const StoredRun& stored) {
  const std::string name = "bathtub";
  const eye::EyeOptions& options = plot.options;
  const double half_mv = 1e3 * options.mask_half_height_v, level_step_mv = 0.5;
  std::vector<EyeMargins> margins;
  for (const BathtubCurve& curve : plot.curves) {
    try {
      margins.push_back(MeasureEyeMargins(curve.window_v, options, level_step_mv));
    } catch (const std::invalid_argument& error) {
      throw InputError(fmt::format("bathtub window \"{}\"", curve.label), error.what());
    }
  }
  std::vector<std::pair<std::string, std::string>> data;
  std::string left_plots, right_plots, verdicts;
  double mask_left = 0.0, mask_right = 0.0, extent_mv = 1.5 * half_mv;
  for (std::size_t k = 0; k < margins.size(); ++k) {
    const EyeMargins& m = margins[k];
    const std::string label = plot.curves[k].label, colour = kWindowColours[k % kWindowColours.size()];
    verdicts += fmt::format("\n{}: {}", label, Verdict(m, options));
    if (m.eye.run_length == 0) continue;
    const EyeRectangle mask = MaskRectangle(m.eye, options);
    mask_left = mask.left_ps;  // in ps from the eye centre: the same for every window
    mask_right = mask.right_ps;
    const double w = options.ui_ps / m.eye.n_columns;
    std::string columns = "# phase_ps upper_minus_yc_mV lower_minus_yc_mV in_mask violates\n", violations;
    for (const ColumnOpening& c : m.columns) {
      columns += fmt::format("{} {} {} {} {}\n", NumberText(c.phase_ps), NumberText(c.upper_mv), NumberText(c.lower_mv),
                             c.in_mask ? 1 : 0, c.violates ? 1 : 0);
      extent_mv = std::max({extent_mv, c.upper_mv, -c.lower_mv});
      if (c.upper_shortfall_mv > 0.0)
        violations += Box(c.phase_ps, half_mv, c.phase_ps - w / 2, c.phase_ps + w / 2, c.upper_mv, half_mv);
      if (c.lower_shortfall_mv > 0.0)
        violations += Box(c.phase_ps, -half_mv, c.phase_ps - w / 2, c.phase_ps + w / 2, -half_mv, c.lower_mv);
    }
    std::string levels = "# level_minus_yc_mV centred_width_ps width_ps left_ps right_ps in_mask mask_open\n", failing;
    for (const LevelOpening& l : m.levels) {
      levels += fmt::format("{} {} {} {} {} {} {}\n", NumberText(l.level_mv), NumberText(l.centred_width_ps),
                            NumberText(l.width_ps), NumberText(l.left_ps), NumberText(l.right_ps), l.in_mask ? 1 : 0,
                            l.mask_open ? 1 : 0);
      if (l.violates())
        failing += Box(0.5 * options.mask_width_ps, l.level_mv, 0.0, options.mask_width_ps,
                       l.level_mv - level_step_mv / 2, l.level_mv + level_step_mv / 2);
    }
    const std::string stem = fmt::format("{}_{}", name, k);
    data.emplace_back(stem + "_columns.dat", columns);
    data.emplace_back(stem + "_levels.dat", levels);
    const std::string key = fmt::format("{} (eye centre {:.1f} mV)", label, m.eye.center_mv);
    left_plots += fmt::format(
        "{}\"{}_columns.dat\" using 1:2 with lines lw 2 lc rgb \"{}\" title {}, \\\n"
        "       \"\" using 1:3 with lines lw 2 lc rgb \"{}\" notitle",
        left_plots.empty() ? "" : ", \\\n       ", stem, colour, GnuplotQuote(key), colour);
    right_plots += fmt::format("{}\"{}_levels.dat\" using 2:1 with lines lw 2 lc rgb \"{}\" title {}",
                               right_plots.empty() ? "" : ", \\\n       ", stem, colour, GnuplotQuote(label));
    if (!violations.empty()) {
      data.emplace_back(stem + "_violations.dat", violations);
      left_plots += fmt::format(
          ", \\\n       \"{}_violations.dat\" using 1:2:3:4:5:6 with boxxyerror fs solid 0.85 noborder "
          "fc rgb \"{}\" title {}",
          stem, kViolation, GnuplotQuote(label + ": traces inside the mask"));
    }
    if (!failing.empty()) {
      data.emplace_back(stem + "_failing_levels.dat", failing);
      right_plots += fmt::format(
          ", \\\n       \"{}_failing_levels.dat\" using 1:2:3:4:5:6 with boxxyerror fs solid 0.85 "
          "noborder fc rgb \"{}\" title {}",
          stem, kViolation, GnuplotQuote(label + ": levels where a mask column is closed"));
    }
  }
  if (left_plots.empty()) return {std::nullopt, {name, "no window has an eye" + verdicts}};
  const double y_max = std::ceil(1.1 * extent_mv / 10.0) * 10.0;

  PanelGrid grid{.rows = 1,
                 .columns = 2,
                 .panel_width_px = 600,
                 .panel_height_px = 440,
                 .left_px = 90,
                 .right_px = 30,
                 .bottom_px = 80 + 20 * static_cast<int>(margins.size()),
                 .top_px = 90 + 16 * static_cast<int>(margins.size()),
                 .gap_x_px = 90,
                 .gap_y_px = 0};
  const auto mask_at = [&](double left, double right) {
    return fmt::format(
        "  set object 1 rect from {0},{2} to {1},{3} fc rgb \"{4}\" fs solid 1.0 noborder behind\n"
        "  set object 2 rect from {0},{2} to {1},{3} fs empty border lc rgb \"{5}\" lw 1.5 front\n",
        NumberText(left), NumberText(right), NumberText(-half_mv), NumberText(half_mv), kMaskFill, kMaskEdge);
  };
  std::string body = grid.Start(fmt::format("Bathtubs of {}{}", plot.title, verdicts));
  body += fmt::format(
      "  set grid lc rgb \"#DDDDDD\"\n"
      "  set yrange [{0}:{1}]\n"
      "  set ylabel \"voltage from the eye-centre level (mV)\"\n"
      "  set key at graph 0.5, graph -0.13 center top horizontal maxcols 2 box samplen 2 font \",9\"\n"
      "  set xzeroaxis lt 1 lc rgb \"#999999\"\n"
      "{2}"
      "  set title \"Vertical opening against sampling phase\\n(the gap between a window's upper and lower trace "
      "edges)\"\n"
      "  set xlabel \"sampling phase from the eye centre (ps)\"\n"
      "  set xrange [{3}:{4}]\n"
      "  plot {5}, \\\n"
      "       NaN with boxes fs solid 1.0 fc rgb \"{6}\" title \"mask\"\n",
      NumberText(-y_max), NumberText(y_max), mask_at(mask_left, mask_right), NumberText(-options.ui_ps / 2),
      NumberText(options.ui_ps / 2), left_plots, kMaskFill);
  body += fmt::format(
      "  unset object\n"
      "{0}"
      "  set title \"Horizontal opening against decision level\\n(the widest aperture centred on the eye centre that "
      "is open)\"\n"
      "  set xlabel \"centred horizontal eye opening (ps)\"\n"
      "  set xrange [0:{1}]\n"
      "  plot {2}, \\\n"
      "       NaN with boxes fs solid 1.0 fc rgb \"{3}\" title \"mask\"\n"
      "  unset multiplot",
      mask_at(0.0, options.mask_width_ps), NumberText(options.ui_ps), right_plots, kMaskFill);

  Figure figure{.name = name,
                .title = "Bathtubs: eye opening against sampling phase and decision level",
                .caption = fmt::format(
                    "{}. Left: per 1 ps column, the bottom of the upper traces (U_j) and the top of the lower traces "
                    "(L_j) relative to each window's eye-centre level y_c; the mask ({:g} ps x {:g} mV) is filled, and "
                    "where the traces reach into it the reach is a red bar: these columns make the mask fail, whatever "
                    "the eye height at the centre column. Right: at each decision level, the width of the run of "
                    "columns around the centre that are open there (docs/physics.md §4.2's eye width, at every level); "
                    "red: the mask's levels at which one of its columns is closed.",
                    plot.title, options.mask_width_ps, 2 * half_mv),
                .script = {},
                .data = std::move(data)};
  return WithScript(std::move(figure), stored, grid.width_px(), grid.height_px(), body);
}

ReportPlots WriteSiPlots(const SiPlots& plots, const std::filesystem::path& out_dir, const ReportPlotOptions& options) {
  std::string invalid;
  if (!options.IsValid(&invalid)) throw InputError("plots", invalid);
  const StoredRun stored{
      .experiment_name = plots.heading, .store_path = plots.source, .window_length = 0, .written_by = plots.command};
  FigureOrSkip bathtub;
  if (plots.bathtub) bathtub = BathtubFigure(*plots.bathtub, stored);  // before anything is written
  FigureWriter writer(out_dir, options);
  // A figure's data files of an earlier call that this one does not write (a window that failed the
  // mask then) would be left beside a script that no longer reads them.
  const auto add = [&](FigureOrSkip built) {
    if (built.figure) RemoveStaleDataFiles(out_dir, *built.figure);
    writer.Add(std::move(built));
  };
  for (const UnitChannelPlot& channel : plots.channels) add(ChannelFigure(channel, stored));
  for (const SkippedPlot& skipped : plots.skipped) writer.Skip(skipped);
  if (plots.bathtub) add(std::move(bathtub));
  return writer.Finish(plots.heading, fmt::format("`{}` on {}", plots.command, plots.source.string()));
}

}  // namespace eqbench::plots
