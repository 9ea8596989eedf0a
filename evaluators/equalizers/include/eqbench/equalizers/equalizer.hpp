// The equalizers the paper tunes: DFE-4 and CTLE+DFE-4, with normalized parameters in [0,1]^d.
// Physical models, parameter maps and ranges are documented in docs/physics.md ("Equalizers").
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "eqbench/datasets/signal.hpp"
#include "eqbench/eye/eye.hpp"

namespace eqbench::equalizers {

enum class DfeMode {
  kPhysical,  // symbol-spaced taps, decisions at the eye centre, feedback held over each UI
  kPaper,     // the paper's literal sample-spaced formula d_e[n] = d_o[n] + sum t_i sgn(d_e[n-i])
};

struct DfeOptions {
  double dt_ps = kDefaultDtPs;  // sample spacing of the windows
  double ui_ps = kDdr5UiPs;     // unit interval; more than two samples, so a decision's two
                                // interpolation samples lie in the symbol being decided
  DfeMode mode = DfeMode::kPhysical;
  // W_i as fractions of the input window's swing (mean of upper level − mean of lower level):
  // normalized tap t_i maps linearly to w_i in [−W_i, +W_i], t = 0.5 is no equalization. The
  // best taps of the default dataset lie within about ±0.25, ±0.23, ±0.10, ±0.03 of the swing
  // (docs/physics.md §3): every range covers them with margin, tap 2 included (a reflection).
  std::array<double, 4> max_tap_fraction_of_swing = {0.30, 0.30, 0.15, 0.10};
  // Sampling phases per UI of the clock recovery (a phase interpolator's steps): t_c is the eye
  // centre found with columns of UI / timing_steps_per_ui (a 6-bit interpolator: 2.44 ps at
  // DDR5-6400), not the scoring eye's 1 ps. In [2, 4096].
  int timing_steps_per_ui = 64;

  // True when every field is usable; otherwise false with a one-line reason naming the field.
  bool IsValid(std::string* error) const;
};

// The decision timing and levels the physical DFE needs from its input window.
struct DecisionTiming {
  double center_ps = 0.0;  // t_c: eye centre time within the first UI, from the first sample
  double vref_v = 0.0;     // decision threshold
  double swing_v = 0.0;    // scales the tap ranges
};

// Measures DecisionTiming from a window with the true eye: t_c from analyzer.Analyze(window), vref
// the threshold that analysis used, the swing from eye::ComputeLevels. Throws what Analyze throws.
DecisionTiming MeasureDecisionTiming(std::span<const float> window_v, eye::EyeAnalyzer& analyzer);

// The options of the eye that measures a DFE's decision timing: the window's dt and UI, columns of
// UI / timing_steps_per_ui. Throws std::invalid_argument for invalid options.
eye::EyeOptions TimingEyeOptions(const DfeOptions& options);

// Throws std::invalid_argument naming `equalizer`, the parameter (name and index) and its value
// unless params01 holds exactly names.size() values, each in [0,1] (NaN is refused).
void CheckParams01(std::string_view equalizer, std::span<const double> params01,
                   std::span<const std::string_view> names);

// Throws std::invalid_argument naming `equalizer` unless out.size() == in.size() and the two
// buffers do not overlap.
void CheckBuffers(std::string_view equalizer, std::span<const float> in, std::span<const float> out);

// Throws std::invalid_argument naming `equalizer` when n samples spaced dt_ps span less than two
// UIs, (n − 1) dt < 2 UI (the eye's rule).
void CheckWindowLength(std::string_view equalizer, std::size_t n, double dt_ps, double ui_ps);

// Any equalizer: parameters in [0,1]^num_params(), float32 in, float32 out of the same length
// into a caller-provided buffer that must not overlap the input. Apply allocates nothing per
// call (scratch is owned and sized on first use). Not thread-safe; use one instance per thread.
class Equalizer {
 public:
  virtual ~Equalizer() = default;
  virtual std::string_view name() const = 0;  // "dfe4" or "ctle-dfe4"
  virtual int num_params() const = 0;         // 4 or 8
  virtual std::vector<std::string> param_names() const = 0;
  // Throws std::invalid_argument for a wrong parameter count, a parameter outside [0,1] (or NaN),
  // out.size() != in.size(), overlapping buffers, or a window shorter than two UIs.
  virtual void Apply(std::span<const float> in, std::span<const double> params01, std::span<float> out) = 0;
};

// DFE-4. Apply measures the decision timing of `in` each call (the paper mode needs only vref and
// the swing, so it skips the eye); ApplyWithTiming skips that when the caller already knows it
// (the same raw window evaluated for many parameter vectors).
class Dfe4 final : public Equalizer {
 public:
  static constexpr std::array<std::string_view, 4> kParamNames = {"t1", "t2", "t3", "t4"};

