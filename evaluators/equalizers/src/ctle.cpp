// The CTLE: a parallel-path peaking filter (docs/physics.md, "Equalizers")
//   H(s) = G_dc [(1 − G_p) + G_p (1 + s/ω_z) / (1 + s/ω_p)],  ω = 2π f,
// discretized with the bilinear transform at dt, its frequency warping balanced over 0..10 GHz.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstring>
#include <numbers>
#include <stdexcept>
#include <string>

#include "eqbench/equalizers/equalizer.hpp"

namespace eqbench::equalizers {

namespace {

// Parameter ranges: G_dc linear, f_z and f_p log-uniform (f_p >= f_z always), G_p linear up to
// the largest peaking weight that keeps the high-frequency gain G_dc P within kMaxHighFrequencyGain.
// |H| rises from G_dc at DC to G_dc P at high frequency (P the peaking): DC is never amplified, so
// the levels that frame the eye are never inflated, and the boost of the edges is at most +6 dB,
// what a 1-4 dB channel at Nyquist can use.
constexpr double kMinDcGain = 0.5;
constexpr double kMaxDcGain = 1.0;
constexpr double kMaxHighFrequencyGain = 2.0;  // +6 dB
constexpr double kMinZeroHz = 0.2e9;
constexpr double kMaxZeroHz = 2.0e9;
constexpr double kMinPoleHz = 2.0e9;
constexpr double kMaxPoleHz = 10.0e9;

// The band over which the discrete response must match the analytic one (0.25 dB, tested).
constexpr double kMatchedBandHz = 10.0e9;

constexpr double kPsToS = 1e-12;

double LogUniform(double t01, double lo, double hi) { return lo * std::pow(hi / lo, t01); }

// (tan(π f dt) / (π f dt)): how much the bilinear transform with K = 2/dt stretches frequency f.
double BilinearStretch(double f_hz, double dt_s) {
  const double x = std::numbers::pi * f_hz * dt_s;
  return std::tan(x) / x;
}

std::complex<double> DiscreteResponse(const DiscreteCtle& d, double f_hz, double dt_s) {
  const std::complex<double> z_inv = std::polar(1.0, -2.0 * std::numbers::pi * f_hz * dt_s);
  return d.dc_gain + d.highpass_gain * (1.0 - z_inv) / (1.0 - d.pole * z_inv);
}

// Gains of (1 + a² z^-2)(1 + a⁴ z^-4) = 1 + a² z^-2 + a⁴ z^-4 + a⁶ z^-6, lags 2, 4, 6.
std::array<float, 3> DelayedEvenTapGains(float a) { return {a * a, a * a * (a * a), a * a * (a * a) * (a * a)}; }

// That filter's output at sample i of d, samples before the window being 0: from sample 6 on all
// three delayed taps, summed first; before, the taps that exist, added one after another.
float DelayedEvenTaps(const float* d, std::size_t i, const std::array<float, 3>& gains) {
  if (i >= 6) return d[i] + (gains[0] * d[i - 2] + gains[1] * d[i - 4] + gains[2] * d[i - 6]);
  float e = d[i];
  for (std::size_t lag = 2; lag <= i; lag += 2) e += gains[lag / 2 - 1] * d[i - lag];
  return e;
}

CtleOptions CheckedOptions(const CtleOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("ctle: " + error);
  return options;
}

}  // namespace

bool CtleOptions::IsValid(std::string* error) const {
  const double max_dt_ps = 0.5 / kMatchedBandHz / kPsToS;
  if (!(dt_ps > 0.0 && dt_ps < max_dt_ps)) {
    *error = fmt::format(
        "the sample spacing of {} ps must be in (0, {}) ps so that the CTLE's {} GHz band lies "
        "below Nyquist",
        dt_ps, max_dt_ps, kMatchedBandHz * 1e-9);
    return false;
  }
  return true;
}

Ctle::Ctle(const CtleOptions& options) : options_(CheckedOptions(options)) {}

CtleParams Ctle::MapParams(std::span<const double> params01) {
  CheckParams01("ctle", params01, kParamNames);
  const double dc_gain = kMinDcGain + params01[0] * (kMaxDcGain - kMinDcGain);
  const double zero_hz = LogUniform(params01[1], kMinZeroHz, kMaxZeroHz);
  const double pole_hz = LogUniform(params01[2], kMinPoleHz, kMaxPoleHz);
  // P = 1 + G_p (f_p/f_z - 1) <= kMaxHighFrequencyGain / G_dc bounds the weight.
  const double ratio = pole_hz / zero_hz;
  const double max_weight = ratio > 1.0 ? std::min(1.0, (kMaxHighFrequencyGain / dc_gain - 1.0) / (ratio - 1.0)) : 1.0;
  return {.dc_gain = dc_gain, .zero_hz = zero_hz, .pole_hz = pole_hz, .peaking_weight = params01[3] * max_weight};
}

double Ctle::AnalyticMagnitude(const CtleParams& p, double f_hz) {
  const std::complex<double> peaking =
      std::complex<double>(1.0, f_hz / p.zero_hz) / std::complex<double>(1.0, f_hz / p.pole_hz);
  return std::abs(p.dc_gain * ((1.0 - p.peaking_weight) + p.peaking_weight * peaking));
}

// s = K (1 − z^-1) / (1 + z^-1) maps analog frequency K tan(π f dt) to f. K = (2/dt) / sqrt(S),
// S the stretch at the band edge, makes the mapped frequency err by at most a factor sqrt(S)
// (1.7% for the 10 GHz band at dt = 10 ps) anywhere in the band, both ways. |H| changes by at most 20 dB per
// decade (one zero, one pole), so the magnitude errs by at most 20 log10(sqrt(S)) = 0.15 dB.
// The peaking section becomes (b0 + b1 z^-1) / (1 − pole z^-1) with b0 + b1 = 1 − pole (unit DC
// gain), so G_p times it minus G_p is G_p (b0 − 1) (1 − z^-1) / (1 − pole z^-1).
DiscreteCtle Ctle::Discretize(const CtleParams& p) const {
  const double dt_s = options_.dt_ps * kPsToS;
  const double k = 2.0 / dt_s / std::sqrt(BilinearStretch(kMatchedBandHz, dt_s));
  const double kz = k / (2.0 * std::numbers::pi * p.zero_hz);
  const double kp = k / (2.0 * std::numbers::pi * p.pole_hz);
  return {.dc_gain = p.dc_gain,
          .highpass_gain = p.dc_gain * p.peaking_weight * (kz - kp) / (1.0 + kp),
          .pole = (kp - 1.0) / (kp + 1.0)};
}

double Ctle::DiscreteMagnitude(const CtleParams& p, double f_hz) const {
  return std::abs(DiscreteResponse(Discretize(p), f_hz, options_.dt_ps * kPsToS));
}

namespace {

constexpr std::size_t kBlock = 8;  // the recursion's step: h[n] depends on h[n − 8]
using Block = float __attribute__((vector_size(kBlock * sizeof(float))));

// y = G_dc x + highpass_gain h, h[n] = x[n] − x[n−1] + pole h[n−1]. The recursion is unrolled by
// eight steps, 1/(1 − p z^-1) = (1 + p z^-1)(1 + p^2 z^-2)(1 + p^4 z^-4) / (1 − p^8 z^-8), so that
// it vectorizes; every stage works on differences of x, which are exactly 0 on a constant. The
// first stage, d = (1 + p z^-1)(x[n] − x[n−1]), is one pass into `out`; the others run together
// over blocks of eight samples, where h[n] = e[n] + p^8 h[n − 8] is one chain of vector steps and
// the rest (e = (1 + p^2 z^-2)(1 + p^4 z^-4) d, then y) fits beside it. A block's y is stored one
// block late, after the next block has read the d it still needs.
// Built for AVX-512, AVX2 and the baseline, the widest the CPU has chosen at load time; ctle.cpp
// is compiled without fused multiply-adds (CMakeLists.txt), so every build rounds alike.
[[gnu::target_clones("avx512f", "avx2", "default")]] void ApplyPeakingFilter(const float* in, float* out, std::size_t n,
                                                                             float dc_gain, float highpass_gain,
                                                                             float pole) {
  const float pole8 = (pole * pole) * (pole * pole) * ((pole * pole) * (pole * pole));
  const std::array<float, 3> gains = DelayedEvenTapGains(pole);
  // d; before the window the input is held at in[0], so the differences (and h) are 0 there.
  for (std::size_t i = 0; i < std::min<std::size_t>(n, 2); ++i) out[i] = in[i] - in[0];
  for (std::size_t i = 2; i < n; ++i) out[i] = (in[i] - in[i - 1]) + pole * (in[i - 1] - in[i - 2]);

  // The first block (fewer delayed taps, no recursion yet), sample by sample.
  const std::size_t head = std::min(n, kBlock);
  Block h_before{}, y_before{};  // h and y of the block before the current one
  for (std::size_t i = 0; i < head; ++i) {
    h_before[i] = DelayedEvenTaps(out, i, gains);
    y_before[i] = dc_gain * in[i] + highpass_gain * h_before[i];
  }
  std::size_t block = kBlock;
  for (; block + kBlock <= n; block += kBlock) {
    Block d, d2, d4, d6, x;  // d[n], d[n − 2], d[n − 4], d[n − 6] and x[n] for the block's n
    std::memcpy(&d, out + block, sizeof d);
    std::memcpy(&d2, out + block - 2, sizeof d2);
    std::memcpy(&d4, out + block - 4, sizeof d4);
    std::memcpy(&d6, out + block - 6, sizeof d6);
    std::memcpy(&x, in + block, sizeof x);
    const Block h = d + (gains[0] * d2 + gains[1] * d4 + gains[2] * d6) + pole8 * h_before;
    std::memcpy(out + block - kBlock, &y_before, sizeof y_before);
    y_before = dc_gain * x + highpass_gain * h;
    h_before = h;
  }
  // The last n mod 8 samples, sample by sample, before the block before them is stored.
  std::array<float, kBlock> y_last{};
  for (std::size_t i = block; i < n; ++i) {
    const float h = DelayedEvenTaps(out, i, gains) + pole8 * h_before[i - block];
    y_last[i - block] = dc_gain * in[i] + highpass_gain * h;
  }
  std::memcpy(out + block - kBlock, &y_before, std::min(n, kBlock) * sizeof(float));
  std::copy(y_last.begin(), y_last.begin() + static_cast<std::ptrdiff_t>(n - std::min(n, block)), out + block);
}

}  // namespace

void Ctle::Apply(std::span<const float> in, const CtleParams& p, std::span<float> out) const {
  CheckBuffers("ctle", in, out);
  const std::size_t n = in.size();
  const DiscreteCtle d = Discretize(p);
  const auto dc_gain = static_cast<float>(d.dc_gain);
  if (d.highpass_gain == 0.0) {  // no peaking: a pure gain (the identity at G_dc = 1, bit for bit)
    for (std::size_t i = 0; i < n; ++i) out[i] = dc_gain * in[i];
    return;
  }
  ApplyPeakingFilter(in.data(), out.data(), n, dc_gain, static_cast<float>(d.highpass_gain),
                     static_cast<float>(d.pole));
}

}  // namespace eqbench::equalizers
