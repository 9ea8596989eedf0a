// The encoder's input transforms (input_features.hpp): the envelopes of a clean NRZ waveform in
// closed form, their invariance to where the window starts and to a shift of the bit pattern,
// their tie to the eye's own figures on a realistic window, and the raw and sorted inputs.
#include "eqbench/latent/input_features.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "eqbench/datasets/signal.hpp"

namespace eqbench::latent {
namespace {

constexpr float kAmplitude = 0.25F;
constexpr std::size_t kSamplesPerUi = 16;  // UI = 160 ps, dt = 10 ps: N = 160 columns of 1 ps

// Bits at +-kAmplitude, UI = 160 ps, dt = 10 ps: sample i holds bit floor((i - 1) / 16), so each
// edge is a linear ramp over the 10 ps from t = 160 k to 160 k + 10 (as the eye's own tests).
std::vector<float> SteppedNrz(const std::vector<int>& bits) {
  std::vector<float> v(kSamplesPerUi * bits.size() + 1);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::size_t b = i == 0 ? 0 : std::min((i - 1) / kSamplesPerUi, bits.size() - 1);
    v[i] = bits[b] ? kAmplitude : -kAmplitude;
  }
  return v;
}

std::vector<int> Repeated(const std::vector<int>& pattern, int repeats) {
  std::vector<int> bits;
  for (int i = 0; i < repeats; ++i) bits.insert(bits.end(), pattern.begin(), pattern.end());
  return bits;
}

// 0011 repeated, vref = 0 (the pattern is symmetric). The flat columns 10..159 and 0 hold +-A;
// at phase p = 1..9 ps the rising and falling ramps hold -+A (1 - p / 5), so U_p = -L_p =
// A |1 - p / 5|; at p = 5 both ramps are exactly 0 = vref, so U_5 = 0 and L_5 = -A (a steady
// low). The eye's centre is column 85 at y_c = 0 (the eye's analytic test), so feature k is
// column (85 - 80 + k) mod 160.
TEST(EnvelopeFeaturesTest, ACleanNrzHasItsClosedFormEnvelopes) {
  const InputFeatures features(InputTransform::kEnvelopes, 1601, 10.0, 160.0);
  ASSERT_EQ(features.width(), 320u);
  const std::vector<float> f = features.Compute(SteppedNrz(Repeated({0, 0, 1, 1}, 25)));
  ASSERT_EQ(f.size(), 320u);
  auto upper = [&](std::size_t k) { return f[k]; };
  auto lower = [&](std::size_t k) { return f[160 + k]; };
  EXPECT_FLOAT_EQ(upper(80), kAmplitude);  // the eye centre
  EXPECT_FLOAT_EQ(lower(80), kAmplitude);
  for (std::size_t k = 5; k <= 155; ++k) {  // columns 10..159 and 0
    EXPECT_FLOAT_EQ(upper(k), kAmplitude) << k;
    EXPECT_FLOAT_EQ(lower(k), kAmplitude) << k;
  }
  EXPECT_FLOAT_EQ(upper(0), 0.0F);  // column 5
  EXPECT_FLOAT_EQ(lower(0), kAmplitude);
  for (std::size_t k = 1; k <= 4; ++k) {  // columns 6..9: phase p = 5 + k
    EXPECT_NEAR(upper(k), kAmplitude * static_cast<float>(k) / 5.0F, 1e-6) << k;
    EXPECT_NEAR(lower(k), kAmplitude * static_cast<float>(k) / 5.0F, 1e-6) << k;
  }
  for (std::size_t k = 156; k <= 159; ++k) {  // columns 1..4: phase p = k - 155
    const float p = static_cast<float>(k - 155);
    EXPECT_NEAR(upper(k), kAmplitude * (1.0F - p / 5.0F), 1e-6) << k;
    EXPECT_NEAR(lower(k), kAmplitude * (1.0F - p / 5.0F), 1e-6) << k;
  }
}

// Windows of one clean record that start at other samples (other phases of the UI, other places
// in the bit pattern) see the same eye: after centring, the same features.
TEST(EnvelopeFeaturesTest, TheStartPhaseAndABitPatternShiftDoNotChangeThem) {
  const std::vector<float> record = SteppedNrz(Repeated({0, 1, 1, 0, 1, 0, 0, 0, 1, 1, 1, 0}, 20));
  constexpr std::size_t kLength = 1500;
  const InputFeatures features(InputTransform::kEnvelopes, kLength, 10.0, 160.0);
  auto at = [&](std::size_t offset) {
    return features.Compute(std::span<const float>(record).subspan(offset, kLength));
  };
  const std::vector<float> reference = at(1);
  for (std::size_t offset : {2, 5, 11, 16, 39, 97, 192}) EXPECT_EQ(at(offset), reference) << "offset " << offset;
  // (A clean NRZ's eye does not depend on its bits either.) A smaller swing does change them: the
  // test would pass for a constant output otherwise.
  std::vector<float> smaller = SteppedNrz(Repeated({0, 0, 1, 1}, 30));
  for (float& v : smaller) v *= 0.8F;
  EXPECT_EQ(features.Compute(std::span<const float>(smaller).subspan(1, kLength))[80], 0.8F * kAmplitude);
}

// On a noisy NRZ at DDR5-6400 (UI 156.25 ps, N = 157 columns) the two features at the centre add
// up to the eye's height U_c - L_c, and several windows are computed as one at a time.
TEST(EnvelopeFeaturesTest, TheCentreFeaturesGiveTheEyeHeight) {
  std::mt19937_64 rng(7);
  std::normal_distribution<float> noise(0.0F, 0.01F);
  constexpr std::size_t kLength = 2000;
  std::vector<float> windows;
  for (int w = 0; w < 3; ++w) {
    float state = 0.0F;
    for (std::size_t i = 0; i < kLength; ++i) {
      const auto bit = static_cast<std::size_t>(static_cast<double>(i) * kDefaultDtPs / kDdr5UiPs);
      const float target = ((bit * 2654435761u + static_cast<std::size_t>(w)) >> 7) % 2 ? 0.2F : -0.2F;
      state += 0.4F * (target - state);  // first-order ISI
      windows.push_back(state + noise(rng));
    }
  }
  const InputFeatures features(InputTransform::kEnvelopes, kLength, kDefaultDtPs, kDdr5UiPs);
  ASSERT_EQ(features.width(), 2u * 157u);
  const std::vector<float> all = features.Compute(windows);
  ASSERT_EQ(all.size(), 3u * 314u);
  for (std::size_t w = 0; w < 3; ++w) {
    const std::span<const float> window = std::span<const float>(windows).subspan(w * kLength, kLength);
    const eye::EyeResult eye = eye::AnalyzeEye(window, EnvelopeEyeOptions(kDefaultDtPs, kDdr5UiPs));
    const std::vector<float> one = features.Compute(window);
    EXPECT_TRUE(std::equal(one.begin(), one.end(), all.begin() + static_cast<std::ptrdiff_t>(w * 314)));
    EXPECT_GT(eye.eye_height_mv, 100.0);
    EXPECT_NEAR(1e3 * (one[78] + one[157 + 78]), eye.eye_height_mv, 1e-3);
  }
}

TEST(EnvelopeFeaturesTest, AConstantWindowHasNoOpening) {
  const InputFeatures features(InputTransform::kEnvelopes, 500, kDefaultDtPs, kDdr5UiPs);
  for (float f : features.Compute(std::vector<float>(500, 0.3F))) EXPECT_FLOAT_EQ(f, 0.0F);
}

TEST(InputFeaturesTest, RawIsTheSamplesAndSortedTheirOrderStatistics) {
  const std::vector<float> windows = {3, 1, 2, 0, -1, 5, 4, 4};
  EXPECT_EQ(InputFeatures(InputTransform::kRaw, 4, 10.0, 156.25).Compute(windows), windows);
  const InputFeatures sorted(InputTransform::kSorted, 4, 10.0, 156.25);
  EXPECT_EQ(sorted.width(), 4u);
  EXPECT_EQ(sorted.Compute(windows), (std::vector<float>{0, 1, 2, 3, -1, 4, 4, 5}));
  EXPECT_THROW(sorted.Compute(std::vector<float>(5, 0.0F)), std::invalid_argument);  // not whole windows
}

TEST(InputFeaturesTest, ATimeBaseTheEyeRefusesIsRefused) {
  EXPECT_THROW(InputFeatures(InputTransform::kEnvelopes, 100, -1.0, 156.25), std::invalid_argument);
  EXPECT_NO_THROW(InputFeatures(InputTransform::kRaw, 100, -1.0, 156.25));  // raw needs no time base
}

}  // namespace
}  // namespace eqbench::latent
