// Tests of the true eye diagram: analytic cases, a direct transcription of the definition that the
// fast analyzer must match exactly on random windows, tie-breaking, the mask threshold and
// argument validation.

#include "eqbench/eye/eye.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace eqbench::eye {
namespace {

// ---------------------------------------------------------------------------------------------
// The reference: docs/physics.md section 4 written out literally, O(n) points, O(N^2) runs.

// The time options in integer ticks of 1/ticks_per_ps ps, chosen by each test.
struct ReferenceGrid {
  std::int64_t ticks_per_ps;
  std::int64_t resolution, dt, ui, mask_width;
};

ReferenceGrid GridOf(const EyeOptions& options, std::int64_t ticks_per_ps) {
  const auto ticks = [&](double ps) { return std::llround(ps * static_cast<double>(ticks_per_ps)); };
  return {ticks_per_ps, ticks(options.resolution_ps), ticks(options.dt_ps), ticks(options.ui_ps),
          ticks(options.mask_width_ps)};
}

struct ReferenceEye {
  std::vector<float> upper, lower;
  int run_start = 0, run_length = 0, center_column = 0;
  double area_mv_ps = 0.0, center_v = 0.0, height_mv = 0.0, width_ps = 0.0;
  bool mask_pass = false;
};

ReferenceEye ReferenceAnalyze(const std::vector<float>& v, const EyeOptions& options, std::int64_t ticks_per_ps,
                              double vref) {
  const ReferenceGrid grid = GridOf(options, ticks_per_ps);
  const std::int64_t n_columns = (grid.ui + grid.resolution - 1) / grid.resolution;  // step 3
  const int n = static_cast<int>(n_columns);
  const double w = options.ui_ps / n;
  ReferenceEye eye;
  eye.upper.assign(n, std::numeric_limits<float>::infinity());
  eye.lower.assign(n, -std::numeric_limits<float>::infinity());

  // Steps 2-4: every grid point t_q = q r, linearly interpolated, into its column.
  const std::int64_t last_q = (static_cast<std::int64_t>(v.size()) - 1) * grid.dt / grid.resolution;
  for (std::int64_t q = 0; q <= last_q; ++q) {
    const std::int64_t t = q * grid.resolution;
    const std::size_t i = static_cast<std::size_t>(t / grid.dt);
    const std::int64_t offset = t % grid.dt;
    float x = v[i];
    if (i + 1 < v.size()) {
      const float f = static_cast<float>(static_cast<double>(offset) / static_cast<double>(grid.dt));
      x = v[i] + f * (v[i + 1] - v[i]);
    }
    const int column = static_cast<int>((t % grid.ui) * n_columns / grid.ui);
    if (x >= vref) {
      eye.upper[column] = std::min(eye.upper[column], x);
    } else {
      eye.lower[column] = std::max(eye.lower[column], x);
    }
  }
  const float max_v = *std::max_element(v.begin(), v.end());
  const float min_v = *std::min_element(v.begin(), v.end());
  for (int j = 0; j < n; ++j) {
    if (std::isinf(eye.upper[j])) eye.upper[j] = max_v;
    if (std::isinf(eye.lower[j])) eye.lower[j] = min_v;
  }

  // Step 5: every circular run, strict improvement only (ties keep the smallest s, then l).
  double best_key = -1.0, best_min_upper = 0.0, best_max_lower = 0.0;
  for (int s = 0; s < n; ++s) {
    double min_upper = std::numeric_limits<double>::infinity();
    double max_lower = -std::numeric_limits<double>::infinity();
    for (int l = 1; l <= n; ++l) {
      min_upper = std::min(min_upper, static_cast<double>(eye.upper[(s + l - 1) % n]));
      max_lower = std::max(max_lower, static_cast<double>(eye.lower[(s + l - 1) % n]));
      const double key = l * (min_upper - max_lower);
      if (key > best_key) {
        best_key = key;
        eye.run_start = s;
        eye.run_length = l;
        best_min_upper = min_upper;
        best_max_lower = max_lower;
      }
    }
  }
  eye.area_mv_ps = 1000.0 * w * best_key;

  // Step 6, heights and widths as documented.
  const int c = (eye.run_start + (eye.run_length - 1) / 2) % n;
  eye.center_column = c;
  eye.center_v = 0.5 * (best_min_upper + best_max_lower);
  eye.height_mv = 1000.0 * (static_cast<double>(eye.upper[c]) - eye.lower[c]);
  int best_open_run = 0;
  for (int s = 0; s < n; ++s) {
    bool holds_center = false;
    for (int l = 1; l <= n; ++l) {
      const int j = (s + l - 1) % n;
      if (!(eye.lower[j] < eye.center_v && eye.center_v < eye.upper[j])) break;
      holds_center = holds_center || j == c;
      if (holds_center) best_open_run = std::max(best_open_run, l);
    }
  }
  eye.width_ps = best_open_run * w;

  // Step 7.
  const std::int64_t k = (grid.mask_width * n_columns + grid.ui - 1) / grid.ui;
  eye.mask_pass = eye.area_mv_ps > 0.0;
  for (std::int64_t i = 0; i < k; ++i) {
    const int j = static_cast<int>(((c - (k - 1) / 2 + i) % n + n) % n);
    eye.mask_pass = eye.mask_pass && eye.lower[j] <= eye.center_v - options.mask_half_height_v &&
                    eye.upper[j] >= eye.center_v + options.mask_half_height_v;
  }
  return eye;
}

// ---------------------------------------------------------------------------------------------
// Signals.

// NRZ of `bits` at ±amplitude around offset, one bit per UI, first-order ISI (time constant
// tau_ps), Gaussian timing jitter on the edges and additive Gaussian noise.
struct NrzSpec {
  double dt_ps = kDefaultDtPs, ui_ps = kDdr5UiPs;
  double amplitude_v = 0.2, offset_v = 0.0, tau_ps = 30.0, jitter_ps = 2.0, noise_v = 0.005;
};

std::vector<float> RandomNrz(std::size_t n_samples, const NrzSpec& spec, std::mt19937_64& rng) {
  std::bernoulli_distribution bit(0.5);
  std::normal_distribution<double> unit(0.0, 1.0);
  const auto n_bits = static_cast<std::size_t>(n_samples * spec.dt_ps / spec.ui_ps) + 2;
  std::vector<double> edge_shift(n_bits);
  std::vector<bool> bits(n_bits);
  for (std::size_t b = 0; b < n_bits; ++b) {
    bits[b] = bit(rng);
    edge_shift[b] = spec.jitter_ps * unit(rng);
  }
  std::vector<float> v(n_samples);
  const double decay = std::exp(-spec.dt_ps / spec.tau_ps);
  double state = 0.0;
  for (std::size_t i = 0; i < n_samples; ++i) {
    const double t = i * spec.dt_ps;
    auto b = static_cast<std::size_t>(t / spec.ui_ps);
    if (b > 0 && t - b * spec.ui_ps < edge_shift[b]) --b;  // a late edge keeps the previous bit
    const double target = bits[b] ? spec.amplitude_v : -spec.amplitude_v;
    state = decay * state + (1.0 - decay) * target;
    v[i] = static_cast<float>(spec.offset_v + state + spec.noise_v * unit(rng));
  }
  return v;
}

// A window whose column j (dt = r = 1 ps, UI = N ps) holds exactly upper[j] in even UIs and
// lower[j] in odd UIs, so that U_j and L_j are set directly (with vref = 0).
std::vector<float> WindowWithColumns(const std::vector<float>& upper, const std::vector<float>& lower) {
  const std::size_t n = upper.size();
  std::vector<float> v(4 * n + 1);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = (i / n) % 2 == 0 ? upper[i % n] : lower[i % n];
  return v;
}

EyeOptions ColumnOptions(std::size_t n_columns) {
  EyeOptions options;
  options.dt_ps = 1.0;
  options.resolution_ps = 1.0;
  options.ui_ps = static_cast<double>(n_columns);
  options.mask_width_ps = 1.0;
  options.vref_v = 0.0;
  return options;
}

std::vector<float> Negated(std::vector<float> values) {
  for (float& value : values) value = -value;
  return values;
}

// Bits b_0 b_1 ... with UI = 160 ps, dt = 10 ps: sample i holds bit floor((i - 1) / 16), so each
// edge is a linear ramp over the 10 ps from t = 160 k to 160 k + 10.
std::vector<float> SteppedNrz(const std::vector<int>& bits, float amplitude_v) {
  std::vector<float> v(16 * bits.size() + 1);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::size_t b = i == 0 ? 0 : std::min((i - 1) / 16, bits.size() - 1);
    v[i] = bits[b] ? amplitude_v : -amplitude_v;
  }
  return v;
}

