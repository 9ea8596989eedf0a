// The EqualizerModel the harness gives model-based plugins: the real CTLE and the real tap map.
#include "eqbench/runner/window_model.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "eqbench/equalizers/window_equalizer.hpp"
#include "tiny_dataset.hpp"

namespace eqbench::runner {
namespace {

using testing::TinyDataset;

TEST(WindowEqualizerModelTest, DfeAloneHasNoFrontEndAndCopies) {
  const std::span<const float> window = TinyDataset().Window(1, 0);
  WindowEqualizerModel model(window, "dfe4", eye::EyeOptions{});
  EXPECT_EQ(model.front_end_params(), 0u);
  EXPECT_EQ(model.dfe_taps(), 4u);
  std::vector<float> out(window.size());
  model.ApplyFrontEnd({}, window, out);
  EXPECT_TRUE(std::equal(out.begin(), out.end(), window.begin()));
  EXPECT_THROW(model.ApplyFrontEnd(std::vector<double>{0.5}, window, out), std::invalid_argument);
}

TEST(WindowEqualizerModelTest, FrontEndIsTheTrialsCtle) {
  const std::span<const float> window = TinyDataset().Window(1, 0);
  WindowEqualizerModel model(window, "ctle-dfe4", eye::EyeOptions{});
  ASSERT_EQ(model.front_end_params(), 4u);
  const std::vector<double> ctle = {0.8, 0.3, 0.6, 0.9};
  std::vector<float> got(window.size()), expected(window.size());
  model.ApplyFrontEnd(ctle, window, got);
  equalizers::Ctle(equalizers::CtleOptionsFor(eye::EyeOptions{}))
      .Apply(window, equalizers::Ctle::MapParams(ctle), expected);
  EXPECT_EQ(got, expected);
  EXPECT_THROW(model.ApplyFrontEnd(std::vector<double>{0.8, 0.3, 0.6, 1.5}, window, got), std::invalid_argument);
}

TEST(WindowEqualizerModelTest, TapsForWeightsInvertTheDfesTapMap) {
  const std::span<const float> window = TinyDataset().Window(2, 0);
  WindowEqualizerModel model(window, "ctle-dfe4", eye::EyeOptions{});
  const std::vector<double> ctle = {1.0, 0.5, 0.5, 0.5};
  std::vector<float> front_end(window.size());
  model.ApplyFrontEnd(ctle, window, front_end);
  const double swing = eye::ComputeLevels(front_end).swing_v;
  const equalizers::Dfe4 dfe(equalizers::DfeOptionsFor(eye::EyeOptions{}));

  const std::vector<double> taps = {0.9, 0.2, 0.55, 0.5};
  const std::array<double, 4> weights = dfe.TapWeights(taps, swing);
  const std::vector<double> back = model.DfeTapsFor(ctle, weights);
  for (std::size_t i = 0; i < taps.size(); ++i) EXPECT_NEAR(back[i], taps[i], 1e-12) << "tap " << i;

  // Weights beyond a tap's range are clipped to its end; zero is no equalization.
  const std::vector<double> extreme = model.DfeTapsFor(ctle, std::vector<double>{10.0, -10.0, 0.0, 0.0});
  EXPECT_EQ(extreme, (std::vector<double>{1.0, 0.0, 0.5, 0.5}));
  EXPECT_THROW(model.DfeTapsFor(ctle, std::vector<double>{0.0, 0.0}), std::invalid_argument);
}

TEST(WindowEqualizerModelTest, UnknownEqualizerIsRefused) {
  EXPECT_THROW(WindowEqualizerModel(TinyDataset().Window(1, 0), "ffe", eye::EyeOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace eqbench::runner
