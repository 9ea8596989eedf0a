// WindowEqualizer: its cached DFE decision timing and CTLE output give what the equalizer applied
// from scratch gives, for every parameter vector and in any order of calls.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "eqbench/equalizers/window_equalizer.hpp"

namespace eqbench::equalizers {
namespace {

// A band-limited ±0.3 V NRZ-like window with some noise, 4096 samples at the default time base.
std::vector<float> NoisyWindow(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0F, 0.01F);
  std::bernoulli_distribution bit(0.5);
  const eye::EyeOptions options;
  const int per_ui = static_cast<int>(std::lround(options.ui_ps / options.dt_ps));
  std::vector<float> window(4096);
  float level = 0.0F;
  float target = 0.3F;
  for (std::size_t i = 0; i < window.size(); ++i) {
    if (i % per_ui == 0) target = bit(rng) ? 0.3F : -0.3F;
    level += 0.35F * (target - level);  // a one-pole channel: inter-symbol interference to undo
    window[i] = level + noise(rng);
  }
  return window;
}

std::vector<std::vector<double>> RandomParams(int num_params, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::vector<double>> points(count, std::vector<double>(num_params));
  for (auto& p : points)
    for (double& x : p) x = unit(rng);
  return points;
}

class WindowEqualizerTest : public ::testing::TestWithParam<std::string> {};

TEST_P(WindowEqualizerTest, MatchesTheEqualizerAppliedFromScratch) {
  const eye::EyeOptions options;
  const std::vector<float> window = NoisyWindow(7);
  WindowEqualizer bound(window, GetParam(), options);
  const auto fresh = MakeEqualizer(GetParam(), DfeOptionsFor(options), CtleOptionsFor(options));
  ASSERT_EQ(bound.num_params(), fresh->num_params());
  std::vector<std::vector<double>> points = RandomParams(bound.num_params(), 6, 11);
  points.push_back(points[1]);  // a repeated vector after others: a stale cache would show here
  std::vector<float> expected(window.size());
  for (const auto& params : points) {
    fresh->Apply(window, params, expected);
    const std::span<const float> got = bound.Apply(params);
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], expected[i]) << "sample " << i;
  }
  EXPECT_EQ(bound.raw().data(), window.data());
}

INSTANTIATE_TEST_SUITE_P(Equalizers, WindowEqualizerTest, ::testing::Values("dfe4", "ctle-dfe4"));

TEST(WindowEqualizerOptionsTest, FollowTheEyeTimeBase) {
  eye::EyeOptions options;
  options.dt_ps = 5.0;
  options.ui_ps = 250.0;
  EXPECT_EQ(DfeOptionsFor(options).dt_ps, 5.0);
  EXPECT_EQ(DfeOptionsFor(options).ui_ps, 250.0);
  EXPECT_EQ(CtleOptionsFor(options).dt_ps, 5.0);
}

TEST(WindowEqualizerRefusesTest, UnknownEqualizerAndShortWindow) {
  const std::vector<float> window = NoisyWindow(3);
  EXPECT_THROW(WindowEqualizer(window, "ffe7", eye::EyeOptions{}), std::invalid_argument);
  const std::vector<float> too_short(window.begin(), window.begin() + 10);
  EXPECT_THROW(WindowEqualizer(too_short, "dfe4", eye::EyeOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace eqbench::equalizers