EyeOptions SteppedNrzOptions() {
  EyeOptions options;
  options.ui_ps = 160.0;  // N = 160 columns of exactly 1 ps: column j holds phase j
  options.vref_v = 0.0;
  return options;
}

std::vector<int> RepeatedPattern(std::vector<int> pattern, int repeats) {
  std::vector<int> bits;
  for (int i = 0; i < repeats; ++i) bits.insert(bits.end(), pattern.begin(), pattern.end());
  return bits;
}

// a sin(pi t / UI) sampled every 1 ps over 8 UIs of 160 ps (period 2 UI), analyzed at vref = 0.
constexpr double kSineUiPs = 160.0;

std::vector<float> SineOfTwoUis(double amplitude_v) {
  std::vector<float> v(8 * 160 + 1);
  for (std::size_t i = 0; i < v.size(); ++i) {
    v[i] = static_cast<float>(amplitude_v * std::sin(std::numbers::pi * static_cast<double>(i) / kSineUiPs));
  }
  return v;
}

EyeOptions SineOptions() {
  EyeOptions options;
  options.dt_ps = 1.0;
  options.ui_ps = kSineUiPs;
  options.vref_v = 0.0;
  return options;
}

// ---------------------------------------------------------------------------------------------
// Analytic cases.

// 0011 repeated: every column sees steady highs and lows; the edges occupy phases 0..10 ps, where
// ramp values cross 0 at 5 ps. The flat columns 10..159 and 0 form the maximal run:
// A = (UI - t_edge + w) (V_high - V_low) = 151 ps x 500 mV.
TEST(EyeAnalytic, CleanNrzWithLinearEdgeHasClosedFormArea) {
  const float amplitude = 0.25F;
  const EyeResult eye = AnalyzeEye(SteppedNrz(RepeatedPattern({0, 0, 1, 1}, 25), amplitude), SteppedNrzOptions());
  EXPECT_EQ(eye.n_columns, 160);
  EXPECT_DOUBLE_EQ(eye.window_area_mv_ps, (160.0 - 10.0 + 1.0) * 1.0 * 2.0 * 250.0);
  EXPECT_EQ(eye.run_start, 10);
  EXPECT_EQ(eye.run_length, 151);  // wraps: columns 10..159 and 0
  EXPECT_EQ(eye.center_column, 85);
  EXPECT_DOUBLE_EQ(eye.center_ps, 85.5);
  EXPECT_DOUBLE_EQ(eye.center_mv, 0.0);
  EXPECT_DOUBLE_EQ(eye.eye_height_mv, 500.0);
  // Only column 5 (a ramp value of exactly 0 V = vref, so U_5 = 0) is closed at y_c = 0.
  EXPECT_DOUBLE_EQ(eye.eye_width_ps, 159.0);
  EXPECT_TRUE(eye.mask_pass);
}

