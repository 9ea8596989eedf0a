// The stored run as the report figures read it (report_figures.hpp), and the text helpers every
// figure's script and data files share.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <tuple>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/equalizers/equalizer.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "report_figures.hpp"

namespace eqbench::plots {

namespace {

// The series a trial belongs to: its row label, plus its objective and split where the experiment
// has several (each is then a row of its own in the tables).
std::string SeriesLabel(const experiments::Experiment& experiment, const std::string& row, const std::string& objective,
                        const std::string& split) {
  std::string label = row;
  if (experiment.objectives.size() > 1) label += " [" + objective + "]";
  if (experiment.splits.size() > 1) label += " (" + split + ")";
  return label;
}

bool SameWindow(const store::WindowRecord& w, const std::pair<int, std::int64_t>& window) {
  return w.unit == window.first && w.offset == window.second;
}

// The window of median raw area (ties by unit and offset): a typical eye, neither best nor worst.
std::optional<std::pair<int, std::int64_t>> MedianRawAreaWindow(const std::vector<store::WindowRecord>& windows) {
  if (windows.empty()) return std::nullopt;
  std::vector<const store::WindowRecord*> sorted;
  for (const store::WindowRecord& w : windows) sorted.push_back(&w);
  std::sort(sorted.begin(), sorted.end(), [](const store::WindowRecord* a, const store::WindowRecord* b) {
    return std::tie(a->raw_area_mv_ps, a->unit, a->offset) < std::tie(b->raw_area_mv_ps, b->unit, b->offset);
  });
  const store::WindowRecord& median = *sorted[(sorted.size() - 1) / 2];
  return std::pair(median.unit, median.offset);
}

void FoldTrial(Series& series, const store::TrialRecord& trial, const std::vector<store::WindowRecord>& windows,
               std::vector<store::CurvePoint> curve, std::size_t num_params,
               const std::optional<std::pair<int, std::int64_t>>& eye_window) {
  series.repetitions.push_back(trial.repetition);
  for (const store::WindowRecord& w : windows) {
    ++series.windows;
    if (w.improvement_percent) {
      series.improvements.push_back(*w.improvement_percent);
    } else {
      ++series.no_improvement;
    }
    std::vector<RunningMoments>& moments = series.params_by_unit[w.unit];
    moments.resize(num_params);
    for (std::size_t i = 0; i < num_params && i < w.params.size(); ++i) moments[i].Add(w.params[i]);
    if (!series.eye && eye_window && SameWindow(w, *eye_window))
      series.eye = EyeAnswer{.repetition = trial.repetition,
                             .params = w.params,
                             .stored_raw_area_mv_ps = w.raw_area_mv_ps,
                             .stored_equalized_area_mv_ps = w.equalized_area_mv_ps};
  }
  series.curves.push_back(std::move(curve));
}

}  // namespace

void RunningMoments::Add(double x) {
  ++n;
  const double delta = x - mean;
  mean += delta / static_cast<double>(n);
  m2 += delta * (x - mean);
}

double RunningMoments::SampleStd() const {
  return n < 2 ? std::numeric_limits<double>::quiet_NaN() : std::sqrt(m2 / static_cast<double>(n - 1));
}

EqualizerRun ReadEqualizerRun(const store::Store& store, const experiments::Experiment& experiment,
                              const std::string& equalizer, const ReportPlotOptions& options) {
  // Only the cells of the stored experiment's current text: a store of an edited file keeps the
  // cells of rows it no longer has, or had with other options (docs/store.md).
  std::set<std::string> current;
  for (const experiments::RunCell& cell : experiments::BuildRunMatrix(experiment)) current.insert(cell.run_id);
  std::vector<store::TrialRecord> trials = store.Trials();
  std::erase_if(trials, [&](const store::TrialRecord& trial) { return !current.contains(trial.run_id); });
  std::stable_sort(trials.begin(), trials.end(), [](const store::TrialRecord& a, const store::TrialRecord& b) {
    return std::tie(a.repetition, a.run_id) < std::tie(b.repetition, b.run_id);
  });
  EqualizerRun equalizer_run;
  equalizer_run.equalizer = equalizer;
  equalizer_run.param_names = equalizers::MakeEqualizer(equalizer)->param_names();
  for (const experiments::MethodRow& row : experiment.Rows()) {
    for (const std::string& objective : experiment.objectives) {
      for (const experiments::DataSplit& split : experiment.splits) {
        Series series;
        series.label = SeriesLabel(experiment, row.label, objective, split.label);
        std::vector<const store::TrialRecord*> ok;
        for (const store::TrialRecord& trial : trials) {
          if (trial.equalizer != equalizer || trial.method_label != row.label || trial.evaluator != objective ||
              trial.data_split != split.label)
            continue;
          if (trial.status == store::TrialStatus::kOk) {
            ok.push_back(&trial);
          } else {
            ++series.not_ok;
          }
        }
        if (ok.empty()) continue;
        // The first series chooses the eye window, from the windows of its first trial.
        if (equalizer_run.series.empty())
          equalizer_run.eye_window =
              options.eye_window ? options.eye_window : MedianRawAreaWindow(store.WindowResults(ok.front()->run_id));
        for (const store::TrialRecord* trial : ok)
          FoldTrial(series, *trial, store.WindowResults(trial->run_id), store.TrainingCurve(trial->run_id),
                    equalizer_run.param_names.size(), equalizer_run.eye_window);
        equalizer_run.series.push_back(std::move(series));
      }
    }
  }
  return equalizer_run;
}

std::string GnuplotQuote(const std::string& text) {
  std::string quoted = "\"";
  for (const char c : text) {
    switch (c) {
      case '"': quoted += "\\\""; break;
      case '\\': quoted += "\\\\"; break;
      case '\n': quoted += "\\n"; break;
      case '\r':
      case '\t': quoted += ' '; break;
      default: quoted += c;
    }
  }
  return quoted + "\"";
}

std::string NumberText(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "Inf" : "-Inf";
  return fmt::format("{}", value);
}

FigureOrSkip WithScript(Figure figure, const StoredRun& stored, int width_px, int height_px, const std::string& body) {
  figure.script =
      fmt::format(R"(# {0}: {1}
# Written by `{6}` from {2}.
# Redraw with `gnuplot {0}.gp` in this folder: it reads the {0}*.dat files beside it and writes
# {0}.png and {0}.svg (or output_stem.png and .svg: gnuplot -e "output_stem='x'" {0}.gp).
if (!exists("output_stem")) output_stem = "{0}"
do for [format in "png svg"] {{
  reset
  if (format eq "png") {{
    set terminal pngcairo size {3},{4} font "DejaVu Sans,10" noenhanced background rgb "white"
  }} else {{
    set terminal svg size {3},{4} font "DejaVu Sans,10" noenhanced background rgb "white"
  }}
  set output output_stem.".".format
{5}
  set output
}}
)",
                  figure.name, figure.title, stored.store_path.string(), width_px, height_px, body, stored.written_by);
  return {std::move(figure), {}};
}

