// A split's observation_noise (Table VIII): the optimizer sees a seeded noisy copy of each test
// window of the right size, the answer is scored on the clean window, and without noise nothing changes.
#include "eqbench/runner/observed_window.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "eqbench/runner/trial.hpp"
#include "tiny_dataset.hpp"

namespace eqbench::runner {
namespace {

double Sd(const std::vector<double>& x) {
  double mean = 0.0, squares = 0.0;
  for (double v : x) mean += v / static_cast<double>(x.size());
  for (double v : x) squares += (v - mean) * (v - mean);
  return std::sqrt(squares / static_cast<double>(x.size()));
}

TEST(ObservedWindow, AddsSeededNoiseRelativeToTheWindowsSd) {
  std::vector<float> window(20000);
  for (std::size_t i = 0; i < window.size(); ++i) window[i] = (i / 7) % 2 == 0 ? 0.2f : -0.2f;  // SD 0.2
  const ObservedWindow clean(window, 0.0, 1);
  EXPECT_EQ(clean.view().data(), window.data());  // no copy without noise
  const ObservedWindow noisy(window, 0.05, 1), again(window, 0.05, 1), other(window, 0.05, 2);
  ASSERT_EQ(noisy.view().size(), window.size());
  std::vector<double> noise;
  for (std::size_t i = 0; i < window.size(); ++i) noise.push_back(noisy.view()[i] - window[i]);
  EXPECT_NEAR(Sd(noise), 0.05 * 0.2, 0.05 * 0.2 * 0.03);
  EXPECT_EQ(std::vector<float>(noisy.view().begin(), noisy.view().end()),
            std::vector<float>(again.view().begin(), again.view().end()));
  EXPECT_NE(noisy.view()[0], other.view()[0]);
}

// Returns the centre of the box and keeps the window it was shown.
class Watcher final : public sdk::Optimizer {
 public:
  sdk::OptimizeResult Optimize(sdk::Task& task) override {
    seen.assign(task.window_v.begin(), task.window_v.end());
    return {std::vector<double>(task.objective.dim(), 0.5), sdk::Status::kConverged, 0, "centre"};
  }
  std::vector<float> seen;
};

TEST(ObservedWindow, TheTrialShowsTheNoisyCopyAndScoresTheCleanWindow) {
  TrialSpec spec{.equalizer = "dfe4",
                 .test_units = {2},
                 .windows = {.length = 10000, .stride = 10000, .count = 1},
                 .budget = 4,
                 .seed = 3};
  Watcher clean_watcher, noisy_watcher;
  const TrialOutcome clean = RunTrial(spec, testing::TinyDataset(), clean_watcher);
  spec.observation_noise = 0.05;
  const TrialOutcome noisy = RunTrial(spec, testing::TinyDataset(), noisy_watcher);
  ASSERT_TRUE(clean.ok && noisy.ok) << clean.error << noisy.error;
  const std::span<const float> window = testing::TinyDataset().d_o(2).subspan(0, 10000);
  EXPECT_EQ(clean_watcher.seen, std::vector<float>(window.begin(), window.end()));
  ASSERT_EQ(noisy_watcher.seen.size(), window.size());
  EXPECT_NE(noisy_watcher.seen, clean_watcher.seen);
  // The same answer scored on the same clean window: the same areas.
  EXPECT_EQ(noisy.windows.at(0).raw_area_mv_ps, clean.windows.at(0).raw_area_mv_ps);
  EXPECT_EQ(noisy.windows.at(0).equalized_area_mv_ps, clean.windows.at(0).equalized_area_mv_ps);
  spec.observation_noise = -1.0;
  std::string error;
  EXPECT_FALSE(spec.IsValid(&error));
  EXPECT_NE(error.find("observation_noise"), std::string::npos);
}

}  // namespace
}  // namespace eqbench::runner