TEST(EyeAnalytic, ConstantWindowHasNoEye) {
  const std::vector<float> v(1000, 0.3F);
  const EyeResult eye = AnalyzeEye(v);
  EXPECT_EQ(eye.window_area_mv_ps, 0.0);
  EXPECT_FALSE(eye.mask_pass);
  EXPECT_EQ(eye.eye_height_mv, 0.0);
  EXPECT_EQ(eye.eye_width_ps, 0.0);
  EXPECT_EQ(eye.run_length, 0);
  EXPECT_NEAR(eye.vref_mv, 300.0, 1e-4);
  const LevelStats levels = ComputeLevels(v);
  EXPECT_FLOAT_EQ(levels.vref_v, 0.3F);
  EXPECT_EQ(levels.swing_v, 0.0);
}

// A sine of period 2 UI sampled at 1 ps: column j holds ±a sin(pi j / UI), so the maximal run is
// symmetric, [m, UI - m], with area max_m (UI - 2m + 1) w 2 a sin(pi m / UI); its continuous
// limit is 4 a UI x cos(x) / pi with tan(x) = 1 / x.
TEST(EyeAnalytic, PureSineMatchesClosedForm) {
  const double ui = kSineUiPs, amplitude = 0.3;
  const EyeResult eye = AnalyzeEye(SineOfTwoUis(amplitude), SineOptions());

  double best_area = 0.0;
  int best_margin = 0;
  for (int m = 1; m < 80; ++m) {
    const double area = (ui - 2 * m + 1) * 2000.0 * amplitude * std::sin(std::numbers::pi * m / ui);
    if (area > best_area) best_area = area, best_margin = m;
  }
  EXPECT_NEAR(eye.window_area_mv_ps, best_area, 1e-5 * best_area);
  EXPECT_EQ(eye.run_start, best_margin);
  EXPECT_EQ(eye.run_length, 161 - 2 * best_margin);
  EXPECT_EQ(eye.center_column, 80);
  EXPECT_NEAR(eye.eye_height_mv, 2000.0 * amplitude, 1e-3);

  const double x = 0.8603335890193797;  // tan(x) = 1/x
  const double continuous_area = 4000.0 * amplitude * ui * x * std::cos(x) / std::numbers::pi;
  EXPECT_NEAR(eye.window_area_mv_ps, continuous_area, 0.015 * continuous_area);
}

// A periodic signal (period 1000 samples = 64 UIs) analyzed over windows of three whole periods
// that start k samples apart: with r = 0.25 ps every 10 ps shift is exactly 40 columns of the
// DDR5 UI, so the folded eye is the same up to a circular rotation and so is the area.
TEST(EyeAnalytic, AreaDoesNotDependOnWhereTheWindowStarts) {
  std::mt19937_64 rng(7);
  const std::vector<float> period = RandomNrz(1000, NrzSpec{}, rng);
  std::vector<float> record(4000);
  for (std::size_t i = 0; i < record.size(); ++i) record[i] = period[i % period.size()];
  EyeOptions options;
  options.resolution_ps = 0.25;
  EyeAnalyzer analyzer(options);
  const std::size_t window = 3001;
  const EyeResult reference = analyzer.Analyze(std::span(record).first(window));
  EXPECT_GT(reference.window_area_mv_ps, 1000.0);
  for (std::size_t shift = 1; shift < 40; ++shift) {
    const EyeResult shifted = analyzer.Analyze(std::span(record).subspan(shift, window));
    EXPECT_EQ(shifted.window_area_mv_ps, reference.window_area_mv_ps) << "shift " << shift;
    EXPECT_EQ(shifted.mask_pass, reference.mask_pass);
    EXPECT_EQ(shifted.eye_height_mv, reference.eye_height_mv);
    EXPECT_EQ(shifted.run_length, reference.run_length);
    EXPECT_EQ((shifted.center_column + 40 * static_cast<int>(shift)) % shifted.n_columns, reference.center_column);
  }
}