std::string PanelGrid::Start(const std::string& title) const {
  const double w = width_px(), h = height_px();
  return fmt::format(
      "  set multiplot layout {},{} title {} margins {:.4f},{:.4f},{:.4f},{:.4f} spacing {:.4f},{:.4f}\n", rows,
      columns, GnuplotQuote(title), left_px / w, 1.0 - right_px / w, bottom_px / h, 1.0 - top_px / h, gap_x_px / w,
      gap_y_px / h);
}

void PanelGrid::FitKey(std::size_t entries) {
  constexpr int kKeyLinePx = 16;  // one key line at the figures' 10 pt font
  panel_height_px = std::max(panel_height_px, kKeyLinePx * static_cast<int>(entries) + 20);
}

std::string PanelGrid::KeyBesideThePanel() const {
  return fmt::format("  set key at screen {:.4f}, graph 1 left top Left reverse samplen 2\n",
                     1.0 - (right_px - 20.0) / width_px());
}

std::string PanelGrid::KeyBesideTheFigure() const {
  return fmt::format("  set key at screen {:.4f}, screen {:.4f} left top Left reverse samplen 2\n",
                     1.0 - (right_px - 20.0) / width_px(), 1.0 - static_cast<double>(top_px) / height_px());
}

namespace {

// Okabe-Ito's colours, distinguishable with the common colour-vision deficiencies (its yellow, hard
// to read on white, swapped for Tol's indigo and its black for Tol's wine: the distribution
// figure's tail bars are dark grey).
constexpr std::array<const char*, 8> kColours = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                 "#E69F00", "#56B4E9", "#882255", "#332288"};
// gnuplot point types: filled circle, square, triangle up, triangle down, diamond, pentagon, x, *;
// then their open forms and +; the sixteenth a filled circle again, on a dashed line.
constexpr std::array<int, 16> kPoints = {7, 5, 9, 11, 13, 15, 2, 3, 6, 4, 8, 10, 12, 14, 1, 7};

}  // namespace

SeriesStyle StyleOf(std::size_t index) {
  const std::size_t cycle = index / kColours.size();
  // The second eight take the colours in another order, other markers and a dashed line, so that no
  // two of the first sixteen share colour and marker, and marker and dash tell them apart in grey.
  return {.colour = kColours[(index + 3 * cycle) % kColours.size()],
          .point_type = kPoints[index % kPoints.size()],
          .dash_type = 1 + static_cast<int>(cycle % 2)};
}

std::string SeriesStyle::Line() const {
  return fmt::format("lc rgb \"{}\" dt {} pt {}", colour, dash_type, point_type);
}

std::string SeriesColour(std::size_t index) { return StyleOf(index).colour; }

std::string EqualizerTitle(const std::string& equalizer) {
  if (equalizer == "dfe4") return "DFE-4";
  if (equalizer == "ctle-dfe4") return "CTLE+DFE-4";
  return equalizer;
}

}  // namespace eqbench::plots
