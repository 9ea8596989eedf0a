// DFE-4: identity at t = 0.5, cancellation of a known post-cursor, causality, the decision
// timing and start-up rule, the paper's formula, and parameter validation.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "eqbench/equalizers/equalizer.hpp"
#include "eqbench/eye/eye.hpp"

namespace eqbench::equalizers {

// Expects `call` to throw std::invalid_argument with a one-line message containing `needle`.
// Shared with ctle_test.cpp (one test binary).
void ExpectInvalid(const std::function<void()>& call, const std::string& needle) {
  try {
    call();
    ADD_FAILURE() << "no exception; expected one mentioning '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "not one line: " << e.what();
  }
}

namespace {

constexpr double kDtPs = kDefaultDtPs;
constexpr double kUiPs = kDdr5UiPs;
constexpr std::size_t kSamples = kWindowSamples;

// Bits ±1 of symbols −2, −1, 0, 1, ...: symbol k spans [k UI, (k+1) UI) of window time.
std::vector<int> RandomBits(std::size_t symbols, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<int> bits(symbols);
  for (int& b : bits) b = (rng() >> 31) != 0 ? 1 : -1;
  return bits;
}

// The ±1 NRZ of `bits` (bits[0] is symbol −2) with linear edges of `edge_ps` centred on k UI.
double Nrz(const std::vector<int>& bits, double t_ps, double edge_ps) {
  const auto k = static_cast<long>(std::floor(t_ps / kUiPs));
  const auto bit = [&](long symbol) { return static_cast<double>(bits.at(static_cast<std::size_t>(symbol + 2))); };
  const double into = t_ps - static_cast<double>(k) * kUiPs;
  if (into < 0.5 * edge_ps) return bit(k - 1) + (bit(k) - bit(k - 1)) * (0.5 + into / edge_ps);
  if (into > kUiPs - 0.5 * edge_ps) return bit(k) + (bit(k + 1) - bit(k)) * (into - kUiPs + 0.5 * edge_ps) / edge_ps;
  return bit(k);
}

// A symbol-spaced pulse response: main cursor `main_v`, one post-cursor `post_v`, around `offset_v`.
struct PostCursorChannel {
  double main_v = 0.2;
  double post_v = 0.05;
  double offset_v = 0.6;
  double edge_ps = 40.0;
};

std::vector<float> PostCursorWindow(const std::vector<int>& bits, const PostCursorChannel& channel) {
  std::vector<float> v(kSamples);
  for (std::size_t n = 0; n < kSamples; ++n) {
    const double t = static_cast<double>(n) * kDtPs;
    v[n] = static_cast<float>(channel.offset_v + channel.main_v * Nrz(bits, t, channel.edge_ps) +
                              channel.post_v * Nrz(bits, t - kUiPs, channel.edge_ps));
  }
  return v;
}

constexpr auto kSymbolsWithMargin = static_cast<std::size_t>(kSamples * kDtPs / kUiPs) + 4;

// A noisy ISI window: random bits, a post-cursor and Gaussian noise.
std::vector<float> NoisyWindow(std::uint32_t seed) {
  std::vector<float> v = PostCursorWindow(RandomBits(kSymbolsWithMargin, seed), {});
  std::mt19937 rng(seed + 1);
  std::normal_distribution<float> noise(0.0F, 0.01F);
  for (float& x : v) x += noise(rng);
  return v;
}

DecisionTiming TimingAtCentre(std::span<const float> v, double center_ps) {
  const eye::LevelStats levels = eye::ComputeLevels(v);
  return {.center_ps = center_ps, .vref_v = levels.vref_v, .swing_v = levels.swing_v};
}

// The normalized tap that gives weight w_v on tap `index` for a swing.
double TapFor(double w_v, double swing_v, std::size_t index) {
  return 0.5 + w_v / (2.0 * DfeOptions{}.max_tap_fraction_of_swing[index] * swing_v);
}

bool BitIdentical(std::span<const float> a, std::span<const float> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size_bytes()) == 0;
}

TEST(Dfe4, HalfTapsAreTheIdentityBitForBit) {
  const std::vector<float> in = NoisyWindow(7);
  const std::array<double, 4> half = {0.5, 0.5, 0.5, 0.5};
  for (const DfeMode mode : {DfeMode::kPhysical, DfeMode::kPaper}) {
    Dfe4 dfe(DfeOptions{.mode = mode});
    std::vector<float> out(in.size());
    dfe.ApplyWithTiming(in, half, TimingAtCentre(in, 61.3), out);
    EXPECT_TRUE(BitIdentical(in, out));
    dfe.Apply(in, half, out);
    EXPECT_TRUE(BitIdentical(in, out));
  }
}

TEST(Dfe4, TapWeightsSpanPlusMinusTheirFractionOfTheSwing) {
  const Dfe4 dfe;
  const double swing = 0.4;
  const std::array<double, 4> w = dfe.TapWeights(std::array{0.0, 1.0, 0.5, 0.75}, swing);
  const auto& fraction = dfe.options().max_tap_fraction_of_swing;
  EXPECT_DOUBLE_EQ(w[0], -fraction[0] * swing);
  EXPECT_DOUBLE_EQ(w[1], fraction[1] * swing);
  EXPECT_EQ(w[2], 0.0);
  EXPECT_DOUBLE_EQ(w[3], 0.5 * fraction[3] * swing);
}

// Symbol k owns [t_k − UI/2, t_k + UI/2) and feeds back sum_i w_i b_{k−i}; decisions of symbols
// whose t_k precedes the window are 0. On a constant input above vref every decision is +1, so
// the output steps down by w_1, w_1 + w_2, ... from symbol 1 on, exactly at the symbol borders.
TEST(Dfe4Physical, FeedbackStepsAtTheSymbolBordersAfterTheStartUp) {
  const std::vector<float> in(2000, 0.5F);
  const std::array<double, 4> w = {0.08, 0.04, 0.02, 0.01};
  const double swing = 1.0;
  std::array<double, 4> taps{};
  for (std::size_t i = 0; i < 4; ++i) taps[i] = TapFor(w[i], swing, i);
  const Dfe4 dfe;
  for (const double center_ps : {0.0, 3.7, 78.125, 100.0, 155.9}) {
    std::vector<float> out(in.size());
    dfe.ApplyWithTiming(in, taps, {.center_ps = center_ps, .vref_v = 0.0, .swing_v = swing}, out);
    for (std::size_t n = 0; n < in.size(); ++n) {
      const double t = static_cast<double>(n) * kDtPs;
      const auto symbol = static_cast<long>(std::floor((t - center_ps) / kUiPs + 0.5));
      double expected = 0.5;
      for (long i = 1; i <= 4; ++i) expected -= (symbol - i >= 0) ? w[i - 1] : 0.0;
      ASSERT_NEAR(out[n], expected, 1e-6) << "sample " << n << ", centre " << center_ps << " ps";
    }
  }
}

TEST(Dfe4Physical, CancelsAKnownPostCursor) {
  const PostCursorChannel channel;
  const std::vector<int> bits = RandomBits(kSymbolsWithMargin, 11);
  const std::vector<float> in = PostCursorWindow(bits, channel);
  const DecisionTiming timing = TimingAtCentre(in, 0.5 * kUiPs);  // the data eye's centre, by construction
  const double t1 = TapFor(channel.post_v, timing.swing_v, 0);
  const Dfe4 dfe;
  std::vector<float> out(in.size());
  dfe.ApplyWithTiming(in, std::array{t1, 0.5, 0.5, 0.5}, timing, out);

  // From symbol 1 on (symbol 0's feedback needs b_{−1}, before the window), the flat part of every
  // symbol is the main cursor alone.
  int checked = 0;
  for (std::size_t n = 0; n < in.size(); ++n) {
    const double t = static_cast<double>(n) * kDtPs;
    const auto k = static_cast<long>(std::floor(t / kUiPs));
    const double into = t - static_cast<double>(k) * kUiPs;
    if (k < 1 || into < channel.edge_ps || into > kUiPs - channel.edge_ps) continue;
    const double ideal = channel.offset_v + channel.main_v * bits[static_cast<std::size_t>(k + 2)];
    ASSERT_NEAR(out[n], ideal, 1e-5) << "sample " << n;
    ++checked;
  }
  EXPECT_GT(checked, 3000);

  std::vector<float> wrong_sign(in.size());
  dfe.ApplyWithTiming(in, std::array{1.0 - t1, 0.5, 0.5, 0.5}, timing, wrong_sign);
  const double raw_area = eye::AnalyzeEye(in).window_area_mv_ps;
  const double equalized_area = eye::AnalyzeEye(out).window_area_mv_ps;
  const double wrong_area = eye::AnalyzeEye(wrong_sign).window_area_mv_ps;
  // Raw inner levels ±(main − post), cancelled ±main, wrong sign ±(main − 2 post): +33% and −33%
  // in height, less where the start-up symbols (at most 1.5 UI uncorrected) set the eye.
  EXPECT_GT(equalized_area, 1.15 * raw_area);
  EXPECT_LT(wrong_area, 0.8 * raw_area);
}

// Output before time T depends on the input before T only: the feedback of symbol k uses decisions
// made at t_{k−1} <= t_k − UI, and a decision reads the samples within dt of its instant.
TEST(Dfe4Physical, DecisionsUseOnlyPastSymbols) {
  const std::vector<float> in = NoisyWindow(21);
  const DecisionTiming timing = TimingAtCentre(in, 70.0);
  const std::array<double, 4> taps = {0.95, 0.2, 0.7, 0.35};
  const Dfe4 dfe;
  std::vector<float> reference(in.size());
  dfe.ApplyWithTiming(in, taps, timing, reference);
  for (const double cut_ps : {500.0, 1234.5, 7070.0, 50003.0, 99000.0}) {
    std::vector<float> changed = in;
    for (std::size_t n = 0; n < changed.size(); ++n) {
      if (static_cast<double>(n) * kDtPs >= cut_ps) changed[n] = 2.0F * static_cast<float>(timing.vref_v) - in[n];
    }
    std::vector<float> out(in.size());
    dfe.ApplyWithTiming(changed, taps, timing, out);
    bool differs_after = false;
    for (std::size_t n = 0; n < in.size(); ++n) {
      const double t = static_cast<double>(n) * kDtPs;
      if (t < cut_ps) {
        ASSERT_EQ(out[n], reference[n]) << "sample " << n << " before the change at " << cut_ps << " ps";
      } else {
        differs_after = differs_after || out[n] != reference[n];
      }
    }
    EXPECT_TRUE(differs_after);
  }
}

// The physical DFE as its definition reads, one sample at a time, in the arithmetic the
// implementation promises (float feedback sums left to right, float corrections, the decision's
// interpolation in double): the fast form must give the same bits.
std::vector<float> PhysicalDfeByDefinition(std::span<const float> in, const std::array<float, 4>& w,
                                           const DecisionTiming& timing, double dt_ps, double ui_ps) {
  std::vector<float> out(in.size());
  const double samples_per_ui = ui_ps / dt_ps;
  std::array<float, 4> past = {0.0F, 0.0F, 0.0F, 0.0F};
  std::size_t n = 0;
  for (long k = -1; n < in.size(); ++k) {
    const double decision_at = timing.center_ps / dt_ps + static_cast<double>(k) * samples_per_ui;
    const double end = std::ceil(decision_at + 0.5 * samples_per_ui);
    const float feedback = w[0] * past[0] + w[1] * past[1] + w[2] * past[2] + w[3] * past[3];
    for (; n < in.size() && static_cast<double>(n) < end; ++n) out[n] = in[n] - feedback;
    float decision = 0.0F;
    if (decision_at >= 0.0 && decision_at <= static_cast<double>(in.size() - 1)) {
      const auto below = static_cast<std::size_t>(decision_at);
      const double left = out[below];
      const double right = below + 1 < in.size() ? out[below + 1] : out[below];
      const double value = left + (decision_at - static_cast<double>(below)) * (right - left);
      decision = value >= timing.vref_v ? 1.0F : -1.0F;
    }
    past = {decision, past[0], past[1], past[2]};
  }
  return out;
}

TEST(Dfe4Physical, GivesTheBitsOfADirectTranscriptionOfItsDefinition) {
  struct Case {
    double dt_ps, ui_ps, center_ps;
    std::size_t samples;
    std::uint32_t seed;
  };
  const std::vector<Case> cases = {{kDtPs, kUiPs, 70.0, kSamples, 31},  {kDtPs, kUiPs, 0.0, kSamples, 32},
                                   {kDtPs, kUiPs, 155.0, kSamples, 33}, {kDtPs, kUiPs, 101.3, 777, 34},
                                   {kDtPs, 50.0, 30.0, 5000, 35},       {kDtPs, 100.0, 99.9, 3001, 36},
                                   {5.0, kUiPs, 40.0, 4000, 37}};
  for (const Case& c : cases) {
    std::vector<float> in = NoisyWindow(c.seed);
    in.resize(c.samples);
    const eye::LevelStats levels = eye::ComputeLevels(in);
    const DecisionTiming timing = {.center_ps = c.center_ps, .vref_v = levels.vref_v, .swing_v = levels.swing_v};
    const Dfe4 dfe(DfeOptions{.dt_ps = c.dt_ps, .ui_ps = c.ui_ps});
    std::mt19937 rng(c.seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int draw = 0; draw < 20; ++draw) {
      const std::array<double, 4> taps = {unit(rng), unit(rng), unit(rng), unit(rng)};
      const std::array<double, 4> weights = dfe.TapWeights(taps, timing.swing_v);
      const std::array<float, 4> w = {static_cast<float>(weights[0]), static_cast<float>(weights[1]),
                                      static_cast<float>(weights[2]), static_cast<float>(weights[3])};
      std::vector<float> out(in.size());
      dfe.ApplyWithTiming(in, taps, timing, out);
      ASSERT_TRUE(BitIdentical(out, PhysicalDfeByDefinition(in, w, timing, c.dt_ps, c.ui_ps)))
          << "dt " << c.dt_ps << " ps, UI " << c.ui_ps << " ps, centre " << c.center_ps << " ps, " << c.samples
          << " samples, draw " << draw;
    }
  }
}

TEST(Dfe4Paper, MatchesADirectLoopOfTheFormula) {
  const std::vector<float> in = NoisyWindow(5);
  const std::array<double, 4> taps = {0.1, 0.8, 0.35, 1.0};
  const DfeOptions options{.mode = DfeMode::kPaper};
  Dfe4 dfe(options);
  std::vector<float> out(in.size());
  dfe.Apply(in, taps, out);

  // d_e[n] = d_o[n] + sum_i w_i sgn(d_e[n−i] − vref), w_i = (2 t_i − 1) W_i, d_e before the window unknown.
  const eye::LevelStats levels = eye::ComputeLevels(in);
  std::vector<double> equalized(in.size());
  for (std::size_t n = 0; n < in.size(); ++n) {
    equalized[n] = in[n];
    for (std::size_t i = 1; i <= 4 && i <= n; ++i) {
      const double w = (2.0 * taps[i - 1] - 1.0) * options.max_tap_fraction_of_swing[i - 1] * levels.swing_v;
      const double above = equalized[n - i] - levels.vref_v;
      equalized[n] += w * static_cast<double>((above > 0.0) - (above < 0.0));
    }
  }
  for (std::size_t n = 0; n < in.size(); ++n) ASSERT_NEAR(out[n], equalized[n], 1e-5) << "sample " << n;
}

TEST(Dfe4, ApplyMeasuresTheTimingWithTheTrueEye) {
  const std::vector<float> in = NoisyWindow(3);
  const std::array<double, 4> taps = {0.8, 0.6, 0.4, 0.55};
  Dfe4 dfe;
  eye::EyeAnalyzer analyzer(TimingEyeOptions(DfeOptions{}));
  const DecisionTiming timing = MeasureDecisionTiming(in, analyzer);
  const eye::EyeResult eye = analyzer.Analyze(in);
  EXPECT_EQ(timing.center_ps, eye.center_ps);
  EXPECT_EQ(timing.vref_v, eye::ComputeLevels(in).vref_v);
  EXPECT_EQ(timing.swing_v, eye::ComputeLevels(in).swing_v);
  EXPECT_NEAR(timing.center_ps, 0.5 * kUiPs, 10.0);  // the data eye is centred at UI/2 by construction
  // t_c is the middle of a clock-recovery phase step (UI/64), within one step of the 1 ps eye's centre.
  const double step_ps = kUiPs / DfeOptions{}.timing_steps_per_ui;
  const double steps = timing.center_ps / step_ps - 0.5;
  EXPECT_NEAR(steps, std::round(steps), 1e-9);
  EXPECT_NEAR(timing.center_ps, eye::AnalyzeEye(in).center_ps, step_ps);

  std::vector<float> applied(in.size());
  std::vector<float> with_timing(in.size());
  dfe.Apply(in, taps, applied);
  dfe.ApplyWithTiming(in, taps, timing, with_timing);
  EXPECT_TRUE(BitIdentical(applied, with_timing));
}

TEST(Dfe4, RefusesBadParametersBuffersAndTimingWithOneLineMessages) {
  const std::vector<float> in = NoisyWindow(1);
  std::vector<float> out(in.size());
  Dfe4 dfe;
  const std::array<double, 4> ok = {0.5, 0.5, 0.5, 0.5};
  ExpectInvalid(
      [&] {
        dfe.Apply(in, std::array{0.5, 0.5, 0.5}, out);
      },
      "dfe4: expected 4 parameters (t1, t2, t3, t4), got 3");
  ExpectInvalid(
      [&] {
        dfe.Apply(in, std::array{0.5, 0.5, 1.5, 0.5}, out);
      },
      "parameter t3 (index 2) = 1.5 is outside [0, 1]");
  ExpectInvalid([&] { dfe.Apply(in, std::array{-0.1, 0.5, 0.5, 0.5}, out); }, "parameter t1 (index 0) = -0.1");
  ExpectInvalid([&] { dfe.Apply(in, std::array{0.5, 0.5, 0.5, std::nan("")}, out); }, "parameter t4 (index 3) = nan");
  std::vector<float> short_out(in.size() - 1);
  ExpectInvalid([&] { dfe.Apply(in, ok, short_out); }, "the output has 9999 samples, the input 10000");
  std::vector<float> shared = in;
  ExpectInvalid([&] { dfe.Apply(std::span<const float>(shared).first(6000), ok, std::span<float>(shared).last(6000)); },
                "overlaps");
  ExpectInvalid([&] { dfe.Apply(std::span<const float>(in).first(31), ok, std::span<float>(out).first(31)); },
                "shorter than two UIs");
  ExpectInvalid([] { Dfe4(DfeOptions{.timing_steps_per_ui = 1}); }, "timing_steps_per_ui = 1 is outside [2, 4096]");
  const DecisionTiming timing = TimingAtCentre(in, 50.0);
  ExpectInvalid([&] { dfe.ApplyWithTiming(in, ok, {.center_ps = 156.25, .vref_v = 0, .swing_v = 1}, out); },
                "center_ps = 156.25 is outside [0, UI = 156.25)");
  ExpectInvalid([&] { dfe.ApplyWithTiming(in, ok, {.center_ps = 10, .vref_v = std::nan(""), .swing_v = 1}, out); },
                "vref_v = nan");
  ExpectInvalid([&] { dfe.ApplyWithTiming(in, ok, {.center_ps = 10, .vref_v = 0, .swing_v = -1}, out); },
                "swing_v = -1");
  EXPECT_NO_THROW(dfe.ApplyWithTiming(in, ok, timing, out));
  ExpectInvalid([] { Dfe4 bad(DfeOptions{.dt_ps = 10.0, .ui_ps = 15.0}); }, "the UI of 15 ps");
  ExpectInvalid(
      [] {
        Dfe4 bad(DfeOptions{.max_tap_fraction_of_swing = {0.3, 0.2, 1.5, 0.1}});
      },
      "max_tap_fraction_of_swing[2] = 1.5");
  ExpectInvalid([] { MakeEqualizer("dfe5"); }, "unknown equalizer 'dfe5' (known: dfe4, ctle-dfe4)");
}

TEST(Equalizers, FactoryMakesTheKnownEqualizers) {
  EXPECT_EQ(EqualizerNames(), (std::vector<std::string>{"dfe4", "ctle-dfe4"}));
  for (const std::string& name : EqualizerNames()) {
    const auto equalizer = MakeEqualizer(name);
    EXPECT_EQ(equalizer->name(), name);
    EXPECT_EQ(static_cast<int>(equalizer->param_names().size()), equalizer->num_params());
  }
}

}  // namespace
}  // namespace eqbench::equalizers