// One rising edge at phase 100 ps of UI 5 (of 10): the ramp covers columns 101..109 (the value at
// 105 ps is exactly vref), so the maximal run is the 151 flat columns from 110 round to 100.
TEST(EyeAnalytic, SingleCrossing) {
  const float amplitude = 0.25F;
  std::vector<float> v(161);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = i <= 5 * 16 + 10 ? -amplitude : amplitude;
  const EyeResult eye = AnalyzeEye(v, SteppedNrzOptions());
  EXPECT_EQ(eye.run_start, 110);
  EXPECT_EQ(eye.run_length, 151);
  EXPECT_EQ(eye.center_column, (110 + 75) % 160);
  EXPECT_DOUBLE_EQ(eye.window_area_mv_ps, 151.0 * 500.0);
  EXPECT_DOUBLE_EQ(eye.eye_height_mv, 500.0);
}

// ---------------------------------------------------------------------------------------------
// The mask on both sides of its thresholds.

TEST(EyeMask, HeightJustAboveAndJustBelowFortyMillivolts) {
  const std::vector<int> bits = RepeatedPattern({0, 0, 1, 1}, 8);
  const EyeResult open = AnalyzeEye(SteppedNrz(bits, 0.0401F), SteppedNrzOptions());
  const EyeResult closed = AnalyzeEye(SteppedNrz(bits, 0.0399F), SteppedNrzOptions());
  EXPECT_TRUE(open.mask_pass);
  EXPECT_FALSE(closed.mask_pass);
  EXPECT_GT(closed.window_area_mv_ps, 0.0);  // open, but not by the mask's 80 mV
}

TEST(EyeMask, MarginIsTheHalfHeightTheMaskCouldHave) {
  const std::vector<int> bits = RepeatedPattern({0, 0, 1, 1}, 8);
  EXPECT_NEAR(AnalyzeEye(SteppedNrz(bits, 0.0401F), SteppedNrzOptions()).mask_margin_mv, 40.1, 1e-3);
  // On noisy windows the margin decides the verdict, and it is the tightest mask column.
  std::mt19937_64 rng(17);
  EyeAnalyzer analyzer;
  int passes = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const NrzSpec spec{.amplitude_v = 0.05 + 0.002 * trial, .tau_ps = 40.0, .noise_v = 0.004};
    const EyeResult r = analyzer.Analyze(RandomNrz(kWindowSamples, spec, rng));
    EXPECT_EQ(r.mask_pass, r.mask_margin_mv >= 40.0) << "margin " << r.mask_margin_mv;
    double tightest = 1e9;
    const int first = (r.center_column - (r.mask_columns - 1) / 2 + r.n_columns) % r.n_columns;
    for (int i = 0; i < r.mask_columns; ++i) {
      const int j = (first + i) % r.n_columns;
      tightest =
          std::min({tightest, analyzer.upper()[j] - r.center_mv * 1e-3, r.center_mv * 1e-3 - analyzer.lower()[j]});
    }
    EXPECT_NEAR(r.mask_margin_mv, 1e3 * tightest, 1e-6);
    passes += r.mask_pass ? 1 : 0;
  }
  EXPECT_GT(passes, 0);  // the sweep crosses the threshold
  EXPECT_LT(passes, 40);
}

// A sine whose amplitude puts ±40 mV exactly between columns 62 and 63: columns 63..97 (35 of
// them, centred on c = 80) clear the mask and their neighbours do not.
TEST(EyeMask, WidthJustFittingAndNotFitting) {
  const std::vector<float> v = SineOfTwoUis(0.040 / std::sin(std::numbers::pi * 62.5 / kSineUiPs));
  EyeOptions options = SineOptions();
  for (const auto& [width_ps, passes] : {std::pair{34.0, true}, {35.0, true}, {35.01, false}, {36.0, false}}) {
    options.mask_width_ps = width_ps;
    const EyeResult eye = AnalyzeEye(v, options);
    EXPECT_EQ(eye.center_column, 80);
    EXPECT_EQ(eye.mask_pass, passes) << "mask width " << width_ps << " ps";
  }
}

TEST(EyeMask, ClosedEyeFailsEvenWithATinyMask) {
  std::vector<float> v = WindowWithColumns(std::vector<float>(8, 0.5F), std::vector<float>(8, -0.5F));
  EyeOptions options = ColumnOptions(8);
  options.mask_half_height_v = 0.5;
  EXPECT_TRUE(AnalyzeEye(v, options).mask_pass);
  options.mask_half_height_v = 0.5001;
  EXPECT_FALSE(AnalyzeEye(v, options).mask_pass);
}

// The maximal run is columns 4..11 (c = 7); only columns 6..9 clear a ±350 mV mask, so a
// 4-column mask fits only when it starts at c - floor((k - 1) / 2) = 6.
TEST(EyeMask, MaskColumnsStartAtCenterMinusHalfOfKMinusOne) {
  const float wide = 0.5F, edge = 0.3F, narrow = 0.0625F;
  std::vector<float> upper(16, narrow);
  for (int j = 4; j < 12; ++j) upper[j] = j >= 6 && j <= 9 ? wide : edge;
  EyeOptions options = ColumnOptions(16);
  options.mask_half_height_v = 0.35;
  options.mask_width_ps = 4.0;
  const std::vector<float> v = WindowWithColumns(upper, Negated(upper));
  const EyeResult eye = AnalyzeEye(v, options);
  EXPECT_EQ(eye.run_start, 4);
  EXPECT_EQ(eye.run_length, 8);
  EXPECT_EQ(eye.center_column, 7);
  EXPECT_TRUE(eye.mask_pass);
  options.mask_width_ps = 5.0;  // columns 5..9
  EXPECT_FALSE(AnalyzeEye(v, options).mask_pass);
}

