// The true eye diagram (docs/physics.md, section 4): the definition's steps, computed in a fast form
// that gives the same numbers as a direct transcription of the definition (eye_test.cpp holds one
// and compares the two on random windows):
//  - time is integer arithmetic on a common tick, so a point's column never depends on rounding;
//  - the interpolation grid repeats its pattern (fraction between samples, column) every
//    lcm(r, dt, UI); the window is cut into rows of that period, and one SIMD loop folds all rows
//    into per-slot extremes, which are then merged into columns;
//  - the search over circular runs scores runs of consecutive starts in SIMD lanes and stops
//    growing them once no lane can still win.

// This file holds the definition's steps; time_base.* the exact time base, window_fold.* the fold
// plan and simd_kernels.* the SIMD back ends.

#include "eqbench/eye/eye.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "describe.hpp"
#include "simd_kernels.hpp"
#include "time_base.hpp"
#include "window_fold.hpp"

namespace eqbench::eye {
namespace {

using internal::BestStart;
using internal::CeilDiv;
using internal::Describe;
using internal::Int128;
using internal::kMaxDoubleLanes;
using internal::SampleSummary;
using internal::SumAbove;
using internal::TimeBase;
using internal::WindowFold;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kMilli = 1000.0;  // volts to millivolts

// Sum, minimum and maximum of the window; throws for an empty window or a non-finite sample.
SampleSummary Summarize(std::span<const float> window_v) {
  if (window_v.empty()) throw std::invalid_argument("eye: the window is empty");
  const SampleSummary summary = internal::SumMinMax(window_v);
  // Any NaN or infinity makes the double sum non-finite (finite floats cannot overflow it).
  if (!std::isfinite(summary.sum)) {
    const auto bad = std::find_if(window_v.begin(), window_v.end(), [](float v) { return !std::isfinite(v); });
    throw std::invalid_argument("eye: sample " + std::to_string(bad - window_v.begin()) + " is " + Describe(*bad) +
                                " (samples must be finite)");
  }
  if (static_cast<double>(summary.max) - summary.min > std::numeric_limits<float>::max()) {
    throw std::invalid_argument("eye: the window spans more than the float range (" + Describe(summary.min) + " V to " +
                                Describe(summary.max) + " V)");
  }
  return summary;
}

// The smallest float >= vref: for a float x, x >= vref exactly when x >= this threshold.
float ThresholdAsFloat(double vref_v) {
  const float rounded = static_cast<float>(vref_v);
  return static_cast<double>(rounded) >= vref_v ? rounded : std::nextafter(rounded, kInf);
}

// Step 1 from the window's sum: the samples below the mean sum to the rest.
LevelStats LevelsFromSum(std::span<const float> window_v, double sum) {
  const double mean = sum / static_cast<double>(window_v.size());
  const float threshold = ThresholdAsFloat(mean);
  const SumAbove above = internal::SumAboveThreshold(window_v, threshold);
  const auto count_below = static_cast<std::int64_t>(window_v.size()) - above.count;
  if (above.count == 0 || count_below == 0) return LevelStats{mean, 0.0};  // a constant window
  const double mean_above = above.sum / static_cast<double>(above.count);
  const double mean_below = (sum - above.sum) / static_cast<double>(count_below);
  return LevelStats{0.5 * (mean_above + mean_below), mean_above - mean_below};
}

struct Run {
  int start = 0;
  int length = 0;
  double min_upper = 0.0;
  double max_lower = 0.0;
  double length_times_opening = -1.0;  // the area in units of w x volts
};

// The maximal circular run of step 5 with its tie-breaking (smallest start, then shortest): the
// best start, then its shortest run that reaches the best key, found as the definition scores it.
Run FindMaximalRun(std::span<const double> upper, std::span<const double> lower, int n) {
  const BestStart best = internal::FindBestStart(upper.data(), lower.data(), n);
  Run run{.start = best.start, .length = 0, .length_times_opening = best.key};
  double min_upper = std::numeric_limits<double>::infinity(), max_lower = -min_upper;
  for (int length = 1; length <= n; ++length) {
    min_upper = std::min(min_upper, upper[best.start + length - 1]);
    max_lower = std::max(max_lower, lower[best.start + length - 1]);
    if (length * (min_upper - max_lower) == best.key) {
      run.length = length;
      run.min_upper = min_upper;
      run.max_lower = max_lower;
      break;
    }
  }
  return run;
}

}  // namespace

bool EyeOptions::IsValid(std::string* error, const EyeOptionNames& names) const {
  const auto fail = [&](const std::string& problem) {
    *error = problem;
    return false;
  };
  const auto outside = [](const std::string& name, double value, double lo, double hi, const std::string& why) {
    return name + " = " + Describe(value) + " is outside [" + Describe(lo) + ", " + Describe(hi) + "] ps" + why;
  };
  // Negated comparisons: NaN is outside every range.
  if (!(dt_ps >= kMinDtPs && dt_ps <= kMaxDtPs)) return fail(outside(names.dt_ps, dt_ps, kMinDtPs, kMaxDtPs, ""));
  if (!(ui_ps >= kMinUiPs && ui_ps <= kMaxUiPs)) return fail(outside(names.ui_ps, ui_ps, kMinUiPs, kMaxUiPs, ""));
  if (!(resolution_ps >= kMinEyeResolutionPs && resolution_ps <= ui_ps)) {
    return fail(outside(names.resolution_ps, resolution_ps, kMinEyeResolutionPs, ui_ps,
                        resolution_ps < kMinEyeResolutionPs ? " (the eye's floor, docs/physics.md 4.6)"
                                                            : " (at most " + names.ui_ps + ")"));
  }
  if (!(mask_width_ps > 0.0 && std::isfinite(mask_width_ps))) {
    return fail(names.mask_width_ps + " must be a positive finite number, got " + Describe(mask_width_ps));
  }
  if (mask_width_ps > ui_ps) {
    return fail(names.ui_ps + " = " + Describe(ui_ps) + " ps is narrower than " + names.mask_width_ps + " (" +
                Describe(mask_width_ps) + " ps): the UI must be at least the mask width");
  }
  if (!(mask_half_height_v > 0.0 && std::isfinite(mask_half_height_v))) {
    return fail(names.mask_half_height_v + " must be a positive finite number, got " + Describe(mask_half_height_v));
  }
  if (vref_v && !std::isfinite(*vref_v)) return fail(names.vref + " must be finite, got " + Describe(*vref_v));
  const std::optional<TimeBase> base = internal::MakeTimeBase(*this, names, error);
  if (!base) return false;
  if (CeilDiv(base->ui, base->resolution) > kMaxEyeColumns) {
    return fail(names.ui_ps + " / " + names.resolution_ps + " = " + Describe(ui_ps) + " / " + Describe(resolution_ps) +
                " gives more than " + std::to_string(kMaxEyeColumns) + " columns: the resolution must be at least " +
                Describe(ui_ps / kMaxEyeColumns) + " ps");
  }
  return true;
}

EyeAnalyzer::EyeAnalyzer(const EyeOptions& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  std::string unused;
  const TimeBase ticks = *internal::MakeTimeBase(options_, {}, &unused);
  // (n - 1) dt >= 2 UI exactly when n >= ceil(2 UI / dt) + 1.
  min_samples_ = static_cast<std::size_t>(CeilDiv(Int128{2} * ticks.ui, ticks.dt)) + 1;
  n_columns_ = static_cast<int>(CeilDiv(ticks.ui, ticks.resolution));
  // k = ceil(mask width / w) with w = UI / N.
  mask_columns_ = static_cast<int>(CeilDiv(Int128{ticks.mask_width} * n_columns_, ticks.ui));
  fold_ = std::make_unique<WindowFold>(options_, ticks, n_columns_);
  upper_.resize(n_columns_);
  lower_.resize(n_columns_);
  run_upper_.resize(2 * n_columns_ + kMaxDoubleLanes);
  run_lower_.resize(2 * n_columns_ + kMaxDoubleLanes);
}

EyeAnalyzer::~EyeAnalyzer() = default;
EyeAnalyzer::EyeAnalyzer(EyeAnalyzer&& other) noexcept = default;
EyeAnalyzer& EyeAnalyzer::operator=(EyeAnalyzer&& other) noexcept = default;
EyeAnalyzer::EyeAnalyzer(const EyeAnalyzer& other)
    : options_(other.options_),
      min_samples_(other.min_samples_),
      n_columns_(other.n_columns_),
      mask_columns_(other.mask_columns_),
      fold_(other.fold_ ? std::make_unique<WindowFold>(*other.fold_) : nullptr),
      upper_(other.upper_),
      lower_(other.lower_),
      run_upper_(other.run_upper_),
      run_lower_(other.run_lower_) {}
EyeAnalyzer& EyeAnalyzer::operator=(const EyeAnalyzer& other) {
  if (this != &other) *this = EyeAnalyzer(other);
  return *this;
}

EyeResult EyeAnalyzer::Analyze(std::span<const float> window_v) {
  const std::size_t n_samples = window_v.size();
  if (n_samples < min_samples_) {
    throw std::invalid_argument("eye: the window of " + std::to_string(n_samples) + " samples spans " +
                                Describe(n_samples < 2 ? 0.0 : static_cast<double>(n_samples - 1) * options_.dt_ps) +
                                " ps, shorter than two UIs (" + Describe(2.0 * options_.ui_ps) + " ps)");
  }
  const SampleSummary summary = Summarize(window_v);
  EyeResult result;
  result.n_columns = n_columns_;
  result.mask_columns = mask_columns_;
  if (summary.min == summary.max) {  // a constant window has no eye
    std::fill(upper_.begin(), upper_.end(), summary.max);
    std::fill(lower_.begin(), lower_.end(), summary.min);
    result.levels = LevelStats{summary.min, 0.0};
    result.vref_mv = kMilli * options_.vref_v.value_or(summary.min);
    result.center_mv = result.vref_mv;
    return result;
  }
  result.levels = LevelsFromSum(window_v, summary.sum);
  const double vref_v = options_.vref_v.value_or(result.levels.vref_v);
  result.vref_mv = kMilli * vref_v;

  fold_->Fold(window_v, ThresholdAsFloat(vref_v), upper_, lower_);
  // Step 4's fallbacks: no value on one side of vref leaves that bound at the window's extreme.
  for (int j = 0; j < n_columns_; ++j) {
    if (upper_[j] == kInf) upper_[j] = summary.max;
    if (lower_[j] == -kInf) lower_[j] = summary.min;
  }

  for (std::size_t copy = 0; copy < run_upper_.size(); copy += upper_.size()) {
    const auto count = static_cast<std::ptrdiff_t>(std::min(upper_.size(), run_upper_.size() - copy));
    std::copy(upper_.begin(), upper_.begin() + count, run_upper_.begin() + static_cast<std::ptrdiff_t>(copy));
    std::copy(lower_.begin(), lower_.begin() + count, run_lower_.begin() + static_cast<std::ptrdiff_t>(copy));
  }
  const Run run = FindMaximalRun(run_upper_, run_lower_, n_columns_);
  const double column_width_ps = options_.ui_ps / n_columns_;
  const int n = n_columns_;
  const int center = (run.start + (run.length - 1) / 2) % n;
  const double center_v = 0.5 * (run.min_upper + run.max_lower);
  result.window_area_mv_ps = kMilli * column_width_ps * run.length_times_opening;
  result.run_start = run.start;
  result.run_length = run.length;
  result.center_column = center;
  result.center_ps = (center + 0.5) * column_width_ps;
  result.center_mv = kMilli * center_v;
  result.eye_height_mv = kMilli * (static_cast<double>(upper_[center]) - lower_[center]);

  // Eye width: the longest circular run of columns around the centre that stays open at y_c.
  const auto open_at_center = [&](int j) { return lower_[j] < center_v && center_v < upper_[j]; };
  const auto next = [n](int j) { return j + 1 == n ? 0 : j + 1; };  // circular neighbours
  const auto previous = [n](int j) { return j == 0 ? n - 1 : j - 1; };
  int open_columns = 0;
  if (open_at_center(center)) {
    open_columns = 1;
    for (int j = next(center); open_columns < n && open_at_center(j); j = next(j)) ++open_columns;
    for (int j = previous(center); open_columns < n && open_at_center(j); j = previous(j)) ++open_columns;
  }
  result.eye_width_ps = open_columns * column_width_ps;

  // Mask: k columns centred on c must clear y_c ± the mask half height. The margin is the half
  // height the mask could have and still pass (the drive-strength training aims at it).
  const int first_mask_column = ((center - (mask_columns_ - 1) / 2) % n + n) % n;
  bool mask_clear = result.window_area_mv_ps > 0.0;
  double margin_v = std::numeric_limits<double>::infinity();
  for (int i = 0, j = first_mask_column; i < mask_columns_; ++i, j = next(j)) {
    mask_clear = mask_clear && lower_[j] <= center_v - options_.mask_half_height_v &&
                 upper_[j] >= center_v + options_.mask_half_height_v;
    margin_v = std::min({margin_v, upper_[j] - center_v, center_v - lower_[j]});
  }
  result.mask_pass = mask_clear;
  result.mask_margin_mv = 1e3 * margin_v;
  return result;
}

EyeResult AnalyzeEye(std::span<const float> window_v, const EyeOptions& options) {
  EyeAnalyzer analyzer(options);
  return analyzer.Analyze(window_v);
}

LevelStats ComputeLevels(std::span<const float> window_v) {
  const SampleSummary summary = Summarize(window_v);
  if (summary.min == summary.max) return LevelStats{summary.min, 0.0};
  return LevelsFromSum(window_v, summary.sum);
}

std::optional<double> ImprovementPercent(double raw_area_mv_ps, double equalized_area_mv_ps) {
  if (!(raw_area_mv_ps >= kMinRawAreaMvPs)) return std::nullopt;
  return 100.0 * (equalized_area_mv_ps - raw_area_mv_ps) / raw_area_mv_ps;
}

}  // namespace eqbench::eye
