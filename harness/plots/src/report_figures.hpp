// Inside the report figures (report_plots.hpp): the stored run as the figures read it, one figure
// as generated text (a gnuplot script and its data files), and one builder per kind of figure.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "eqbench/datasets/dataset.hpp"
#include "eqbench/experiments/experiment.hpp"
#include "eqbench/plots/report_plots.hpp"
#include "eqbench/report/report.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::plots {

// Mean and spread of a stream of values (Welford's update: no sample kept, the order is fixed).
struct RunningMoments {
  std::size_t n = 0;
  double mean = 0.0;
  double m2 = 0.0;  // sum of squared deviations from the mean
  void Add(double x);
  double SampleStd() const;  // NaN for n < 2
};

// The answer a series gave for the eye figures' window, from the first ok trial that scored it.
struct EyeAnswer {
  int repetition = 0;
  std::vector<double> params;
  double stored_raw_area_mv_ps = 0.0;
  double stored_equalized_area_mv_ps = 0.0;
};

// The ok trials of one series, a table row as it ran (the method label, plus the objective and the
// split when the experiment has more than one of them), reduced to what the figures draw: a full
// run holds millions of windows, so trials are read one at a time and folded into this.
struct Series {
  std::string label;
  std::vector<int> repetitions;      // of the ok trials, ascending
  std::size_t not_ok = 0;            // failed or incomplete trials, not drawn
  std::size_t windows = 0;           // windows scored by the ok trials
  std::vector<double> improvements;  // every window's improvement (%), trials by (repetition, run_id),
                                     // windows by (unit, offset)
  std::size_t no_improvement = 0;    // windows whose raw area is below the floor: no percentage
  std::map<int, std::vector<RunningMoments>> params_by_unit;  // unit -> one per parameter
  std::vector<std::vector<store::CurvePoint>> curves;         // of each ok trial, by (metric, step)
  std::optional<EyeAnswer> eye;
};

// Everything one equalizer's figures draw.
struct EqualizerRun {
  std::string equalizer;  // "dfe4", "ctle-dfe4"
  std::vector<std::string> param_names;
  std::vector<Series> series;                              // in the experiment's row order; only series with ok trials
  std::optional<std::pair<int, std::int64_t>> eye_window;  // (unit, offset) the eye figure shows
};

struct StoredRun {
  std::string experiment_name;
  std::filesystem::path store_path;           // what the figures were drawn from (a store, or another file)
  std::size_t window_length = 0;              // samples per evaluation window
  std::string written_by = "eqbench report";  // the command, named in every script's header
};

// One figure before it is drawn: a gnuplot script that reads `data` (files of the same folder) and
// writes `output_stem`.png and `output_stem`.svg, output_stem defaulting to `name`.
struct Figure {
  std::string name;
  std::string title;
  std::string caption;
  std::string script;
  std::vector<std::pair<std::string, std::string>> data;  // file name, contents
};

// A figure, or why the run has nothing to draw for it.
struct FigureOrSkip {
  std::optional<Figure> figure;
  SkippedPlot skipped;
};

// Reads the trials of one equalizer (only ok trials are folded in), in the order of `experiment`:
// one equalizer at a time, so that only its series' improvements are held.
EqualizerRun ReadEqualizerRun(const store::Store& store, const experiments::Experiment& experiment,
                              const std::string& equalizer, const ReportPlotOptions& options);

FigureOrSkip EyeFigure(const EqualizerRun& run, const StoredRun& stored, const Dataset& dataset,
                       const ReportPlotOptions& options);
FigureOrSkip DistributionFigure(const EqualizerRun& run, const StoredRun& stored, const ReportPlotOptions& options);
FigureOrSkip ConvergenceFigure(const EqualizerRun& run, const StoredRun& stored, const ReportPlotOptions& options);
FigureOrSkip ParamsFigure(const EqualizerRun& run, const StoredRun& stored, const ReportPlotOptions& options);
// The anytime figures of one report table (anytime_figures.cpp); `suffix` names its files.
FigureOrSkip FixedBudgetFigure(const report::Table& table, const std::string& suffix, const StoredRun& stored);
FigureOrSkip RuntimeProfilesFigure(const report::Table& table, const std::string& suffix, const StoredRun& stored);