// ---------------------------------------------------------------------------------------------
// Runs: wrap-around and tie-breaking, with U_j and L_j = -U_j set column by column.

struct RunCase {
  std::vector<float> upper;
  int start, length, center;
};

TEST(EyeRuns, CircularWrapAndTieBreaking) {
  const float h = 0.5F, q = 0.25F, x = 0.0625F;
  const std::vector<RunCase> cases = {
      {{x, h, h, q, q, x, x, x}, 1, 2, 1},  // (1,2) and (1,4) tie at 2 x 1.0: the shorter wins
      {{x, h, h, x, x, h, h, x}, 1, 2, 1},  // (1,2) and (5,2) tie: the smaller start wins
      {{h, x, x, h, h, x, x, h}, 3, 2, 3},  // (3,2) ties with the wrapping (7,2)
      {{h, x, x, x, x, x, x, h}, 7, 2, 7},  // only the wrapping run
      {{h, h, x, x, x, x, h, h}, 6, 4, 7},  // a wrapping run of 4, centre (6 + 1) mod 8
      {{h, h, h, h, h, h, h, h}, 0, 8, 3},  // the full circle
  };
  for (const RunCase& run : cases) {
    const EyeResult eye = AnalyzeEye(WindowWithColumns(run.upper, Negated(run.upper)), ColumnOptions(8));
    EXPECT_EQ(eye.run_start, run.start);
    EXPECT_EQ(eye.run_length, run.length);
    EXPECT_EQ(eye.center_column, run.center);
  }
}

// vref above every sample: U_j falls back to the maximum, which every column also holds below
// vref, so every run has opening 0 and the first, shortest run (0, 1) is the maximal one.
TEST(EyeRuns, AllRunsClosedGivesTheFirstShortestRun) {
  EyeOptions options = ColumnOptions(8);
  options.vref_v = 0.5;
  const EyeResult eye =
      AnalyzeEye(WindowWithColumns(std::vector<float>(8, 0.1F), std::vector<float>(8, -0.1F)), options);
  EXPECT_EQ(eye.window_area_mv_ps, 0.0);
  EXPECT_EQ(eye.run_start, 0);
  EXPECT_EQ(eye.run_length, 1);
  EXPECT_FALSE(eye.mask_pass);
  EXPECT_EQ(eye.eye_width_ps, 0.0);
}

// The run search skips runs that provably lose; on columns drawn from a few levels (many ties in
// openings and keys), eye-shaped or not, with N below, at and above every SIMD width, it must
// still pick the run that scoring every run in order picks.
TEST(EyeRuns, SameRunAsScoringEveryRunOnColumnsWithTies) {
  std::mt19937_64 rng(157);
  std::uniform_int_distribution<int> level(1, 5);  // U_j > 0 > L_j: never a constant window
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  int cases = 0;
  for (const int n : {1, 2, 3, 5, 7, 8, 9, 15, 16, 17, 31, 40, 157, 200}) {
    for (int trial = 0; trial < 30; ++trial) {
      const bool eye_shaped = trial % 2 == 0;
      const double centre = n * uniform(rng);
      std::vector<float> upper(n), lower(n);
      for (int j = 0; j < n; ++j) {
        // An eye: openings largest around a centre column, with level noise; or levels alone.
        const double distance = std::abs(std::remainder(j - centre, static_cast<double>(n))) / n;
        const int shape = eye_shaped ? static_cast<int>(8.0 * (0.5 - distance)) : 0;
        upper[j] = 0.0625F * static_cast<float>(shape + level(rng));
        lower[j] = -0.0625F * static_cast<float>(shape + level(rng));
      }
      const EyeOptions options = ColumnOptions(n);
      const std::vector<float> v = WindowWithColumns(upper, lower);
      const EyeResult fast = AnalyzeEye(v, options);
      const ReferenceEye reference = ReferenceAnalyze(v, options, 1, 0.0);
      SCOPED_TRACE("N " + std::to_string(n) + " trial " + std::to_string(trial));
      ASSERT_EQ(fast.run_start, reference.run_start);
      ASSERT_EQ(fast.run_length, reference.run_length);
      EXPECT_EQ(fast.window_area_mv_ps, reference.area_mv_ps);
      EXPECT_EQ(fast.center_mv, 1000.0 * reference.center_v);
      ++cases;
    }
  }
  EXPECT_EQ(cases, 14 * 30);
}

// A value equal to vref is on the upper side (U_j is the smallest value >= vref).
TEST(EyeColumns, ValueEqualToVrefCountsAsUpper) {
  std::vector<float> upper(8, 0.5F), lower(8, -0.5F);
  upper[3] = 0.0F;
  EyeAnalyzer analyzer(ColumnOptions(8));
  analyzer.Analyze(WindowWithColumns(upper, lower));
  EXPECT_EQ(analyzer.upper()[3], 0.0F);
  EXPECT_EQ(analyzer.lower()[3], -0.5F);
}

