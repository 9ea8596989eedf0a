// DFE-4, two ways (docs/physics.md, "Equalizers"):
//  physical: decisions b_k = sgn(y(t_k) − vref) at t_k = t_c + k UI on the equalized signal y, and
//            the feedback sum_i w_i b_{k−i} subtracted over [t_k − UI/2, t_k + UI/2);
//  paper:    the paper's literal sample-spaced d_e[n] = d_o[n] + sum_i w_i sgn(d_e[n−i] − vref).
// Both map normalized taps t_i in [0,1] to w_i = (2 t_i − 1) W_i, W_i = fraction_i × swing.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>

#include "eqbench/equalizers/equalizer.hpp"

namespace eqbench::equalizers {

namespace {

// Largest allowed W_i: a feedback tap larger than the whole swing can only close the eye.
constexpr double kMaxTapFractionOfSwing = 1.0;
// Clock-recovery phase steps per UI: 2 is the coarsest grid with a centre; 4096 (12 bits) is beyond
// any phase interpolator and keeps the eye's column count small.
constexpr int kMinTimingSteps = 2;
constexpr int kMaxTimingSteps = 4096;

// Decision slicer of the physical DFE: every decided symbol is +1 or −1 (a value exactly at vref
// counts as +1, as the eye counts it in the upper half).
float Slice(double value_v, double vref_v) { return value_v >= vref_v ? 1.0F : -1.0F; }

// The paper's sgn(): 0 exactly at the threshold. Written as selects, which compile without
// branches: the formula is one long dependency chain, sample after sample.
float Sign(float value_v, float vref_v) { return value_v > vref_v ? 1.0F : (value_v < vref_v ? -1.0F : 0.0F); }

// Linear interpolation of `v` at fractional sample index `at`, 0 <= at <= v.size() − 1.
double SampleAt(std::span<const float> v, double at) {
  const auto below = static_cast<std::size_t>(at);
  if (below + 1 >= v.size()) return v[below];
  const double fraction = at - static_cast<double>(below);
  return v[below] + fraction * (static_cast<double>(v[below + 1]) - v[below]);
}

// Samples corrected at a time by the physical DFE: one AVX-512 vector, two AVX2 or four SSE2 ones.
constexpr std::size_t kBlock = 16;
using Block = float __attribute__((vector_size(kBlock * sizeof(float))));

// Physical DFE. Symbol k owns the samples n with t_k − UI/2 <= n dt < t_k + UI/2. Symbol −1 is the
// first that can own samples (t_c < UI); decisions of symbols whose decision time lies outside
// the window are unknown and feed back 0, so the first symbols are only partly corrected.
// Built for AVX-512, AVX2 and the baseline (the widest the CPU has, chosen at load time): the
// symbol boundaries need ceil, one instruction from SSE4.1 on, and a symbol's samples fit in a
// vector or two. dfe.cpp is compiled without fused multiply-adds, so every build rounds alike.
[[gnu::target_clones("avx512f", "avx2", "default")]] void ApplySymbolSpaced(std::span<const float> in,
                                                                            const std::array<float, 4>& w,
                                                                            const DecisionTiming& timing, double dt_ps,
                                                                            double ui_ps, std::span<float> out) {
  const double samples_per_ui = ui_ps / dt_ps;
  const double first_decision = timing.center_ps / dt_ps;  // t_0, in samples
  const double last_sample = static_cast<double>(in.size() - 1);
  std::array<float, 4> past = {0.0F, 0.0F, 0.0F, 0.0F};  // b_{k−1}, ..., b_{k−4}
  std::size_t n = 0;
  for (long k = -1; n < in.size(); ++k) {
    const double decision_at = first_decision + static_cast<double>(k) * samples_per_ui;
    const double symbol_end = std::ceil(decision_at + 0.5 * samples_per_ui);
    const std::size_t end = std::min(in.size(), static_cast<std::size_t>(std::max(symbol_end, 0.0)));
    const float feedback = w[0] * past[0] + w[1] * past[1] + w[2] * past[2] + w[3] * past[3];
    // In blocks of kBlock while they fit in the window: a block may run past the symbol's end,
    // into samples that the next symbols write again (the symbols end in increasing order).
    for (; n < end && n + kBlock <= in.size(); n += kBlock) {
      Block block;
      std::memcpy(&block, &in[n], sizeof block);
      block -= feedback;
      std::memcpy(&out[n], &block, sizeof block);
    }
    for (; n < end; ++n) out[n] = in[n] - feedback;
    n = end;
    // Decide on the equalized output: both samples around t_k are symbol k's, written just now
    // (they lie within dt of t_k, and UI/2 > dt).
    const bool decidable = decision_at >= 0.0 && decision_at <= last_sample;
    const float decision = decidable ? Slice(SampleAt(out, decision_at), timing.vref_v) : 0.0F;
    past = {decision, past[0], past[1], past[2]};
  }
}

// The paper's formula, sample by sample; signs before the window are unknown (0). The newest
// sign enters last, so the chain from one sample to the next is one multiply-add and a compare.
void ApplyPaperFormula(std::span<const float> in, const std::array<float, 4>& w, double vref_v, std::span<float> out) {
  const auto vref = static_cast<float>(vref_v);
  std::array<float, 4> past = {0.0F, 0.0F, 0.0F, 0.0F};  // sgn(d_e[n−1] − vref), ..., sgn(d_e[n−4] − vref)
  for (std::size_t n = 0; n < in.size(); ++n) {
    const float older = in[n] + w[3] * past[3] + w[2] * past[2] + w[1] * past[1];
    const float equalized = older + w[0] * past[0];
    out[n] = equalized;
    past = {Sign(equalized, vref), past[0], past[1], past[2]};
  }
}

void CheckTiming(const DecisionTiming& timing, double ui_ps) {
  if (!(timing.center_ps >= 0.0 && timing.center_ps < ui_ps))
    throw std::invalid_argument(
        fmt::format("dfe4: decision timing center_ps = {} is outside [0, UI = {})", timing.center_ps, ui_ps));
  if (!std::isfinite(timing.vref_v))
    throw std::invalid_argument(fmt::format("dfe4: decision timing vref_v = {} is not finite", timing.vref_v));
  if (!(timing.swing_v >= 0.0 && std::isfinite(timing.swing_v)))
    throw std::invalid_argument(
        fmt::format("dfe4: decision timing swing_v = {} must be finite and >= 0", timing.swing_v));
}

}  // namespace

eye::EyeOptions TimingEyeOptions(const DfeOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("dfe4: " + error);
  eye::EyeOptions eye;
  eye.dt_ps = options.dt_ps;
  eye.ui_ps = options.ui_ps;
  eye.resolution_ps = options.ui_ps / options.timing_steps_per_ui;
  return eye;
}

bool DfeOptions::IsValid(std::string* error) const {
  if (!(dt_ps > 0.0 && std::isfinite(dt_ps))) {
    *error = fmt::format("the sample spacing of {} ps must be positive and finite", dt_ps);
    return false;
  }
  if (!(ui_ps > 2.0 * dt_ps && std::isfinite(ui_ps))) {
    *error = fmt::format("the UI of {} ps must be finite and span more than two samples (2 x {} ps)", ui_ps, dt_ps);
    return false;
  }
  if (!(timing_steps_per_ui >= kMinTimingSteps && timing_steps_per_ui <= kMaxTimingSteps)) {
    *error = fmt::format("timing_steps_per_ui = {} is outside [{}, {}]", timing_steps_per_ui, kMinTimingSteps,
                         kMaxTimingSteps);
    return false;
  }
  for (std::size_t i = 0; i < max_tap_fraction_of_swing.size(); ++i) {
    const double fraction = max_tap_fraction_of_swing[i];
    if (!(fraction >= 0.0 && fraction <= kMaxTapFractionOfSwing)) {
      *error =
          fmt::format("max_tap_fraction_of_swing[{}] = {} is outside [0, {}]", i, fraction, kMaxTapFractionOfSwing);
      return false;
    }
  }
  return true;
}

DecisionTiming MeasureDecisionTiming(std::span<const float> window_v, eye::EyeAnalyzer& analyzer) {
  const eye::EyeResult eye = analyzer.Analyze(window_v);
  // The eye's own threshold, in volts exactly as it used it (not back from millivolts).
  return {.center_ps = eye.center_ps,
          .vref_v = analyzer.options().vref_v.value_or(eye.levels.vref_v),
          .swing_v = eye.levels.swing_v};
}

Dfe4::Dfe4(const DfeOptions& options) : options_(options), analyzer_(TimingEyeOptions(options)) {}

std::vector<std::string> Dfe4::param_names() const { return {kParamNames.begin(), kParamNames.end()}; }

std::array<double, 4> Dfe4::TapWeights(std::span<const double> params01, double swing_v) const {
  CheckParams01(name(), params01, kParamNames);
  std::array<double, 4> weights{};
  for (std::size_t i = 0; i < weights.size(); ++i)
    weights[i] = (2.0 * params01[i] - 1.0) * options_.max_tap_fraction_of_swing[i] * swing_v;
  return weights;
}

DecisionTiming Dfe4::MeasureTiming(std::span<const float> in) {
  if (options_.mode == DfeMode::kPaper) {
    const eye::LevelStats levels = eye::ComputeLevels(in);
    return {.center_ps = 0.0, .vref_v = levels.vref_v, .swing_v = levels.swing_v};
  }
  return MeasureDecisionTiming(in, analyzer_);
}

void Dfe4::Apply(std::span<const float> in, std::span<const double> params01, std::span<float> out) {
  CheckParams01(name(), params01, kParamNames);
  CheckBuffers(name(), in, out);
  CheckWindowLength(name(), in.size(), options_.dt_ps, options_.ui_ps);
  ApplyWithTiming(in, params01, MeasureTiming(in), out);
}

void Dfe4::ApplyWithTiming(std::span<const float> in, std::span<const double> params01, const DecisionTiming& timing,
                           std::span<float> out) const {
  CheckBuffers(name(), in, out);
  CheckWindowLength(name(), in.size(), options_.dt_ps, options_.ui_ps);
  CheckTiming(timing, options_.ui_ps);
  const std::array<double, 4> weights = TapWeights(params01, timing.swing_v);
  const std::array<float, 4> w = {static_cast<float>(weights[0]), static_cast<float>(weights[1]),
                                  static_cast<float>(weights[2]), static_cast<float>(weights[3])};
  if (options_.mode == DfeMode::kPaper) {
    ApplyPaperFormula(in, w, timing.vref_v, out);
  } else {
    ApplySymbolSpaced(in, w, timing, options_.dt_ps, options_.ui_ps, out);
  }
}

}  // namespace eqbench::equalizers
