// The report's figures, drawn by gnuplot from generated scripts, each as PNG (pngcairo) and SVG:
//   eye_<equalizer>           one window, raw and equalized by each method with the parameters it
//                             chose for that window (hit density, maximal window, mask);
//   distribution_<equalizer>  per-window improvements per method (histogram), the worst-alpha tail
//                             shaded, lines at the mean and at the CVaR;
//   convergence_<equalizer>   the stored curves (training curves of learning methods, and the
//                             best-so-far improvement against evaluations that every trial of the
//                             eye objective records), mean over seeds with a min-max band;
//   params_<equalizer>        the normalized parameters each method chose, per unit (mean +- SD);
//   fixed_budget_<table>, runtime_<table>  the anytime view of each table (anytime_figures.cpp).
// Every figure's script (NAME.gp) and data files (NAME*.dat) stay beside it, so that a reader can
// edit them and run `gnuplot NAME.gp` in that folder. Data files are byte-identical for the same
// store. docs/reports.md ("Plots") describes every figure.
//
// Contract with `eqbench report` (harness/cli/report_command.cpp): it calls WriteReportPlots once
// per run, with the run's store and out_dir = OUT/<experiment>-plots (any folder works). The call
// writes out_dir/index.md itself (every plot drawn, then what was skipped and why) and also returns
// that Markdown section in ReportPlots::markdown with its links relative to out_dir's PARENT, so
// that the report's index in the parent folder (OUT/index.md) can paste it as it is. A missing or failing gnuplot does
// not throw: the scripts and data are written, no PNG or SVG of that figure is left behind (not even a partial one),
// and the figure is listed in `skipped` with the reason (gnuplot's last stderr line).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "eqbench/report/report.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::plots {

struct ReportPlotOptions {
  // The gnuplot program: a name without '/' is looked up on PATH, anything else is used as given.
  std::filesystem::path gnuplot = "gnuplot";
  double gnuplot_timeout_s = 120.0;  // per figure; gnuplot is killed after that and the figure skipped
  // The dataset folder the eye figures cut their window from. Empty: the folder the store's
  // provenance names (key "dataset", written by `eqbench run`), checked against its stored checksum.
  std::filesystem::path dataset;
  // The eye figures' window, as (unit, offset); empty: the window whose raw area is the median of
  // the windows the first series' first ok trial scored (deterministic, neither best nor worst).
  std::optional<std::pair<int, std::int64_t>> eye_window;
  double tail_alpha = 0.1;  // the shaded tail of the distribution figure (the tables' Worst-10%)
  int histogram_bins = 30;  // bins of the distribution figure, over the range of all its methods

  // True when every field is usable; otherwise false with a one-line reason naming the field.
  bool IsValid(std::string* error) const;
};

// One figure written: its files, all inside out_dir.
struct PlotFile {
  std::string name;                         // file stem, e.g. "distribution_dfe4"
  std::string title;                        // one line, e.g. "Per-window improvement, DFE-4"
  std::string caption;                      // what is drawn, from how many trials, seeds and windows
  std::filesystem::path script;             // NAME.gp
  std::vector<std::filesystem::path> data;  // NAME*.dat, in the order the script reads them
  std::filesystem::path png;                // empty when the figure was skipped
  std::filesystem::path svg;                // empty when the figure was skipped
};

// A figure not drawn (or not even prepared), and why.
struct SkippedPlot {
  std::string name;    // the file stem it would have had ("eye_dfe4"), or a kind ("convergence")
  std::string reason;  // one line: "gnuplot not found on PATH", "no stored curve", gnuplot's error
};

struct ReportPlots {
  std::vector<PlotFile> plots;       // drawn and written (PNG and SVG exist)
  std::vector<SkippedPlot> skipped;  // skipped: scripts and data may exist, no PNG or SVG
  std::filesystem::path index;       // out_dir/index.md
  std::string markdown;              // the "Plots" section, links relative to out_dir's parent
};

// Writes every figure of the store's run into out_dir (created if needed) and out_dir/index.md.
// Only ok trials are drawn; equalizers and methods appear in the order of the stored experiment.
// Throws eqbench::InputError (one line, naming the file or option) for what a user must fix: invalid
// options, a store without a run, an out_dir that cannot be written, a `dataset` given in the options
// that cannot be loaded or differs from the stored checksum. A dataset found only through the
// provenance that is gone or differs skips the eye figures (the reason says so) instead.
// The anytime figures (fixed_budget_<table>, runtime_<table>) are drawn from `tables`, the report
// built from the same store (eqbench report has built it already); null: built here.
ReportPlots WriteReportPlots(const store::Store& store, const std::filesystem::path& out_dir,
                             const ReportPlotOptions& options = {}, const report::Report* tables = nullptr);

}  // namespace eqbench::plots