// A DDR5-4800 UI (625/3 ps): the point at t = 625 ps is exactly three UIs in, column 0, although
// fmod(625.0, 208.333...) in floating point puts it at the end of the UI (column 208).
TEST(EyeColumns, PhaseIsExactForRationalUi) {
  std::vector<float> v(1000);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = (i / 7) % 2 == 0 ? 0.1F : -0.1F;
  v[625] = 0.05F;
  EyeOptions options;
  options.dt_ps = 1.0;
  options.ui_ps = 625.0 / 3.0;
  options.vref_v = 0.0;
  EyeAnalyzer analyzer(options);
  analyzer.Analyze(v);
  EXPECT_EQ(analyzer.upper()[0], 0.05F);
  EXPECT_EQ(analyzer.upper()[208], 0.1F);
}

// ---------------------------------------------------------------------------------------------
// The fast analyzer against the reference on random windows.

struct GridCase {
  double dt_ps, ui_ps, resolution_ps, mask_width_ps;
  std::int64_t ticks_per_ps;
};

TEST(EyeReference, FastAnalyzerMatchesTheDefinitionOnRandomWindows) {
  const std::vector<GridCase> grids = {
      {10.0, 156.25, 1.0, 35.0, 4},       // the paper's setting
      {10.0, 160.0, 1.0, 35.0, 1},        // w = r
      {7.0, 100.0, 3.0, 35.0, 1},         // 2 or 3 points per segment
      {1.0, 50.0, 2.5, 10.0, 2},          // r > dt: segments without points
      {10.0, 625.0 / 3.0, 1.0, 35.0, 3},  // DDR5-4800
      {10.0, 156.25, 0.25, 35.0, 4},      // N = 625
      {2.5, 156.25, 1.0, 35.0, 4},       {10.0, 156.25, 0.1, 35.0, 20}, {10.0, 156.25, 1.5, 40.0, 4},
  };
  std::mt19937_64 rng(2024);
  std::uniform_int_distribution<std::size_t> extra_samples(0, 1500);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  int compared = 0, mask_passes = 0;
  for (const GridCase& grid : grids) {
    EyeOptions options;
    options.dt_ps = grid.dt_ps;
    options.ui_ps = grid.ui_ps;
    options.resolution_ps = grid.resolution_ps;
    options.mask_width_ps = grid.mask_width_ps;
    EyeAnalyzer analyzer(options);  // reused across lengths and thresholds
    for (int trial = 0; trial < 12; ++trial) {
      NrzSpec spec;
      spec.dt_ps = grid.dt_ps;
      spec.ui_ps = grid.ui_ps;
      spec.amplitude_v = 0.05 + 0.3 * uniform(rng);
      spec.offset_v = 0.1 * (uniform(rng) - 0.5);
      spec.tau_ps = 5.0 + 80.0 * uniform(rng);
      spec.jitter_ps = 8.0 * uniform(rng);
      spec.noise_v = 0.03 * uniform(rng);
      const auto min_samples = static_cast<std::size_t>(std::ceil(2.0 * grid.ui_ps / grid.dt_ps)) + 1;
      const std::vector<float> v = RandomNrz(min_samples + extra_samples(rng), spec, rng);
      const double vref = spec.offset_v + 0.2 * spec.amplitude_v * (uniform(rng) - 0.5);

      EyeOptions with_vref = options;
      with_vref.vref_v = vref;
      EyeAnalyzer fixed_threshold(with_vref);
      const EyeResult fast = fixed_threshold.Analyze(v);
      const ReferenceEye reference = ReferenceAnalyze(v, options, grid.ticks_per_ps, vref);
      SCOPED_TRACE("dt " + std::to_string(grid.dt_ps) + " UI " + std::to_string(grid.ui_ps) + " r " +
                   std::to_string(grid.resolution_ps) + " n " + std::to_string(v.size()));
      ASSERT_EQ(fast.n_columns, static_cast<int>(reference.upper.size()));
      for (int j = 0; j < fast.n_columns; ++j) {
        ASSERT_EQ(fixed_threshold.upper()[j], reference.upper[j]) << "column " << j;
        ASSERT_EQ(fixed_threshold.lower()[j], reference.lower[j]) << "column " << j;
      }
      EXPECT_EQ(fast.run_start, reference.run_start);
      EXPECT_EQ(fast.run_length, reference.run_length);
      EXPECT_EQ(fast.center_column, reference.center_column);
      EXPECT_DOUBLE_EQ(fast.window_area_mv_ps, reference.area_mv_ps);
      EXPECT_DOUBLE_EQ(fast.center_mv, 1000.0 * reference.center_v);
      EXPECT_DOUBLE_EQ(fast.eye_height_mv, reference.height_mv);
      EXPECT_DOUBLE_EQ(fast.eye_width_ps, reference.width_ps);
      EXPECT_EQ(fast.mask_pass, reference.mask_pass);
      mask_passes += fast.mask_pass ? 1 : 0;
      ++compared;

      // The computed threshold is step 1's, and the reused analyzer agrees with a fresh one.
      const EyeResult automatic = analyzer.Analyze(v);
      with_vref.vref_v = ComputeLevels(v).vref_v;
      const EyeResult explicit_levels = AnalyzeEye(v, with_vref);
      EXPECT_EQ(automatic.window_area_mv_ps, explicit_levels.window_area_mv_ps);
      EXPECT_EQ(automatic.vref_mv, explicit_levels.vref_mv);
    }
  }
  // The random eyes must cover both verdicts, or the comparison would not test the mask.
  EXPECT_GT(mask_passes, compared / 10);
  EXPECT_LT(mask_passes, compared - compared / 10);
}

