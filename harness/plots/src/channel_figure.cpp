// The channel figure of a unit (si_plots.hpp): the received pulse with its cursors, and the
// insertion loss against frequency with the link's Nyquist frequency marked. Data: NAME_pulse.dat
// (time ns, mV), NAME_cursors.dat (k, time ns, mV, label), NAME_loss.dat (GHz, dB[, dB]).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/plots/si_plots.hpp"
#include "report_figures.hpp"
#include "si_figures.hpp"

namespace eqbench::plots {

namespace {

constexpr double kFrequencyStepHz = 10e6;  // the synthetic curves' step, as the shared files'
constexpr int kPreCursors = 2;             // cursors drawn before the main one
constexpr int kPostCursors = 12;           // and after it: the DFE's four and the reflections' tail
constexpr int kLabelledPostCursors = 4;    // the ones a DFE-4 can cancel
constexpr double kPulseStepPs = 2.0;       // the drawn curve's sampling (the simulation's is 1 ps)

// dB of the through at f, linear between the file's points (the ends held).
double InterpolatedDb(const std::vector<double>& freq_hz, const std::vector<double>& db, double f_hz) {
  const auto above = std::lower_bound(freq_hz.begin(), freq_hz.end(), f_hz);
  if (above == freq_hz.begin()) return db.front();
  if (above == freq_hz.end()) return db.back();
  const auto i = static_cast<std::size_t>(above - freq_hz.begin());
  const double fraction = (f_hz - freq_hz[i - 1]) / (freq_hz[i] - freq_hz[i - 1]);
  return db[i - 1] + fraction * (db[i] - db[i - 1]);
}

std::string CursorLabel(int k) { return fmt::format("h{}", k); }

}  // namespace

ChannelCurves MeasureChannel(const UnitChannel& channel, double swing_v, double ui_ps, double f_max_hz) {
  ChannelCurves curves{.pulse = SimulatePulseResponse(channel, swing_v, ui_ps)};
  curves.nyquist_hz = 1e12 / (2.0 * ui_ps);
  if (channel.is_touchstone()) {
    const std::vector<double>& freq = channel.touchstone()->freq_hz;
    std::vector<double> all_db;
    for (std::size_t k = 0; k < freq.size(); ++k) {
      all_db.push_back(20.0 * std::log10(std::abs(channel.through()[k])));
      if (freq[k] <= f_max_hz) {
        curves.freq_hz.push_back(freq[k]);
        curves.s21_db.push_back(all_db.back());
      }
    }
    curves.s21_db_at_nyquist = InterpolatedDb(freq, all_db, curves.nyquist_hz);
    return curves;
  }
  const ChannelParams& p = channel.params();
  const double dc = std::abs(EvaluateChannel(p, 0.0).receiver);
  for (double f = 0.0; f <= f_max_hz * (1.0 + 1e-12); f += kFrequencyStepHz) {
    curves.freq_hz.push_back(f);
    curves.s21_db.push_back(-p.LineLossDb(f));
    curves.path_db.push_back(20.0 * std::log10(std::abs(EvaluateChannel(p, f).receiver) / dc));
  }
  curves.s21_db_at_nyquist = -p.LineLossDb(curves.nyquist_hz);
  return curves;
}

UnitChannelPlot UnitChannelPlotOf(const Dataset& dataset, int unit,
                                  const std::optional<std::filesystem::path>& touchstone) {
  const UnitInfo& info = dataset.unit_info(unit);
  const double ui_ps = dataset.manifest().ui_ps;
  if (!info.params || !info.tx_swing_v)
    throw InputError(fmt::format("unit {}", unit),
                     fmt::format("its record comes from '{}', not from a channel eqbench "
                                 "models: no channel to draw",
                                 info.capture_file.empty() ? info.channel_source : info.capture_file));
  if (info.channel_source == "synthetic") {
    return {unit, fmt::format("{} corner, synthetic channel", info.corner), UnitChannel(*info.params), *info.tx_swing_v,
            ui_ps};
  }
  const std::string& file = info.channel_source;  // the Touchstone file's name
  if (!touchstone)
    throw InputError("--channel",
                     fmt::format("unit {} was generated on the Touchstone file {} (the manifest keeps only "
                                 "its name): give its path to draw the channel",
                                 unit, file));
  if (touchstone->filename().string() != file)
    throw InputError("--channel",
                     fmt::format("{} is not {}, the file unit {} was generated on", touchstone->string(), file, unit));
  if (!info.channel.sha256.empty() && Sha256OfFile(*touchstone) != info.channel.sha256)
    throw InputError("--channel",
                     fmt::format("{} is not the file unit {} was generated on (its SHA-256 differs from the "
                                 "manifest's)",
                                 touchstone->string(), unit));
  // The through the unit was generated with (manifests before format 2 used auto).
  const std::optional<ThroughPath> through =
      info.channel.through.empty() ? std::nullopt : ParseThroughChoice(info.channel.through, "through");
  UnitChannel channel(*info.params, *touchstone, through);
  const char* name = ChooseThroughPath(*channel.touchstone(), through) == ThroughPath::kDifferential ? "Sdd21" : "S21";
  return {unit, fmt::format("{} ({}), matched 50-ohm ends", file, name), std::move(channel), *info.tx_swing_v, ui_ps};
}

FigureOrSkip ChannelFigure(const UnitChannelPlot& plot, const StoredRun& stored) {
  const std::string name = fmt::format("channel_unit{}", plot.unit);
  ChannelCurves curves;
  try {
    curves = MeasureChannel(plot.channel, plot.swing_v, plot.ui_ps);
  } catch (const std::exception& error) {
    return {std::nullopt, {name, error.what()}};
  }
  const PulseResponse& pulse = curves.pulse;
  const double ui = plot.ui_ps;
  const double start_ps = std::max(0.0, pulse.peak_ps - (kPreCursors + 1) * ui);
  const double end_ps = pulse.peak_ps + (kPostCursors + 1) * ui;

  std::string pulse_dat = "# time_ns received_mV\n";
  for (double t = start_ps; t <= end_ps; t += kPulseStepPs)
    pulse_dat += fmt::format("{} {}\n", NumberText(1e-3 * t), NumberText(1e3 * pulse.At(t)));
  std::string cursors_dat = "# k time_ns received_mV label\n";
  std::string cursor_list;
  for (int k = -kPreCursors; k <= kPostCursors; ++k) {
    const double t = pulse.peak_ps + k * ui;
    if (t < 0.0) continue;
    const double mv = 1e3 * pulse.Cursor(k);
    const bool labelled = k >= -1 && k <= kLabelledPostCursors;
    cursors_dat += fmt::format("{} {} {} {}\n", k, NumberText(1e-3 * t), NumberText(mv),
                               GnuplotQuote(labelled ? fmt::format("{} {:.0f}", CursorLabel(k), mv) : ""));
    if (k >= 1 && k <= kLabelledPostCursors)
      cursor_list += fmt::format("{}{} = {:+.1f} mV", cursor_list.empty() ? "" : ", ", CursorLabel(k), mv);
  }
  const bool synthetic = !curves.path_db.empty();
  std::string loss_dat =
      synthetic ? "# frequency_GHz lines_S21_dB write_path_relative_to_DC_dB\n" : "# frequency_GHz through_dB\n";
  for (std::size_t k = 0; k < curves.freq_hz.size(); ++k) {
    loss_dat += NumberText(1e-9 * curves.freq_hz[k]) + " " + NumberText(curves.s21_db[k]);
    if (synthetic) loss_dat += " " + NumberText(curves.path_db[k]);
    loss_dat += "\n";
  }

  PanelGrid grid{.rows = 1,
                 .columns = 2,
                 .panel_width_px = 560,
                 .panel_height_px = 400,
                 .left_px = 80,
                 .right_px = 30,
                 .bottom_px = 120,
                 .top_px = 90,
                 .gap_x_px = 90,
                 .gap_y_px = 0};
  double lowest_db = 0.0;
  for (const double db : curves.s21_db) lowest_db = std::min(lowest_db, db);
  for (const double db : curves.path_db) lowest_db = std::min(lowest_db, db);
  const double floor_db = std::floor(lowest_db / 5.0 - 0.2) * 5.0;
  const std::string key_below = "  set key at graph 0.5, graph -0.15 center top vertical box samplen 2\n";
  const double nyquist_ghz = 1e-9 * curves.nyquist_hz;
  const std::string s21_title =
      synthetic ? "|S21| of the board + DIMM lines (matched)"
                : fmt::format("|{}| of the file", plot.channel.touchstone()->ports == 4 ? "Sdd21" : "S21");
  std::string body = grid.Start(fmt::format("Unit {} channel: {}", plot.unit, plot.description));
  body += fmt::format(
      "  set grid lc rgb \"#DDDDDD\"\n"
      "  set title {}\n"
      "  set xlabel \"time from the start of the transmitted pulse (ns)\"\n"
      "  set ylabel \"received voltage above the resting level (mV)\"\n"
      "  set xrange [{}:{}]\n"
      "  set xzeroaxis lt 1 lc rgb \"#999999\"\n"
      "  set offsets 0, 0, graph 0.1, 0\n"  // room above the peak for its label
      "{}"
      "  plot \"{}_pulse.dat\" using 1:2 with lines lw 2 lc rgb \"#0072B2\" title \"pulse response\", \\\n"
      "       \"{}_cursors.dat\" using 2:3 with impulses lw 1.5 lc rgb \"#D55E00\" title \"cursors (mV), every UI from "
      "the peak h0\", \\\n"
      "       \"\" using 2:3 with points pt 7 ps 0.7 lc rgb \"#D55E00\" notitle, \\\n"
      "       \"\" using 2:3:4 with labels offset 0,char 1 font \",9\" tc rgb \"#333333\" notitle\n",
      GnuplotQuote(fmt::format("Received pulse: one {:g} ps UI of {:.0f} mV drive, {:.0f} ps edges\n"
                               "peak h0 = {:.1f} mV at {:.3f} ns; {}",
                               ui, 1e3 * plot.swing_v, plot.channel.params().edge_ps, 1e3 * pulse.peak_v,
                               1e-3 * pulse.peak_ps, cursor_list)),
      NumberText(1e-3 * start_ps), NumberText(1e-3 * end_ps), key_below, name, name);
  body += fmt::format(
      "  unset xzeroaxis\n"
      "  set offsets 0, 0, 0, 0\n"
      "  set title {}\n"
      "  set xlabel \"frequency (GHz)\"\n"
      "  set ylabel \"|S21| (dB)\"\n"
      "  set xrange [0:{}]\n"
      "  set yrange [{}:1]\n"
      "  set arrow 1 from {},graph 0 to {},graph 1 nohead dt 2 lw 1.5 lc rgb \"#666666\"\n"
      "  set label 1 {} at {},graph 0.96 left offset char 0.5,0 tc rgb \"#333333\"\n"
      "  plot \"{}_loss.dat\" using 1:2 with lines lw 2 lc rgb \"#0072B2\" title {}",
      GnuplotQuote(fmt::format("Insertion loss against frequency\n{:.2f} dB at the Nyquist frequency {:g} GHz",
                               curves.s21_db_at_nyquist, nyquist_ghz)),
      NumberText(1e-9 * curves.freq_hz.back()), NumberText(floor_db), NumberText(nyquist_ghz), NumberText(nyquist_ghz),
      GnuplotQuote(fmt::format("Nyquist {:g} GHz", nyquist_ghz)), NumberText(nyquist_ghz), name,
      GnuplotQuote(s21_title));
  if (synthetic)
    body += fmt::format(", \\\n       \"\" using 1:3 with lines lw 2 lc rgb \"#D55E00\" title {}",
                        GnuplotQuote("write path, driver to DRAM ball, relative to DC (terminations, stub)"));
  body += fmt::format(
      ", \\\n       \"+\" using ({}):({}) every ::0::0 with points pt 7 ps 1.5 lc rgb \"#000000\" notitle\n",
      NumberText(nyquist_ghz), NumberText(curves.s21_db_at_nyquist));
  body += "  unset multiplot";

  Figure figure{
      .name = name,
      .title = fmt::format("Unit {} channel: pulse response and insertion loss", plot.unit),
      .caption = fmt::format(
          "Unit {} ({}). Left: the receiver's response to one UI of the unit's trained drive swing ({:.0f} mV) "
          "with its raised-cosine edges, simulated on a 1 ps grid; the cursors are the response every UI "
          "from its peak (h0), h1..h4 the inter-symbol interference a DFE-4 can cancel (a tap of w_i mV "
          "cancels h_i = 2 w_i). Right: {}; {:.2f} dB at {:g} GHz.",
          plot.unit, plot.description, 1e3 * plot.swing_v,
          synthetic ? "the lines' insertion loss (LineLossDb, the loss `data info` prints) and the whole "
                      "write path's transfer relative to DC, where the stub's notch shows"
                    : "the file's through response at its own frequencies",
          curves.s21_db_at_nyquist, nyquist_ghz),
      .script = {},
      .data = {{name + "_pulse.dat", pulse_dat}, {name + "_cursors.dat", cursors_dat}, {name + "_loss.dat", loss_dat}}};
  return WithScript(std::move(figure), stored, grid.width_px(), grid.height_px(), body);
}

}  // namespace eqbench::plots
