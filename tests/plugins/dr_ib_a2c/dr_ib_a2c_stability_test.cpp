// dr-ib-a2c on realistic data at a small scale: three units of the default preset generated here,
// DFE-4 against the true eye, the 22 window features as state. With the loop's defaults no
// distributional critic's validation falls below its first epoch's. With the earlier defaults
// (200 critic warm-up updates on 256 random episodes) every one of them fell, within 10 epochs, to
// 1,300-4,000 mV·ps below its first epoch (measured: quantile 1796 -> -1260, categorical -258 ->
// -4022, IQN 1844 -> -2536): the actor climbed the critic's risk value where the critic had not
// seen the actions it moved to (docs/learning_plugins.md, "Why the defaults are what they are").
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "../rl_common/learning_test_support.hpp"
#include "eqbench/datasets/generator.hpp"
#include "eqbench/eye/eye_labeler.hpp"
#include "eqbench/runner/eye_objective.hpp"
#include "eqbench/sdk/metrics.hpp"

namespace eqbench::learning_test {
namespace {

// Each record: training windows starting every 1,000 samples in [0, 30,000] (31 per unit, the
// last ending at 40,000), then 9 validation windows every 1,250 samples in [40,000, 60,000).
constexpr int kUnits = 3;
constexpr std::size_t kSamples = 60'000;
constexpr std::size_t kStride = 1'000;
constexpr std::size_t kTrainingStarts = 31;
constexpr std::size_t kValidationStart = 40'000;
constexpr std::size_t kValidationStride = 1'250;
constexpr std::size_t kValidationPerUnit = 9;
// The validation may fall this far below its first epoch's (mV·ps; noise of a 32-window mean is
// ~100, the raw eyes are ~5,000): the failures it catches fell by more than 1,000.
constexpr double kTolerance = 300.0;

const std::vector<UnitRecord>& Units() {
  static const std::vector<UnitRecord> units = [] {
    GeneratorConfig config;
    config.samples_per_unit = kSamples;
    config.mask_margin_probe = eye::MakeMaskMarginProbe({});
    std::vector<UnitRecord> records;
    for (int unit = 1; unit <= kUnits; ++unit) records.push_back(GenerateUnit(config, unit));
    return records;
  }();
  return units;
}

// The training and validation windows of the units, each with the true eye of the DFE-4-equalized
// window as objective and no latent state (the plugin observes the window features).
class UnitsTrainingSet final : public sdk::TrainingSet {
 public:
  explicit UnitsTrainingSet(std::uint64_t seed) : rng_(seed) {}
  std::size_t units() const override { return Units().size(); }
  std::size_t windows() const override { return Units().size() * kTrainingStarts; }
  sdk::Rng& rng() override { return rng_; }
  sdk::Task& SampleTask(sdk::Rng& rng) override {
    const std::size_t unit = rng.UniformInt(Units().size());
    return MakeTask(unit, kStride * rng.UniformInt(kTrainingStarts), rng);
  }
  std::size_t validation_windows() const override { return Units().size() * kValidationPerUnit; }
  sdk::Task& ValidationTask(std::size_t index, sdk::Rng& rng) override {
    return MakeTask(index / kValidationPerUnit, kValidationStart + kValidationStride * (index % kValidationPerUnit),
                    rng);
  }

 private:
  sdk::Task& MakeTask(std::size_t unit, std::size_t offset, sdk::Rng& rng) {
    task_.reset();
    window_ = std::span<const float>(Units()[unit].d_o).subspan(offset, kWindowSamples);
    objective_ = std::make_unique<runner::EyeObjective>(window_, "dfe4", eye::EyeOptions{}, 64);
    task_.emplace(sdk::Task{.window_v = window_,
                            .input_v = {},
                            .dt_ps = 10.0,
                            .ui_ps = 156.25,
                            .state = {},
                            .objective = *objective_,
                            .rng = rng});
    return *task_;
  }

  sdk::Rng rng_;
  std::span<const float> window_;
  std::unique_ptr<runner::EyeObjective> objective_;
  std::optional<sdk::Task> task_;
};

// The validation mean improvement of epochs 0..epochs of a Fit with the defaults and `critic`.
std::vector<double> ValidationCurve(const std::string& critic, int epochs) {
  plugin_host::HostedOptimizer optimizer = Host().Create(
      "dr-ib-a2c", {{"critic", critic}, {"epochs", std::int64_t{epochs}}, {"patience", std::int64_t{1000}}});
  UnitsTrainingSet training(1);
  RecordingProgress progress;
  std::string error;
  EXPECT_TRUE(optimizer.Fit(training, progress, &error)) << error;
  return progress.Curve(sdk::metrics::kValidationMeanImprovement);
}

TEST(DrIbA2cStability, NoDistributionalCriticFallsBelowItsFirstEpoch) {
  for (const std::string critic : {"quantile", "categorical", "iqn"}) {
    SCOPED_TRACE(critic);
    const std::vector<double> curve = ValidationCurve(critic, 12);
    ASSERT_EQ(curve.size(), 13u);
    const double lowest = *std::min_element(curve.begin() + 2, curve.end());
    EXPECT_GT(lowest, curve[1] - kTolerance) << "epoch 1 " << curve[1] << ", lowest after it " << lowest;
    EXPECT_GT(curve.back(), curve[1]) << "no progress after epoch 1";
  }
}

}  // namespace
}  // namespace eqbench::learning_test
