// CTLE: the discrete magnitude against the analytic one, exact DC gain, the filter against its own
// difference equation, the steady-state start, G_p = 0 as a pure gain; CTLE+DFE-4 on top of it.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "eqbench/equalizers/equalizer.hpp"

namespace eqbench::equalizers {

// Defined in dfe_test.cpp: expects `call` to throw std::invalid_argument with a one-line message
// containing `needle`.
void ExpectInvalid(const std::function<void()>& call, const std::string& needle);

namespace {

constexpr double kBandHz = 10e9;
constexpr double kMaxMagnitudeErrorDb = 0.25;

// Every combination of {0, 0.25, 0.5, 0.75, 1} over the four CTLE parameters: the corners of
// [0,1]^4 and the inside.
std::vector<std::array<double, 4>> CtleGrid() {
  constexpr std::array<double, 5> kLevels = {0.0, 0.25, 0.5, 0.75, 1.0};
  std::vector<std::array<double, 4>> grid;
  for (double a : kLevels)
    for (double b : kLevels)
      for (double c : kLevels)
        for (double d : kLevels) grid.push_back({a, b, c, d});
  return grid;
}

// A lossy NRZ window: random bits held for a UI each (15.625 samples: the symbol of sample n is
// floor(n dt / UI)) through a first-order low-pass with a 60 ps time constant.
std::vector<float> LossyNrz(std::uint32_t seed, std::size_t samples = kWindowSamples) {
  std::mt19937 rng(seed);
  std::vector<float> v(samples);
  const double decay = std::exp(-kDefaultDtPs / 60.0);
  double level = 0.0;
  long symbol = -1;
  double bit = 0.0;
  for (std::size_t n = 0; n < samples; ++n) {
    const auto now = static_cast<long>(static_cast<double>(n) * kDefaultDtPs / kDdr5UiPs);
    if (now != symbol) {
      symbol = now;
      bit = (rng() >> 31) != 0 ? 0.25 : -0.25;
    }
    level = decay * level + (1.0 - decay) * bit;
    v[n] = static_cast<float>(level);
  }
  return v;
}

// The filter's difference equation in double, started in its steady state for the first sample
// (the high-pass part is 0 on a constant).
std::vector<double> DirectRecursion(const DiscreteCtle& d, std::span<const float> in) {
  std::vector<double> out(in.size());
  double previous_in = in[0];
  double highpass = 0.0;
  for (std::size_t n = 0; n < in.size(); ++n) {
    highpass = (in[n] - previous_in) + d.pole * highpass;
    previous_in = in[n];
    out[n] = d.dc_gain * in[n] + d.highpass_gain * highpass;
  }
  return out;
}

double Peaking(const CtleParams& p) { return (1.0 - p.peaking_weight) + p.peaking_weight * p.pole_hz / p.zero_hz; }

TEST(Ctle, MapsTheUnitCubeOntoTheDocumentedRanges) {
  const CtleParams low = Ctle::MapParams(std::array{0.0, 0.0, 0.0, 0.0});
  const CtleParams high = Ctle::MapParams(std::array{1.0, 1.0, 1.0, 1.0});
  EXPECT_DOUBLE_EQ(low.zero_hz, 0.2e9);
  EXPECT_DOUBLE_EQ(high.zero_hz, 2e9);
  EXPECT_DOUBLE_EQ(low.pole_hz, 2e9);
  EXPECT_DOUBLE_EQ(high.pole_hz, 10e9);
  EXPECT_EQ(low.peaking_weight, 0.0);
  EXPECT_DOUBLE_EQ(low.dc_gain, 0.5);
  EXPECT_DOUBLE_EQ(high.dc_gain, 1.0);
  // f_p / f_z = 5 at the top corner: the full weight would peak by 5x, so it is cut to 1/4 (P = 2).
  EXPECT_DOUBLE_EQ(high.peaking_weight, 0.25);
  EXPECT_DOUBLE_EQ(Peaking(high), 2.0);
  // Where the bound does not bite the weight is p_4 itself: G_dc = 0.5 and f_p / f_z = 2.24 allow P = 4.
  const CtleParams mild = Ctle::MapParams(std::array{0.0, 1.0, 0.5, 0.6});
  EXPECT_NEAR(mild.peaking_weight, 0.6, 1e-12);
  const CtleParams middle = Ctle::MapParams(std::array{0.5, 0.5, 0.5, 0.5});
  EXPECT_NEAR(middle.zero_hz, std::sqrt(0.2e9 * 2e9), 1.0);  // log-uniform
  EXPECT_DOUBLE_EQ(middle.dc_gain, 0.75);
  for (const auto& p01 : CtleGrid()) {
    const CtleParams p = Ctle::MapParams(p01);
    EXPECT_LE(p.zero_hz, p.pole_hz);
    // |H| rises from exactly G_dc at DC to G_dc P at high frequency, never above 2 (+6 dB).
    EXPECT_NEAR(Ctle::AnalyticMagnitude(p, 0.0), 0.5 + 0.5 * p01[0], 1e-12);
    const double high_frequency = p.dc_gain * Peaking(p);
    EXPECT_LE(high_frequency, 2.0 * (1.0 + 1e-12));
    EXPECT_NEAR(Ctle::AnalyticMagnitude(p, 1e15), high_frequency, 1e-4 * high_frequency);
    for (double f = 0.0; f <= 50e9; f += 1e9) EXPECT_LE(Ctle::AnalyticMagnitude(p, f), high_frequency * (1.0 + 1e-12));
  }
}

TEST(Ctle, DiscreteMagnitudeStaysWithinAQuarterDecibelOfTheAnalyticUpTo10GHz) {
  const Ctle ctle;
  double worst_db = 0.0;
  for (const auto& p01 : CtleGrid()) {
    const CtleParams p = Ctle::MapParams(p01);
    for (double f = 0.0; f <= kBandHz; f += 25e6) {
      const double error_db = 20.0 * std::log10(ctle.DiscreteMagnitude(p, f) / Ctle::AnalyticMagnitude(p, f));
      ASSERT_LE(std::abs(error_db), kMaxMagnitudeErrorDb) << "f = " << f << " Hz";
      worst_db = std::max(worst_db, std::abs(error_db));
    }
  }
  // The documented bound of the balanced bilinear transform: 10 log10(tan(pi f dt)/(pi f dt)) at 10 GHz.
  const double x = std::numbers::pi * kBandHz * kDefaultDtPs * 1e-12;
  EXPECT_LE(worst_db, 10.0 * std::log10(std::tan(x) / x) + 1e-9);
}

TEST(Ctle, DcGainIsExact) {
  const Ctle ctle;
  for (const auto& p01 : CtleGrid()) {
    const CtleParams p = Ctle::MapParams(p01);
    const DiscreteCtle d = ctle.Discretize(p);
    EXPECT_NEAR(ctle.DiscreteMagnitude(p, 0.0), p.dc_gain, 1e-12 * p.dc_gain);
    // The sum of the impulse response: G_dc + highpass_gain (1 + sum_{n>=1} (pole − 1) pole^(n−1)).
    double impulse_sum = d.dc_gain + d.highpass_gain;
    double tail = d.highpass_gain * (d.pole - 1.0);
    for (int n = 1; n < 20000 && tail != 0.0; ++n, tail *= d.pole) impulse_sum += tail;
    EXPECT_NEAR(impulse_sum, p.dc_gain, 1e-9 * p.dc_gain);
  }
}

// In float32 the settled value is float(G_dc) times the input exactly: the peaking path works on
// differences, which vanish on a constant.
TEST(Ctle, StepResponseSettlesToTheDcGainExactly) {
  const Ctle ctle;
  std::vector<float> step(4000, 0.0F);
  std::fill(step.begin() + 100, step.end(), 1.0F);
  std::vector<float> out(step.size());
  for (const auto& p01 : CtleGrid()) {
    const CtleParams p = Ctle::MapParams(p01);
    ctle.Apply(step, p, out);
    EXPECT_EQ(out.back(), static_cast<float>(p.dc_gain));
  }
}

TEST(Ctle, StartsInItsSteadyStateSoAConstantWindowStaysConstant) {
  const Ctle ctle;
  const std::vector<float> in(500, 0.7F);
  std::vector<float> out(in.size());
  for (const auto& p01 : CtleGrid()) {
    const CtleParams p = Ctle::MapParams(p01);
    ctle.Apply(in, p, out);
    for (std::size_t n = 0; n < in.size(); ++n) ASSERT_EQ(out[n], static_cast<float>(p.dc_gain) * 0.7F) << n;
  }
}

// The unrolled, vectorized evaluation against the plain difference equation, on a window and on windows
// shorter than the look-ahead.
TEST(Ctle, MatchesItsDifferenceEquation) {
  const Ctle ctle;
  for (const std::size_t samples : {std::size_t{3}, std::size_t{9}, kWindowSamples}) {
    const std::vector<float> in = LossyNrz(4, samples);
    std::vector<float> out(in.size());
    for (const auto& p01 : CtleGrid()) {
      const CtleParams p = Ctle::MapParams(p01);
      ctle.Apply(in, p, out);
      const std::vector<double> expected = DirectRecursion(ctle.Discretize(p), in);
      for (std::size_t n = 0; n < in.size(); ++n) ASSERT_NEAR(out[n], expected[n], 2e-5) << "sample " << n;
    }
  }
}

TEST(Ctle, WithoutPeakingIsAPureGain) {
  const Ctle ctle;
  const std::vector<float> in = LossyNrz(9);
  std::vector<float> out(in.size());
  for (const double g01 : {0.0, 0.3, 1.0}) {
    const CtleParams p = Ctle::MapParams(std::array{g01, 0.4, 0.6, 0.0});
    ctle.Apply(in, p, out);
    const auto gain = static_cast<float>(p.dc_gain);
    for (std::size_t n = 0; n < in.size(); ++n) ASSERT_EQ(out[n], gain * in[n]);
  }
  ctle.Apply(in, Ctle::MapParams(std::array{1.0, 0.4, 0.6, 0.0}), out);
  EXPECT_EQ(std::memcmp(in.data(), out.data(), in.size() * sizeof(float)), 0);  // the identity
}

TEST(Ctle, RefusesBadOptionsParametersAndBuffers) {
  ExpectInvalid([] { Ctle bad(CtleOptions{.dt_ps = 60.0}); }, "sample spacing of 60 ps");
  ExpectInvalid(
      [] {
        Ctle::MapParams(std::array{0.5, std::nan(""), 0.5, 0.5});
      },
      "ctle: parameter f_z (index 1) = nan");
  ExpectInvalid(
      [] {
        Ctle::MapParams(std::array{0.5, 0.5, 0.5});
      },
      "expected 4 parameters (G_dc, f_z, f_p, G_p), got 3");
  const Ctle ctle;
  std::vector<float> buffer(100, 0.0F);
  ExpectInvalid([&] { ctle.Apply(std::span<const float>(buffer).first(50), {}, std::span<float>(buffer).first(40)); },
                "the output has 40 samples, the input 50");
  ExpectInvalid([&] { ctle.Apply(std::span<const float>(buffer).first(60), {}, std::span<float>(buffer).last(60)); },
                "overlaps");
}

// CTLE+DFE-4 with the identity CTLE (G_dc = 1, G_p = 0) is DFE-4, bit for bit.
TEST(CtleDfe4, WithTheIdentityCtleIsTheDfe) {
  const std::vector<float> in = LossyNrz(2);
  CtleDfe4 ctle_dfe;
  Dfe4 dfe;
  std::vector<float> cascade(in.size());
  std::vector<float> alone(in.size());
  ctle_dfe.Apply(in, std::array{1.0, 0.3, 0.8, 0.0, 0.9, 0.4, 0.6, 0.5}, cascade);
  dfe.Apply(in, std::array{0.9, 0.4, 0.6, 0.5}, alone);
  EXPECT_EQ(std::memcmp(cascade.data(), alone.data(), in.size() * sizeof(float)), 0);
}

// The DFE runs on the CTLE output with the timing measured there.
TEST(CtleDfe4, RunsTheDfeOnTheCtleOutputWithItsOwnTiming) {
  const std::vector<float> in = LossyNrz(6);
  const std::array<double, 8> params = {0.7, 0.2, 0.5, 0.6, 0.8, 0.45, 0.55, 0.5};
  CtleDfe4 ctle_dfe;
  std::vector<float> cascade(in.size());
  ctle_dfe.Apply(in, params, cascade);

  const Ctle ctle;
  std::vector<float> ctle_out(in.size());
  ctle.Apply(in, Ctle::MapParams(std::span(params).first<4>()), ctle_out);
  eye::EyeAnalyzer analyzer(TimingEyeOptions(DfeOptions{}));
  const DecisionTiming timing = MeasureDecisionTiming(ctle_out, analyzer);
  std::vector<float> expected(in.size());
  Dfe4().ApplyWithTiming(ctle_out, std::span(params).last<4>(), timing, expected);
  EXPECT_EQ(std::memcmp(cascade.data(), expected.data(), in.size() * sizeof(float)), 0);
}

// The kept CTLE output is reused only for the same window contents and CTLE parameters (from the
// third call in a row with them on): every call matches a fresh equalizer bit for bit.
TEST(CtleDfe4, ReusingTheKeptCtleOutputNeverChangesTheResult) {
  std::vector<float> window = LossyNrz(8);
  CtleDfe4 reused;
  const std::array<double, 8> first = {0.7, 0.2, 0.5, 0.6, 0.8, 0.45, 0.55, 0.5};
  const std::array<double, 8> taps = {0.7, 0.2, 0.5, 0.6, 0.2, 0.45, 0.55, 0.9};
  const std::array<double, 8> more_taps = {0.7, 0.2, 0.5, 0.6, 0.3, 0.65, 0.35, 0.1};
  const std::array<double, 8> other_ctle = {0.7, 0.2, 0.5, 0.9, 0.2, 0.45, 0.55, 0.9};  // G_p
  struct Call {
    std::array<double, 8> params;
    bool new_contents;  // change the window (same buffer) before the call
  };
  const std::vector<Call> calls = {
      {first, false},      {taps, false},  {more_taps, false},  // the third reuses the kept output
      {more_taps, true},   {first, false}, {taps, false},       // new contents: recomputed, then reused
      {other_ctle, false},
  };
  std::vector<float> out(window.size());
  std::vector<float> fresh_out(window.size());
  for (std::size_t i = 0; i < calls.size(); ++i) {
    if (calls[i].new_contents) window[5000] += 0.01F;
    reused.Apply(window, calls[i].params, out);
    CtleDfe4().Apply(window, calls[i].params, fresh_out);
    ASSERT_EQ(std::memcmp(out.data(), fresh_out.data(), out.size() * sizeof(float)), 0) << "call " << i;
  }
}

TEST(CtleDfe4, NamesItsParametersInErrors) {
  const std::vector<float> in = LossyNrz(1);
  std::vector<float> out(in.size());
  CtleDfe4 ctle_dfe;
  ExpectInvalid(
      [&] {
        ctle_dfe.Apply(in, std::array{0.5, 0.5, 0.5, 0.5}, out);
      },
      "ctle-dfe4: expected 8 parameters (G_dc, f_z, f_p, G_p, t1, t2, t3, t4), got 4");
  ExpectInvalid(
      [&] {
        ctle_dfe.Apply(in, std::array{0.5, 0.5, 0.5, 0.5, 0.5, 2.0, 0.5, 0.5}, out);
      },
      "ctle-dfe4: parameter t2 (index 5) = 2 is outside [0, 1]");
  ExpectInvalid(
      [&] {
        ctle_dfe.Apply(in, std::array{0.5, 0.5, 0.5, -1.0, 0.5, 0.5, 0.5, 0.5}, out);
      },
      "parameter G_p (index 3) = -1");
  ExpectInvalid([] { CtleDfe4 bad(CtleOptions{.dt_ps = 5.0}, DfeOptions{}); }, "differs from the DFE's dt_ps = 10");
}

}  // namespace
}  // namespace eqbench::equalizers