  // Throws std::invalid_argument with DfeOptions::IsValid's message for invalid options.
  explicit Dfe4(const DfeOptions& options = {});
  std::string_view name() const override { return "dfe4"; }
  int num_params() const override { return 4; }
  std::vector<std::string> param_names() const override;
  void Apply(std::span<const float> in, std::span<const double> params01, std::span<float> out) override;
  // What Apply measures on its input: the true-eye timing (physical mode), or only vref and the
  // swing (paper mode, centre 0). Throws what EyeAnalyzer::Analyze throws.
  DecisionTiming MeasureTiming(std::span<const float> in);
  // As Apply, with the given timing; also throws for a centre outside [0, UI), a non-finite
  // vref or a negative or non-finite swing.
  void ApplyWithTiming(std::span<const float> in, std::span<const double> params01, const DecisionTiming& timing,
                       std::span<float> out) const;
  // Physical tap weights (volts) w_i = (2 t_i − 1) W_i for normalized taps and a swing.
  std::array<double, 4> TapWeights(std::span<const double> params01, double swing_v) const;
  const DfeOptions& options() const { return options_; }

 private:
  DfeOptions options_;
  eye::EyeAnalyzer analyzer_;
};

// CTLE physical model (see docs/physics.md, "Equalizers"):
//   H(s) = G_dc [(1 − G_p) + G_p (1 + s/2πf_z) / (1 + s/2πf_p)].
struct CtleParams {
  double dc_gain = 1.0;       // G_dc (linear): the DC gain; the high-frequency gain is G_dc P
                              // with P = 1 − G_p + G_p f_p/f_z the peaking
  double zero_hz = 0.0;       // f_z
  double pole_hz = 0.0;       // f_p
  double peaking_weight = 0;  // G_p: weight of the peaking path of the parallel-path CTLE
};

struct CtleOptions {
  double dt_ps = kDefaultDtPs;  // sample spacing; below 50 ps so that 10 GHz is below Nyquist

  // True when every field is usable; otherwise false with a one-line reason naming the field.
  bool IsValid(std::string* error) const;
};

// The discretized CTLE, H(z) = dc_gain + highpass_gain (1 − z^-1) / (1 − pole z^-1): the flat
// path plus a high-pass that is exactly 0 at DC, so H(1) = G_dc by construction.
struct DiscreteCtle {
  double dc_gain = 1.0;        // G_dc
  double highpass_gain = 0.0;  // G_dc G_p (b0 − 1), b0 the peaking section's gain at z = ∞
  double pole = 0.0;           // in (−1, 1)
};

// The CTLE alone (discretized at dt); exposed for the magnitude-response tests.
class Ctle {
 public:
  static constexpr std::array<std::string_view, 4> kParamNames = {"G_dc", "f_z", "f_p", "G_p"};

  // Throws std::invalid_argument with CtleOptions::IsValid's message for invalid options.
  explicit Ctle(const CtleOptions& options = {});
  // 4 values in [0,1] (checked as CheckParams01 does) to the physical parameters: G_dc in
  // [0.5, 1], f_z, f_p, and G_p scaled so that the high-frequency gain G_dc P stays <= 2 (+6 dB).
  static CtleParams MapParams(std::span<const double> params01);
  // The analytic |H(j 2 pi f)| and the discretized filter's |H(e^{j 2 pi f dt})|.
  static double AnalyticMagnitude(const CtleParams& p, double f_hz);
  double DiscreteMagnitude(const CtleParams& p, double f_hz) const;
  // The bilinear transform of H(s) whose frequency warping is balanced over 0..10 GHz.
  DiscreteCtle Discretize(const CtleParams& p) const;
  // Filters a window; the input is taken as held at its first value before the window (the
  // filter starts in its steady state: a constant window comes out as float(G_dc) times it, bit
  // for bit).
  // Throws std::invalid_argument for out.size() != in.size() or overlapping buffers.
  void Apply(std::span<const float> in, const CtleParams& p, std::span<float> out) const;

 private:
  CtleOptions options_;
};

// CTLE+DFE-4: parameters G_dc, f_z, f_p, G_p, t1..t4; the CTLE first, then the DFE whose
// decision timing is measured on the CTLE output. The CTLE output and its timing are kept for
// the next calls: from the third call in a row with the same CTLE parameters on the same window
// contents (taps-only changes, as in a grid's inner loop) they are reused, which gives the same
// result bit for bit (the window is copied for the comparison only once the parameters repeat).
class CtleDfe4 final : public Equalizer {
 public:
  // Throws std::invalid_argument for invalid options or a CTLE dt different from the DFE's.
  explicit CtleDfe4(const CtleOptions& ctle = {}, const DfeOptions& dfe = {});
  std::string_view name() const override { return "ctle-dfe4"; }
  int num_params() const override { return 8; }
  std::vector<std::string> param_names() const override;
  void Apply(std::span<const float> in, std::span<const double> params01, std::span<float> out) override;

 private:
  Ctle ctle_;
  Dfe4 dfe_;
  std::vector<float> ctle_in_;  // the window the kept CTLE output was computed from, or empty
  std::vector<float> ctle_out_;
  std::array<double, 4> ctle_params01_{};
  DecisionTiming ctle_out_timing_;
};

// "dfe4" or "ctle-dfe4"; throws std::invalid_argument naming the known ones otherwise.
std::unique_ptr<Equalizer> MakeEqualizer(std::string_view name, const DfeOptions& dfe = {},
                                         const CtleOptions& ctle = {});
std::vector<std::string> EqualizerNames();

}  // namespace eqbench::equalizers
