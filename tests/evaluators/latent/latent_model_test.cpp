// The encoder on tiny synthetic windows (64 samples, a network of a few thousand weights, trained
// in well under a second): shapes, training, the model file round trip, refusals, MC dropout and
// its optimized path, divergence.
#include "eqbench/latent/latent_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>

#include "eqbench/datasets/input_error.hpp"
#include "expectations.hpp"

namespace eqbench::latent {
namespace {

namespace fs = std::filesystem;
using testing::Checksum;
using testing::Kind;
using testing::Length;

constexpr std::size_t kLength = 64;

// Valid windows: a clean +-0.2 V bit pattern of 8-sample bits; invalid ones: the same attenuated
// and buried in noise. Easy to tell apart, so a few epochs learn it.
WindowSet SyntheticWindows(std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  WindowSet set;
  set.length = kLength;
  for (std::size_t i = 0; i < count; ++i) {
    const bool valid = i % 2 == 0;
    float level = 0.0f;
    for (std::size_t k = 0; k < kLength; ++k) {
      if (k % 8 == 0) level = (rng() & 1) ? 0.2f : -0.2f;
      set.samples.push_back(valid ? level + 0.01f * noise(rng) : 0.3f * level + 0.15f * noise(rng));
    }
    set.valid.push_back(valid ? 1 : 0);
    set.unit.push_back(1);
    set.offset.push_back(i);
    set.equalizer.emplace_back();
  }
  return set;
}

// The raw input and no area head: these tests are of the network's machinery, whatever it sees.
EncoderConfig TinyConfig(EncoderKind kind = EncoderKind::kIb) {
  EncoderConfig c;
  c.kind = kind;
  c.input = InputTransform::kRaw;
  c.lambda_area = 0.0;
  c.input_length = kLength;
  c.latent_dim = 3;
  c.hidden1 = 32;
  c.hidden2 = 16;
  c.classifier_hidden = 8;
  c.batch_size = 32;
  c.epochs = 30;
  c.learning_rate = 3e-3;  // a few hundred steps: faster than the paper's 1e-3
  c.seed = 5;
  c.projections = 10;
  c.mmd_reference = 16;
  return c;
}

TrainingWindows TinyWindows() { return {SyntheticWindows(256, 1), SyntheticWindows(64, 2)}; }

DatasetProvenance TinyProvenance() {
  DatasetProvenance p;
  p.checksum = "tiny-dataset";
  p.train_units = {1};
  p.windows_per_unit = 256;
  p.dt_ps = 10.0;
  p.ui_ps = 156.25;
  return p;
}

// One trained model shared by the tests that only read it.
const TrainingOutcome& Trained() {
  static const TrainingOutcome outcome = LatentModel::Train(TinyConfig(), TinyWindows(), TinyProvenance());
  return outcome;
}

class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("eqbench-latent-" + std::to_string(std::random_device{}()))) {
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

TEST(LatentModelTest, ShapesOfEveryOutput) {
  const LatentModel& model = Trained().model;
  const WindowSet windows = SyntheticWindows(5, 9);
  EXPECT_EQ(model.Encode(windows.samples).size(), 5u * 3u);
  std::vector<float> mean, log_variance;
  model.EncodeGaussian(windows.samples, &mean, &log_variance);
  EXPECT_EQ(mean, model.Encode(windows.samples));
  EXPECT_EQ(log_variance.size(), 15u);
  EXPECT_EQ(model.PredictValidity(mean).size(), 5u);
  EXPECT_EQ(model.ReconstructionError(windows.samples).size(), 5u);
  const McStats stats = McDropout(model, 7, 1).Encode(windows.samples, true);
  EXPECT_EQ(stats.count, 5u);
  EXPECT_EQ(stats.mean.size(), 15u);
  EXPECT_EQ(stats.spread.size(), 15u);
  EXPECT_EQ(stats.sigma_unc.size(), 5u);
  EXPECT_EQ(stats.samples.size(), 7u * 5u * 3u);
  const LatentGeometry& g = model.header().geometry;
  EXPECT_EQ(g.anchor.size(), 3u);
  EXPECT_EQ(g.projections.size(), 30u);
}

TEST(LatentModelTest, TrainingReducesTheLossAndLearnsTheLabels) {
  const TrainingOutcome& outcome = Trained();
  ASSERT_EQ(outcome.epochs.size(), 30u);
  EXPECT_FALSE(outcome.diverged);
  EXPECT_LT(outcome.epochs.back().loss, 0.7 * outcome.epochs.front().loss);
  EXPECT_GT(outcome.epochs.back().validation_accuracy, 0.9);
  EXPECT_EQ(outcome.model.header().epochs_completed, 30);
  EXPECT_EQ(outcome.model.header().train_windows, 256u);
  EXPECT_EQ(outcome.model.header().validation_windows, 64u);
  EXPECT_GT(outcome.epochs.back().kl, 0.0);
}

TEST(LatentModelTest, EveryKindTrains) {
  for (EncoderKind kind : {EncoderKind::kAe, EncoderKind::kAeCls, EncoderKind::kCae}) {
    EncoderConfig config = TinyConfig(kind);
    config.epochs = 10;
    const TrainingOutcome outcome = LatentModel::Train(config, TinyWindows(), TinyProvenance());
    EXPECT_LT(outcome.epochs.back().reconstruction, outcome.epochs.front().reconstruction) << KindName(kind);
    EXPECT_EQ(outcome.epochs.back().kl, 0.0) << KindName(kind);
    EXPECT_EQ(outcome.epochs.back().contractive > 0.0, kind == EncoderKind::kCae) << KindName(kind);
    std::vector<float> mean, log_variance;
    outcome.model.EncodeGaussian(SyntheticWindows(2, 3).samples, &mean, &log_variance);
    EXPECT_TRUE(log_variance.empty());
  }
}

TEST(LatentModelTest, ASortedInputModelSeesOnlyTheLevelDistribution) {
  EncoderConfig config = TinyConfig();
  config.input = InputTransform::kSorted;
  config.epochs = 3;
  const TrainingOutcome outcome = LatentModel::Train(config, TinyWindows(), TinyProvenance());
  std::vector<float> window = SyntheticWindows(1, 21).samples;
  const std::vector<float> latent = outcome.model.Encode(window);
  std::reverse(window.begin(), window.end());  // another order of the same samples
  EXPECT_EQ(outcome.model.Encode(window), latent);
  const TempDir dir;
  outcome.model.Save(dir.path() / "sorted.model");
  const LatentModel loaded = LatentModel::Load(dir.path() / "sorted.model");
  EXPECT_EQ(loaded.config().input, InputTransform::kSorted);
  EXPECT_EQ(loaded.Encode(window), latent);
  // The raw-input model does see the order.
  const std::vector<float> raw = Trained().model.Encode(SyntheticWindows(1, 21).samples);
  EXPECT_NE(Trained().model.Encode(window), raw);
}

TEST(LatentModelTest, TheSameSeedTrainsTheSameModel) {
  EncoderConfig config = TinyConfig();
  config.epochs = 3;
  const TrainingOutcome a = LatentModel::Train(config, TinyWindows(), TinyProvenance());
  const TrainingOutcome b = LatentModel::Train(config, TinyWindows(), TinyProvenance());
  config.seed = 6;
  const TrainingOutcome c = LatentModel::Train(config, TinyWindows(), TinyProvenance());
  const std::vector<float> windows = SyntheticWindows(4, 3).samples;
  EXPECT_EQ(a.model.Encode(windows), b.model.Encode(windows));
  EXPECT_NE(a.model.Encode(windows), c.model.Encode(windows));
  EXPECT_EQ(a.epochs[2].loss, b.epochs[2].loss);
}

TEST(LatentModelTest, SaveAndLoadGiveBitIdenticalOutputs) {
  const TempDir dir;
  const LatentModel& model = Trained().model;
  model.Save(dir.path() / "m.model");
  const LatentModel loaded = LatentModel::Load(dir.path() / "m.model");
  const std::vector<float> windows = SyntheticWindows(6, 4).samples;
  EXPECT_EQ(loaded.Encode(windows), model.Encode(windows));
  EXPECT_EQ(loaded.PredictValidity(model.Encode(windows)), model.PredictValidity(model.Encode(windows)));
  EXPECT_EQ(loaded.ReconstructionError(windows), model.ReconstructionError(windows));
  const McStats original = McDropout(model, 20, 3).Encode(windows);
  const McStats reread = McDropout(loaded, 20, 3).Encode(windows);
  EXPECT_EQ(original.mean, reread.mean);
  EXPECT_EQ(original.sigma_unc, reread.sigma_unc);
  EXPECT_EQ(loaded.header().geometry.anchor, model.header().geometry.anchor);
  EXPECT_EQ(loaded.header().input_mean, model.header().input_mean);
  EXPECT_EQ(loaded.header().config.seed, 5u);
  EXPECT_EQ(loaded.header().dataset.checksum, "tiny-dataset");
}

std::string LoadRefusal(const fs::path& file, const ModelExpectations& expected = {}) {
  try {
    LatentModel::Load(file, expected);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(LatentModelTest, EveryBadModelIsRefusedWithItsMessage) {
  const TempDir dir;
  const fs::path file = dir.path() / "m.model";
  Trained().model.Save(file);
  EXPECT_EQ(LoadRefusal(file, Kind(EncoderKind::kCae)),
            file.string() + ": an encoder of kind 'ib', not 'cae' as asked");
  EXPECT_EQ(LoadRefusal(file, Length(10000)), file.string() + ": trained on windows of 64 samples, not 10000");
  EXPECT_EQ(LoadRefusal(file, Checksum("another")),
            file.string() + ": trained on another dataset (checksum tiny-dataset), not this one (another)");

  std::ifstream in(file, std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const fs::path truncated = dir.path() / "truncated.model";
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() - 100);
  EXPECT_NE(LoadRefusal(truncated).find("truncated: the header announces"), std::string::npos)
      << LoadRefusal(truncated);

  // A header whose architecture does not match its tensors (another latent dimension).
  ModelHeader header = ReadModelHeader(file);
  header.config.latent_dim = 4;
  header.geometry = LatentGeometry::FromLatents(std::vector<double>{0, 0, 0, 0, 1, 1, 1, 1}, 4,
                                                std::vector<unsigned char>{1, 1}, 10, 16, 1);
  const std::vector<float> payload = ReadModelPayload(file, ReadModelHeader(file));
  const fs::path reshaped = dir.path() / "reshaped.model";
  WriteModelFile(reshaped, header, payload);
  EXPECT_NE(LoadRefusal(reshaped).find(
                "tensor 5 is 'encoder.3.weight' [6, 16], the architecture needs 'encoder.3.weight' [8, 16]"),
            std::string::npos)
      << LoadRefusal(reshaped);
}

TEST(LatentModelTest, AWindowOfTheWrongLengthIsRefused) {
  const LatentModel& model = Trained().model;
  const std::vector<float> short_window(63, 0.0f);
  EXPECT_THROW(model.Encode(short_window), std::invalid_argument);
  EXPECT_THROW(McDropout(model, 10, 1).Encode(short_window), std::invalid_argument);
  std::vector<float> nan_window(64, 0.0f);
  nan_window[5] = std::nanf("");
  EXPECT_THROW(model.Encode(nan_window), std::invalid_argument);
}

TEST(McDropoutTest, WithoutDropoutTheMeanIsTheDeterministicLatent) {
  EncoderConfig config = TinyConfig();
  config.dropout = 0.0;
  config.epochs = 3;
  const TrainingOutcome outcome = LatentModel::Train(config, TinyWindows(), TinyProvenance());
  const std::vector<float> windows = SyntheticWindows(4, 8).samples;
  const McStats stats = McDropout(outcome.model, 30, 2).Encode(windows);
  const std::vector<float> deterministic = outcome.model.Encode(windows);
  ASSERT_EQ(stats.mean.size(), deterministic.size());
  for (std::size_t i = 0; i < deterministic.size(); ++i) EXPECT_NEAR(stats.mean[i], deterministic[i], 1e-5);
  for (double s : stats.sigma_unc) EXPECT_NEAR(s, 0.0, 1e-6);  // identical passes, up to rounding
}

TEST(McDropoutTest, TheFirstLayerOnceGivesWhatEveryPassFromTheInputGives) {
  const LatentModel& model = Trained().model;
  const std::vector<float> windows = SyntheticWindows(5, 11).samples;
  const McDropout mc(model, 40, 9);
  const McStats fast = mc.Encode(windows, true);
  const McStats naive = mc.EncodeNaive(windows, true);
  ASSERT_EQ(fast.samples.size(), naive.samples.size());
  for (std::size_t i = 0; i < fast.samples.size(); ++i) EXPECT_NEAR(fast.samples[i], naive.samples[i], 1e-5);
  for (std::size_t i = 0; i < fast.sigma_unc.size(); ++i) EXPECT_NEAR(fast.sigma_unc[i], naive.sigma_unc[i], 1e-5);
  for (double s : fast.sigma_unc) EXPECT_GT(s, 0.0);  // dropout 0.1 does spread the passes
}

TEST(McDropoutTest, BatchingDoesNotChangeAWindowsStatistics) {
  const LatentModel& model = Trained().model;
  const std::vector<float> windows = SyntheticWindows(3, 12).samples;
  const McDropout mc(model, 25, 4);
  const McStats together = mc.Encode(windows);
  const McStats alone = mc.Encode(std::span<const float>(windows).subspan(kLength, kLength));
  for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(together.mean[3 + k], alone.mean[k], 1e-6);
  EXPECT_NEAR(together.sigma_unc[1], alone.sigma_unc[0], 1e-6);
  // The masks are drawn once per McDropout: a second call gives the same numbers.
  EXPECT_EQ(mc.Encode(windows).mean, together.mean);
  EXPECT_NE(McDropout(model, 25, 5).Encode(windows).mean, together.mean);
  EXPECT_THROW(McDropout(model, 1, 4), std::invalid_argument);
}

TEST(LatentModelTest, ADivergingLossStopsTrainingAndKeepsTheLastGoodCheckpoint) {
  // A learning rate that overflows the weights after the first step: the second batch's loss is
  // not finite, so training stops in epoch 1 and keeps the initial weights.
  EncoderConfig config = TinyConfig();
  config.spectral_norm = false;
  config.epochs = 40;
  config.learning_rate = 1e30;
  const TrainingOutcome outcome = LatentModel::Train(config, TinyWindows(), TinyProvenance());
  ASSERT_TRUE(outcome.diverged);
  ASSERT_EQ(outcome.epochs.size(), 1u);
  EXPECT_TRUE(outcome.epochs.back().diverged);
  EXPECT_TRUE(std::isnan(outcome.epochs.back().loss));
  const ModelHeader& header = outcome.model.header();
  EXPECT_EQ(header.epochs_completed, 0);
  ASSERT_TRUE(header.diverged_at_epoch.has_value());
  EXPECT_EQ(*header.diverged_at_epoch, 1);
  // The initial weights of this seed, reached another way: one epoch at a learning rate too small
  // to change a float32 weight.
  config.epochs = 1;
  config.learning_rate = 1e-30;
  const TrainingOutcome untrained = LatentModel::Train(config, TinyWindows(), TinyProvenance());
  const std::vector<float> windows = SyntheticWindows(3, 1).samples;
  EXPECT_EQ(outcome.model.Encode(windows), untrained.model.Encode(windows));
  const TempDir dir;
  outcome.model.Save(dir.path() / "diverged.model");
  EXPECT_EQ(LatentModel::Load(dir.path() / "diverged.model").header().diverged_at_epoch, 1);
}

TEST(LatentModelTest, BadTrainingInputIsRefused) {
  TrainingWindows windows = TinyWindows();
  EncoderConfig config = TinyConfig();
  config.input_length = 65;
  EXPECT_THROW(LatentModel::Train(config, windows, TinyProvenance()), std::invalid_argument);
  config = TinyConfig();
  config.epochs = 0;
  EXPECT_THROW(LatentModel::Train(config, windows, TinyProvenance()), std::invalid_argument);
  std::fill(windows.train.valid.begin(), windows.train.valid.end(), 0);
  EXPECT_THROW(LatentModel::Train(TinyConfig(), windows, TinyProvenance()), std::invalid_argument);
}

}  // namespace
}  // namespace eqbench::latent