// --- Writing gnuplot text -------------------------------------------------------------------

// A gnuplot string literal: single-quoted ('' inside), on one line.
std::string GnuplotQuote(const std::string& text);
// Shortest text that reads back as the same double ("nan", "inf", "-inf" for the rest): the data
// files' number format, so they are byte-identical for the same store.
std::string NumberText(double value);
// `figure` (name, title, caption and data set) with its script: `body` (the plotting commands, run
// once per output format, at width x height pixels) inside a header saying what it draws and how
// to re-run it, and the loop over the PNG and SVG terminals.
FigureOrSkip WithScript(Figure figure, const StoredRun& stored, int width_px, int height_px, const std::string& body);
// A figure's grid of panels in pixels: every panel's plot area has the same size and the keys sit in
// the right margin, so that the axes of all panels line up whatever their keys and labels say.
struct PanelGrid {
  int rows = 1, columns = 1;
  int panel_width_px = 700, panel_height_px = 200;  // one panel's plot area
  int left_px = 80, right_px = 230, bottom_px = 60, top_px = 50;
  int gap_x_px = 80, gap_y_px = 60;

  int width_px() const { return left_px + columns * panel_width_px + (columns - 1) * gap_x_px + right_px; }
  int height_px() const { return bottom_px + rows * panel_height_px + (rows - 1) * gap_y_px + top_px; }
  // `set multiplot layout ... margins ... spacing ...` with the figure's title.
  std::string Start(const std::string& title) const;
  // `set key ...`: the key in the right margin, level with the top of the current panel (`graph`)
  // or of the figure's panels (`screen`).
  std::string KeyBesideThePanel() const;
  std::string KeyBesideTheFigure() const;
  // Makes the panels tall enough for a key of `entries` lines: gnuplot wraps a key into columns
  // (cut off in the margin) where it is taller than its panel.
  void FitKey(std::size_t entries);
};

// Writes figures into one folder -- each one's script and data files, then its PNG and SVG drawn by
// gnuplot (a missing or failing gnuplot skips the figure and says why; no partial picture stays) --
// and, at the end, the folder's index.md. WriteReportPlots and the latent figures (latent_plots.hpp)
// both write through it.
class FigureWriter {
 public:
  // Creates out_dir; throws InputError when it cannot be created.
  FigureWriter(const std::filesystem::path& out_dir, const ReportPlotOptions& options);
  void Add(FigureOrSkip built);
  void Skip(SkippedPlot skipped);
  // Writes out_dir/index.md ("# HEADING: plots" and the "Plots" section of what `source` names) and
  // returns every figure drawn and skipped.
  ReportPlots Finish(const std::string& heading, const std::string& source);

 private:
  std::filesystem::path folder_;
  double timeout_s_;
  std::filesystem::path gnuplot_;  // empty when there is none: then `gnuplot_missing_` says why
  std::string gnuplot_missing_;
  ReportPlots plots_;
};

// How series `index` is drawn: its colour, marker and dash, distinct for the first 16 series and
// apart in greyscale by marker and dash (then cycled).
struct SeriesStyle {
  std::string colour;
  int point_type = 7;
  int dash_type = 1;
  std::string Line() const;  // `lc rgb "#..." dt N pt M`
};
SeriesStyle StyleOf(std::size_t index);
// The colour of series `index` (StyleOf(index).colour).
std::string SeriesColour(std::size_t index);
// The experiment's name for an equalizer in titles ("DFE-4", "CTLE+DFE-4").
std::string EqualizerTitle(const std::string& equalizer);

}  // namespace eqbench::plots