// ---------------------------------------------------------------------------------------------
// Levels and improvement.

TEST(EyeLevels, ThresholdIsMidwayBetweenTheMeansAboveAndBelowTheMean) {
  const std::vector<float> v = {0.0F, 0.0F, 0.0F, 1.0F, 0.2F, 0.9F};
  // mean 0.35: above {1.0, 0.9} -> 0.95, below {0, 0, 0, 0.2} -> 0.05
  const LevelStats levels = ComputeLevels(v);
  EXPECT_NEAR(levels.vref_v, 0.5, 1e-7);
  EXPECT_NEAR(levels.swing_v, 0.9, 1e-7);

  std::mt19937_64 rng(3);
  const std::vector<float> nrz = RandomNrz(10000, NrzSpec{.offset_v = 0.07}, rng);
  double sum = 0.0;
  for (float value : nrz) sum += value;
  const double mean = sum / nrz.size();
  double above = 0.0, below = 0.0;
  int n_above = 0;
  for (float value : nrz) {
    if (value >= mean)
      above += value, ++n_above;
    else
      below += value;
  }
  const double expected = 0.5 * (above / n_above + below / (nrz.size() - n_above));
  EXPECT_NEAR(ComputeLevels(nrz).vref_v, expected, 1e-12);
  // The eye reports the same levels, and uses their threshold unless one is given.
  const EyeResult eye = AnalyzeEye(nrz);
  EXPECT_EQ(eye.levels.vref_v, ComputeLevels(nrz).vref_v);
  EXPECT_EQ(eye.levels.swing_v, ComputeLevels(nrz).swing_v);
  EXPECT_DOUBLE_EQ(eye.vref_mv, 1e3 * eye.levels.vref_v);
  EyeOptions given;
  given.vref_v = 0.01;
  const EyeResult with_vref = AnalyzeEye(nrz, given);
  EXPECT_DOUBLE_EQ(with_vref.vref_mv, 10.0);
  EXPECT_EQ(with_vref.levels.swing_v, eye.levels.swing_v);
}

TEST(EyeImprovement, PercentAndFloor) {
  EXPECT_DOUBLE_EQ(*ImprovementPercent(2000.0, 2500.0), 25.0);
  EXPECT_DOUBLE_EQ(*ImprovementPercent(kMinRawAreaMvPs, 0.0), -100.0);
  EXPECT_FALSE(ImprovementPercent(kMinRawAreaMvPs * 0.999, 5000.0).has_value());
  EXPECT_FALSE(ImprovementPercent(0.0, 5000.0).has_value());
  EXPECT_FALSE(ImprovementPercent(std::nan(""), 5000.0).has_value());
}

// ---------------------------------------------------------------------------------------------
// Argument validation.

void ExpectInvalid(const EyeOptions& options, const std::string& mentioning) {
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find(mentioning), std::string::npos) << error;
  try {
    EyeAnalyzer analyzer(options);
    ADD_FAILURE() << "no exception for " << mentioning;
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), error);
  }
}

TEST(EyeValidation, RejectsBadOptions) {
  std::string error;
  EXPECT_TRUE(EyeOptions{}.IsValid(&error)) << error;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EyeOptions options;
  options.dt_ps = 0.0;
  ExpectInvalid(options, "EyeOptions.dt_ps = 0 is outside [0.1, 1000] ps");
  options.dt_ps = 1001.0;
  ExpectInvalid(options, "EyeOptions.dt_ps = 1001 is outside");
  options = {};
  options.ui_ps = nan;
  ExpectInvalid(options, "EyeOptions.ui_ps = nan is outside [1, 100000] ps");
  options = {};
  options.ui_ps = 1e30;
  ExpectInvalid(options, "EyeOptions.ui_ps = 1e+30 is outside");
  options = {};
  options.resolution_ps = -1.0;
  ExpectInvalid(options, "resolution_ps");
  options = {};
  options.resolution_ps = 200.0;
  ExpectInvalid(options, "EyeOptions.resolution_ps = 200 is outside [0.01, 156.25] ps (at most EyeOptions.ui_ps)");
  options = {};
  options.mask_width_ps = 157.0;
  ExpectInvalid(options, "EyeOptions.ui_ps = 156.25 ps is narrower than EyeOptions.mask_width_ps (157 ps)");
  options = {};
  options.mask_width_ps = 0.0;
  ExpectInvalid(options, "EyeOptions.mask_width_ps must be a positive finite number");
  options = {};
  options.mask_half_height_v = 0.0;
  ExpectInvalid(options, "mask_half_height_v");
  options = {};
  options.vref_v = std::numeric_limits<double>::infinity();
  ExpectInvalid(options, "vref_v");
  options = {};
  options.ui_ps = 50.0 * std::numbers::pi;  // no common time step with the others
  options.dt_ps = std::numbers::e;
  options.resolution_ps = std::numbers::sqrt2 / 2.0;
  options.mask_width_ps = std::numbers::ln2 * 40.0;
  ExpectInvalid(options, "common time step");
  // The resolution floor, and the column bound above it.
  options = {};
  options.resolution_ps = 0.0099;
  ExpectInvalid(options, "EyeOptions.resolution_ps = 0.0099 is outside [0.01, 156.25] ps (the eye's floor");
  options.resolution_ps = 0.01;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.ui_ps = 1000.0;
  ExpectInvalid(options, "gives more than 65536 columns: the resolution must be at least 0.0152587890625 ps");
  options.resolution_ps = 1000.0 / 65536;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options = {};
  options.mask_width_ps = 1.0 / (1e9 + 1.0);  // its continued fraction needs a term above 1e9
  ExpectInvalid(options, "is not a fraction");
  // Callers name the fields as their users know them.
  options = {};
  options.ui_ps = 0.0;
  EXPECT_FALSE(options.IsValid(&error, {.dt_ps = "--dt-ps", .ui_ps = "--ui-ps"}));
  EXPECT_EQ(error, "--ui-ps = 0 is outside [1, 100000] ps");
}

