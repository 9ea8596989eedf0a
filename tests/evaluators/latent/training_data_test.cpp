// The training windows of a small generated dataset: evenly spaced raw windows with the dataset's
// labels, equalized copies labelled by the true eye, and a validation tail that no training
// window overlaps.
#include "eqbench/latent/training_data.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/eye/eye_labeler.hpp"

namespace eqbench::latent {
namespace {

namespace fs = std::filesystem;

const Dataset& SmallDataset() {
  struct Holder {
    fs::path root = fs::temp_directory_path() / ("eqbench-latent-data-" + std::to_string(std::random_device{}()));
    Dataset dataset = Make(root / "data");
    ~Holder() { fs::remove_all(root); }
    static Dataset Make(const fs::path& dir) {
      GeneratorConfig config;
      config.units = 2;
      config.samples_per_unit = 60000;
      config.mask_margin_probe = eye::MakeMaskMarginProbe(eye::EyeOptions{});
      WriteSyntheticDataset(dir, config);
      return Dataset::Load(dir);
    }
  };
  static const Holder holder;
  return holder.dataset;
}

WindowSetOptions Options() {
  WindowSetOptions o;
  o.units = {1, 2};
  o.windows_per_unit = 11;
  o.length = 10000;
  o.equalized_per_window = 2;
  o.validation_fraction = 0.2;
  o.seed = 3;
  return o;
}

TEST(TrainingDataTest, RawWindowsCopiesAndAValidationTail) {
  const TrainingWindows w = BuildTrainingWindows(SmallDataset(), Options());
  // 11 starts over 0..50000 every 5000; the validation tail starts at 40000 (0.8 x 50000): starts
  // 40000, 45000, 50000 validate, starts up to 30000 train (they end by 40000), 35000 is dropped.
  const std::size_t copies = 3;  // the raw window and two equalized ones
  EXPECT_EQ(w.train.count(), 2 * 7 * copies);
  EXPECT_EQ(w.validation.count(), 2 * 3 * copies);
  EXPECT_EQ(w.train.samples.size(), w.train.count() * 10000);
  for (std::size_t i = 0; i < w.train.count(); ++i) EXPECT_LE(w.train.offset[i] + 10000, 40000u);
  for (std::size_t i = 0; i < w.validation.count(); ++i) EXPECT_GE(w.validation.offset[i], 40000u);

  eye::EyeAnalyzer eye;
  for (std::size_t i = 0; i < w.train.count(); ++i) {
    const std::span<const float> window = w.train.window(i);
    EXPECT_EQ(w.train.valid[i] != 0, eye.Analyze(window).mask_pass) << i;
    if (w.train.equalizer[i].empty()) {
      const std::span<const float> raw = SmallDataset().Window(w.train.unit[i], w.train.offset[i]);
      EXPECT_TRUE(std::equal(window.begin(), window.end(), raw.begin()));
    }
  }
  // Copies alternate between the equalizers and differ from their raw window.
  EXPECT_EQ(w.train.equalizer[0], "");
  EXPECT_EQ(w.train.equalizer[1], "dfe4");
  EXPECT_EQ(w.train.equalizer[2], "ctle-dfe4");
  EXPECT_EQ(w.train.equalizer[4], "ctle-dfe4");
  EXPECT_FALSE(std::equal(w.train.window(1).begin(), w.train.window(1).end(), w.train.window(0).begin()));
}

TEST(TrainingDataTest, TheSameSeedGivesTheSameCopies) {
  const TrainingWindows a = BuildTrainingWindows(SmallDataset(), Options());
  const TrainingWindows b = BuildTrainingWindows(SmallDataset(), Options());
  WindowSetOptions other = Options();
  other.seed = 4;
  const TrainingWindows c = BuildTrainingWindows(SmallDataset(), other);
  EXPECT_EQ(a.train.samples, b.train.samples);
  EXPECT_NE(a.train.samples, c.train.samples);
}

TEST(TrainingDataTest, WithoutValidationEveryWindowTrains) {
  WindowSetOptions o = Options();
  o.validation_fraction = 0.0;
  o.equalized_per_window = 0;
  o.units = {2};
  const TrainingWindows w = BuildTrainingWindows(SmallDataset(), o);
  EXPECT_EQ(w.train.count(), 11u);
  EXPECT_EQ(w.validation.count(), 0u);
}

TEST(TrainingDataTest, ARecordPrefixKeepsEveryWindowInsideIt) {
  WindowSetOptions o = Options();
  o.record_samples = 30000;  // an experiment's training and validation segments
  const TrainingWindows w = BuildTrainingWindows(SmallDataset(), o);
  ASSERT_GT(w.train.count(), 0u);
  ASSERT_GT(w.validation.count(), 0u);
  for (std::size_t i = 0; i < w.train.count(); ++i) EXPECT_LE(w.train.offset[i] + 10000, 30000u);
  for (std::size_t i = 0; i < w.validation.count(); ++i) EXPECT_LE(w.validation.offset[i] + 10000, 30000u);
  // 11 starts over 0..20000 every 2000: the validation tail starts at 16000 (0.8 x 20000).
  EXPECT_EQ(w.validation.count(), 2 * 3 * 3u);
}

TEST(TrainingDataTest, BadOptionsAreRefused) {
  WindowSetOptions o = Options();
  o.units = {3};
  EXPECT_THROW(BuildTrainingWindows(SmallDataset(), o), InputError);
  o = Options();
  o.length = 70000;
  EXPECT_THROW(BuildTrainingWindows(SmallDataset(), o), InputError);
  o = Options();
  o.validation_fraction = 0.7;
  EXPECT_THROW(BuildTrainingWindows(SmallDataset(), o), InputError);
}

}  // namespace
}  // namespace eqbench::latent
