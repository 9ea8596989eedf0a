// The channel estimate of the model-based plugin on channels whose response is known.
#include "pulse_response.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace eqbench::plugins::model_based {
namespace {

constexpr double kUiSamples = 15.625;  // DDR5-6400 at 10 ps

// A seeded NRZ waveform of +-0.4 V around 0.6 V with 15.625-sample symbols.
std::vector<float> Nrz(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  std::vector<float> x(n);
  std::size_t symbol = SIZE_MAX;
  int bit = 1;
  for (std::size_t i = 0; i < n; ++i) {
    const auto this_symbol = static_cast<std::size_t>(static_cast<double>(i) / kUiSamples);
    if (this_symbol != symbol) bit = (engine() & 1) ? 1 : -1;
    symbol = this_symbol;
    x[i] = static_cast<float>(0.6 + 0.4 * bit);
  }
  return x;
}

// y[n] = offset + sum_k h[k] x[n - delay - k] (+ seeded noise).
std::vector<float> Channel(const std::vector<float>& x, std::size_t delay, const std::vector<double>& h, double offset,
                           double noise_v, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> noise(0.0, noise_v);
  std::vector<float> y(x.size());
  for (std::size_t n = 0; n < x.size(); ++n) {
    double v = offset;
    for (std::size_t k = 0; k < h.size(); ++k) v += n >= delay + k ? h[k] * x[n - delay - k] : h[k] * x[0];
    y[n] = static_cast<float>(v + (noise_v > 0.0 ? noise(engine) : 0.0));
  }
  return y;
}

const std::vector<double> kResponse = {0.05, 0.2, 0.3, 0.2, 0.1, 0.05, 0.0, -0.03, 0.0, 0.02};

TEST(PulseResponseTest, FindsTheChannelsDelay) {
  const std::vector<float> x = Nrz(10000, 1);
  const std::vector<float> y = Channel(x, 137, kResponse, 0.0, 0.0, 2);
  const std::ptrdiff_t delay = EstimateDelay(x, y, 2000);
  // The edges' correlation peaks where the response is largest: 137 + 2.
  EXPECT_NEAR(static_cast<double>(delay), 139.0, 1.0);
  EXPECT_THROW(EstimateDelay(x, std::vector<float>(10), 2000), std::invalid_argument);
}

TEST(PulseResponseTest, RecoversAKnownImpulseResponseThroughNoise) {
  const std::vector<float> x = Nrz(10000, 3);
  const std::vector<float> y = Channel(x, 250, kResponse, 0.07, 0.005, 4);
  const ImpulseEstimate estimate = EstimateImpulse(x, y, EstimateOptions{.lags_before = 16, .lags_after = 64});
  for (std::size_t i = 0; i < estimate.h.size(); ++i) {
    const std::ptrdiff_t lag = estimate.first_lag + static_cast<std::ptrdiff_t>(i) - 250;
    const double expected = lag >= 0 && lag < static_cast<std::ptrdiff_t>(kResponse.size()) ? kResponse[lag] : 0.0;
    EXPECT_NEAR(estimate.h[i], expected, 0.01) << "lag " << lag;
  }
  EXPECT_NEAR(estimate.offset_v, 0.07, 0.01);
}

TEST(PulseResponseTest, AnIdealChannelsPulseIsOneSymbolWithNoIsi) {
  const ImpulseEstimate identity{.first_lag = 0, .h = {1.0}, .offset_v = 0.0};
  const std::vector<double> pulse = PulseResponse(identity, 0.4, kUiSamples, 40);
  // 15 full samples and 0.625 of the 16th.
  EXPECT_DOUBLE_EQ(pulse[0], 0.4);
  EXPECT_DOUBLE_EQ(pulse[14], 0.4);
  EXPECT_DOUBLE_EQ(pulse[15], 0.25);
  EXPECT_DOUBLE_EQ(pulse[16], 0.0);
  const std::vector<double> cursors = Cursors(pulse, 7.0, kUiSamples, -1, 2);
  EXPECT_EQ(cursors, (std::vector<double>{0.0, 0.4, 0.0, 0.0}));
}

TEST(PulseResponseTest, CursorsOfADispersedPulseAreItsSymbolSpacedSamples) {
  // A triangle 3 UI wide peaking at sample 40: cursors fall off linearly, one third per UI.
  std::vector<double> pulse(200, 0.0);
  const double half_width = 1.5 * kUiSamples;
  for (std::size_t n = 0; n < pulse.size(); ++n)
    pulse[n] = std::max(0.0, 1.0 - std::abs(static_cast<double>(n) - 40.0) / half_width);
  EXPECT_NEAR(PeakIndex(pulse), 40.0, 1e-12);
  const std::vector<double> cursors = Cursors(pulse, 40.0, kUiSamples, -1, 2);
  EXPECT_NEAR(cursors[0], 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(cursors[1], 1.0, 1e-12);
  EXPECT_NEAR(cursors[2], 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(cursors[3], 0.0, 1e-12);
}

TEST(PulseResponseTest, SwingIsTheDistanceBetweenTheLevelMeans) {
  EXPECT_NEAR(Swing(Nrz(10000, 5)), 0.8, 1e-6);
  EXPECT_EQ(Swing(std::vector<float>(100, 0.3f)), 0.0);
}

}  // namespace
}  // namespace eqbench::plugins::model_based
