// The true eye diagram of one window: window area, mask test, eye height/width, centre.
// The exact definition is in docs/physics.md ("The true eye diagram"); this header restates
// only what a caller needs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "eqbench/datasets/signal.hpp"

namespace eqbench::eye {

// The most columns N = ceil(UI / r) of an eye: the run search grows faster than N (0.16 s for a
// 10,000-sample window at N = 15,625, 6 s at N = 156,250), and 2^16 columns resolve even a 100 ns
// UI to 1.5 ps.
inline constexpr int kMaxEyeColumns = 1 << 16;
// The most interpolation slots of a window's fold plan (about 20 bytes each): a window whose grid
// pattern does not repeat within it needs (n - 1) dt / r of them.
inline constexpr std::size_t kMaxFoldSlots = std::size_t{1} << 24;

// What EyeOptions' fields are called in messages. A caller whose user sets them by flags or keys
// passes those names ("--ui-ps", "the time step of w.csv"); the defaults are the fields' own.
struct EyeOptionNames {
  std::string dt_ps = "EyeOptions.dt_ps";
  std::string ui_ps = "EyeOptions.ui_ps";
  std::string resolution_ps = "EyeOptions.resolution_ps";
  std::string vref = "EyeOptions.vref_v";
  std::string mask_width_ps = "EyeOptions.mask_width_ps";
  std::string mask_half_height_v = "EyeOptions.mask_half_height_v";
};

struct EyeOptions {
  double dt_ps = kDefaultDtPs;        // sample spacing of the window, in [kMinDtPs, kMaxDtPs]
  double ui_ps = kDdr5UiPs;           // unit interval, in [kMinUiPs, kMaxUiPs]
  double resolution_ps = 1.0;         // interpolation grid r, in [kMinEyeResolutionPs, ui_ps]
  std::optional<double> vref_v;       // decision threshold; computed from the window when empty
  double mask_width_ps = 35.0;        // mask aperture width (paper: 80 mV x 35 ps), at most ui_ps
  double mask_half_height_v = 0.040;  // half of the mask aperture height

  // True when every field is usable (in its range above, and ceil(ui_ps / resolution_ps) <=
  // kMaxEyeColumns); otherwise false with a one-line reason naming the field as `names` does and
  // stating its range.
  bool IsValid(std::string* error, const EyeOptionNames& names = {}) const;
};

// The threshold of step 1 of the definition: ½(mean of samples ≥ m + mean of samples < m),
// m the mean. Also the swing (mean above − mean below), 0 for a constant window.
struct LevelStats {
  double vref_v = 0.0;
  double swing_v = 0.0;
};

struct EyeResult {
  double window_area_mv_ps = 0.0;  // A: the largest circular run's width x vertical opening
  bool mask_pass = false;          // the validity label
  double mask_margin_mv = 0.0;     // min over the mask columns of min(U_j - y_c, y_c - L_j)
  double eye_height_mv = 0.0;      // U_c - L_c, the opening of the centre column (docs/physics.md §4.2)
  double eye_width_ps = 0.0;       // w x the longest circular run of columns around c open at y_c
  double vref_mv = 0.0;            // threshold used
  LevelStats levels;               // the window's own levels (vref_v is the threshold used unless
                                   // EyeOptions::vref_v was given), in volts exactly
  double center_ps = 0.0;          // time of the centre column's middle, in [0, UI), from the first sample
  double center_mv = 0.0;          // y_c, the vertical centre of the maximal run
  int n_columns = 0;               // N = ceil(UI / r)
  int run_start = 0;               // s of the maximal run
  int run_length = 0;              // l of the maximal run
  int center_column = 0;           // c
  int mask_columns = 0;            // k = ceil(mask width / w)
};

namespace internal {
class WindowFold;  // src/window_fold.hpp
}  // namespace internal

// Reusable analyzer: holds per-column buffers so that repeated calls on windows of one length
// allocate nothing. Not thread-safe; use one per thread.
class EyeAnalyzer {
 public:
  // Throws std::invalid_argument with EyeOptions::IsValid's message for invalid options.
  explicit EyeAnalyzer(const EyeOptions& options = {});
  ~EyeAnalyzer();
  EyeAnalyzer(const EyeAnalyzer& other);
  EyeAnalyzer& operator=(const EyeAnalyzer& other);
  EyeAnalyzer(EyeAnalyzer&& other) noexcept;
  EyeAnalyzer& operator=(EyeAnalyzer&& other) noexcept;

  // Analyzes a window in volts. Throws std::invalid_argument when the window is shorter than two
  // UIs, holds a non-finite sample, or would need more than kMaxFoldSlots interpolation slots
  // (before allocating them). A constant window has area 0 and fails the mask.
  EyeResult Analyze(std::span<const float> window_v);

  // Per-column U_j and L_j (volts) of the last Analyze call.
  std::span<const float> upper() const { return upper_; }
  std::span<const float> lower() const { return lower_; }
  const EyeOptions& options() const { return options_; }
  int n_columns() const { return n_columns_; }  // N = ceil(UI / r), known before any window

 private:
  EyeOptions options_;
  std::size_t min_samples_ = 0;                 // the fewest samples that span two UIs
  int n_columns_ = 0;                           // N
  int mask_columns_ = 0;                        // k = ceil(mask width / w)
  std::unique_ptr<internal::WindowFold> fold_;  // the fold plan of the last window length, and its buffers
  std::vector<float> upper_;
  std::vector<float> lower_;
  std::vector<double> run_upper_;  // U_j and L_j for j = 0 .. 2N + SIMD width (mod N), for the run search
  std::vector<double> run_lower_;
};

// One-shot convenience.
EyeResult AnalyzeEye(std::span<const float> window_v, const EyeOptions& options = {});

// The levels of step 1 alone (what EyeResult::levels holds), without the eye.
LevelStats ComputeLevels(std::span<const float> window_v);

// Improvement of an equalized window over its raw window in percent:
// 100 (A_eq − A_raw) / A_raw. Windows with A_raw below kMinRawAreaMvPs are excluded from
// percentages (callers count them); this returns std::nullopt for them.
inline constexpr double kMinRawAreaMvPs = 100.0;  // 10 ps x 10 mV: below this the eye is closed
std::optional<double> ImprovementPercent(double raw_area_mv_ps, double equalized_area_mv_ps);

}  // namespace eqbench::eye
