// The signal-integrity figures (issue 14; docs/reports.md "Signal-integrity figures"), drawn by
// gnuplot as the report figures are (report_plots.hpp: NAME.gp, NAME*.dat, NAME.png, NAME.svg and an
// index.md in the folder; a missing gnuplot leaves the scripts and data and says so):
//   channel_unit<N>  a unit's channel: the received pulse of one UI with its cursors every UI from
//                    the peak, and the insertion loss |S21| in dB against GHz, the link's Nyquist
//                    frequency marked (`eqbench data info --plots`, `eqbench eye-report`);
//   bathtub          an eye's vertical opening against sampling phase and its horizontal opening
//                    against decision level, raw and equalized, with the mask drawn and the
//                    columns and levels that violate it marked (`eqbench eye-report`).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "eqbench/datasets/channel_response.hpp"
#include "eqbench/datasets/dataset.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/plots/report_plots.hpp"

namespace eqbench::plots {

// The numbers behind a channel figure.
struct ChannelCurves {
  PulseResponse pulse;             // at the receiver, for one UI of the unit's trained swing
  std::vector<double> freq_hz;     // the insertion-loss curve's frequencies
  std::vector<double> s21_db;      // synthetic: the board + DIMM lines alone, matched (-LineLossDb);
                                   // Touchstone: the file's through (Sdd21 or S21) at its own points
  std::vector<double> path_db;     // synthetic only: |H_rx(f) / H_rx(0)|, driver to DRAM ball with
                                   // the terminations and the stub (empty for a file)
  double nyquist_hz = 0.0;         // 1 / (2 UI): 3.2 GHz at 6400 Mbps
  double s21_db_at_nyquist = 0.0;  // s21_db there (linear between a file's points)
};
// Simulates and samples the curves up to f_max_hz (or the file's last frequency). Throws what
// SimulatePulseResponse throws.
ChannelCurves MeasureChannel(const UnitChannel& channel, double swing_v, double ui_ps, double f_max_hz = 20e9);

// One unit's channel figure.
struct UnitChannelPlot {
  int unit = 0;
  std::string description;  // "nominal corner, synthetic channel", "DPO_4in_Meg7_THRU.s4p (Sdd21)"
  UnitChannel channel;
  double swing_v = 0.0;  // the unit's trained driver swing
  double ui_ps = 0.0;
};
// The channel of unit `unit` of a dataset: its synthetic model, or for a unit generated on a
// Touchstone file, that file (`touchstone`: the manifest keeps only its name). Throws InputError
// naming `--channel` when the unit needs the file and none or another one is given, or naming the
// unit when its record has no channel model (a capture).
UnitChannelPlot UnitChannelPlotOf(const Dataset& dataset, int unit,
                                  const std::optional<std::filesystem::path>& touchstone);

// One window of a bathtub figure.
struct BathtubCurve {
  std::string label;  // "raw", "dfe4 (grid best)"
  std::vector<float> window_v;
};
struct BathtubPlot {
  std::string title;  // what the windows are: "unit 1, window at sample 0"
  std::vector<BathtubCurve> curves;
  eye::EyeOptions options;
};

struct SiPlots {
  std::filesystem::path source;  // the dataset folder, named in every script's header
  std::string command;           // "eqbench data info --plots", likewise
  std::string heading;           // index.md's title
  std::vector<UnitChannelPlot> channels;
  std::vector<SkippedPlot> skipped;  // figures that cannot be drawn, and why (listed in index.md)
  std::optional<BathtubPlot> bathtub;
};
// Writes the figures into out_dir (created if needed) with its index.md. `options`: only gnuplot
// and gnuplot_timeout_s are read. Throws InputError for invalid options, an out_dir that cannot be
// written, or a bathtub window the eye refuses.
ReportPlots WriteSiPlots(const SiPlots& plots, const std::filesystem::path& out_dir,
                         const ReportPlotOptions& options = {});

}  // namespace eqbench::plots