TEST(EyeValidation, RefusesAWindowWhoseFoldPlanWouldNeedTooManySlots) {
  EyeOptions options;
  options.dt_ps = 9.99997;  // with the 156.25 ps UI the grid repeats only every 10^5 samples
  options.resolution_ps = 0.1;
  EyeAnalyzer analyzer(options);
  std::vector<float> window(200000);
  for (std::size_t i = 0; i < window.size(); ++i) window[i] = (i / 16) % 2 ? 0.9F : 0.1F;
  try {
    analyzer.Analyze(window);
    ADD_FAILURE() << "a 2e7-slot plan accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("interpolation slots on the 0.1 ps grid, more than 16777216"),
              std::string::npos)
        << e.what();
  }
  // The analyzer still works on a window it can fold.
  EXPECT_GT(analyzer.Analyze(std::span(window).first(20000)).window_area_mv_ps, 0.0);
}

// Copies and moves of a used analyzer (its fold plan and buffers travel with it) answer as a fresh
// analyzer does, for the window it was used on and for a window of another length.
TEST(EyeAnalyzerCopy, CopiesAnswerAsTheOriginalAndStayIndependent) {
  std::mt19937_64 rng(5);
  const std::vector<float> window = RandomNrz(4000, NrzSpec{}, rng);
  const std::vector<float> shorter(window.begin(), window.begin() + 2500);
  EyeAnalyzer original;
  const EyeResult expected = original.Analyze(window);
  const EyeResult expected_shorter = EyeAnalyzer().Analyze(shorter);
  EyeAnalyzer copy(original);
  EXPECT_EQ(copy.Analyze(shorter).window_area_mv_ps, expected_shorter.window_area_mv_ps);
  EXPECT_EQ(original.Analyze(window).window_area_mv_ps, expected.window_area_mv_ps);
  EyeAnalyzer assigned;
  assigned = original;
  EXPECT_EQ(assigned.Analyze(window).window_area_mv_ps, expected.window_area_mv_ps);
  EyeAnalyzer moved(std::move(assigned));
  EXPECT_EQ(moved.Analyze(shorter).window_area_mv_ps, expected_shorter.window_area_mv_ps);
  ASSERT_EQ(moved.upper().size(), original.upper().size());
}

TEST(EyeValidation, RejectsShortAndNonFiniteWindows) {
  EyeAnalyzer analyzer;
  // 2 UI = 312.5 ps: 32 samples span 310 ps, 33 span 320 ps.
  EXPECT_THROW(analyzer.Analyze(std::vector<float>(32, 0.1F)), std::invalid_argument);
  EXPECT_NO_THROW(analyzer.Analyze(std::vector<float>(33, 0.1F)));
  EXPECT_THROW(analyzer.Analyze(std::vector<float>{}), std::invalid_argument);
  EXPECT_THROW(analyzer.Analyze(std::vector<float>(1, 0.1F)), std::invalid_argument);
  // dt = 12.5 ps divides 2 UI: 26 samples span exactly 2 UI (enough), 25 fall short.
  EyeOptions coarse;
  coarse.dt_ps = 12.5;
  EyeAnalyzer coarse_analyzer(coarse);
  EXPECT_THROW(coarse_analyzer.Analyze(std::vector<float>(25, 0.1F)), std::invalid_argument);
  EXPECT_NO_THROW(coarse_analyzer.Analyze(std::vector<float>(26, 0.1F)));

  std::vector<float> v(100, 0.1F);
  v[57] = std::numeric_limits<float>::quiet_NaN();
  try {
    analyzer.Analyze(v);
    ADD_FAILURE() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 57"), std::string::npos) << e.what();
  }
  v[57] = -std::numeric_limits<float>::infinity();
  EXPECT_THROW(analyzer.Analyze(v), std::invalid_argument);
  v[57] = std::numeric_limits<float>::max();
  v[58] = -std::numeric_limits<float>::max();
  EXPECT_THROW(analyzer.Analyze(v), std::invalid_argument);
  EXPECT_THROW(ComputeLevels(std::vector<float>{}), std::invalid_argument);
}

}  // namespace
}  // namespace eqbench::eye
