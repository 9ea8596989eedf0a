// The default encoder (envelope input, eye-area head) on small synthetic eyes labelled by the true
// eye: it must learn the mask verdict of held-out windows and a latent whose distance to the anchor
// ranks their eye areas, in a few seconds; and its model file must round-trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <random>

#include "eqbench/datasets/signal.hpp"
#include "eqbench/latent/geometry.hpp"
#include "eqbench/latent/input_features.hpp"
#include "eqbench/latent/latent_model.hpp"

namespace eqbench::latent {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kLength = 1000;  // 64 UIs at DDR5-6400

// NRZ windows with first-order ISI, a random swing, ISI and noise per window, labelled and sized by
// the true eye (so about half pass the 80 mV x 35 ps mask, many near its edge).
WindowSet NoisyEyes(std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> swing(0.03F, 0.16F), isi(0.25F, 0.9F), sigma(0.002F, 0.02F);
  std::bernoulli_distribution bit(0.5);
  std::normal_distribution<float> unit(0.0F, 1.0F);
  const eye::EyeOptions options = EnvelopeEyeOptions(kDefaultDtPs, kDdr5UiPs);
  WindowSet set;
  set.length = kLength;
  for (std::size_t w = 0; w < count; ++w) {
    const float a = swing(rng), alpha = isi(rng), s = sigma(rng);
    float state = 0.0F, target = a;
    std::size_t last_bit = 0;
    std::vector<float> window(kLength);
    for (std::size_t i = 0; i < kLength; ++i) {
      const auto b = static_cast<std::size_t>(static_cast<double>(i) * kDefaultDtPs / kDdr5UiPs);
      if (b != last_bit) target = bit(rng) ? a : -a;
      last_bit = b;
      state += alpha * (target - state);
      window[i] = state + s * unit(rng);
    }
    const eye::EyeResult eye = eye::AnalyzeEye(window, options);
    set.samples.insert(set.samples.end(), window.begin(), window.end());
    set.valid.push_back(eye.mask_pass ? 1 : 0);
    set.area_mv_ps.push_back(static_cast<float>(eye.window_area_mv_ps));
    set.unit.push_back(1);
    set.offset.push_back(w);
    set.equalizer.emplace_back();
  }
  return set;
}

EncoderConfig SmallConfig() {
  EncoderConfig c;  // the default input and area head
  c.input_length = kLength;
  c.latent_dim = 4;
  c.hidden1 = 64;
  c.hidden2 = 32;
  c.classifier_hidden = 16;
  c.batch_size = 32;
  c.epochs = 40;
  c.learning_rate = 3e-3;
  c.seed = 2;
  c.projections = 10;
  c.mmd_reference = 16;
  return c;
}

DatasetProvenance Provenance() {
  DatasetProvenance p;
  p.checksum = "noisy-eyes";
  p.train_units = {1};
  p.dt_ps = kDefaultDtPs;
  p.ui_ps = kDdr5UiPs;
  return p;
}

std::vector<double> Ranks(const std::vector<double>& x) {
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> ranks(x.size());
  for (std::size_t r = 0; r < order.size(); ++r) ranks[order[r]] = static_cast<double>(r);
  return ranks;
}

double RankCorrelation(const std::vector<double>& x, const std::vector<double>& y) {
  const std::vector<double> a = Ranks(x), b = Ranks(y);
  const double mean = (static_cast<double>(a.size()) - 1.0) / 2.0;
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - mean) * (b[i] - mean);
    saa += (a[i] - mean) * (a[i] - mean);
    sbb += (b[i] - mean) * (b[i] - mean);
  }
  return sab / std::sqrt(saa * sbb);
}

const TrainingOutcome& Trained() {
  static const TrainingOutcome outcome =
      LatentModel::Train(SmallConfig(), {NoisyEyes(400, 1), NoisyEyes(50, 2)}, Provenance());
  return outcome;
}

TEST(EnvelopeModelTest, ItLearnsTheMaskVerdictOfHeldOutWindows) {
  const WindowSet test = NoisyEyes(300, 3);
  const double valid = test.valid_fraction();
  ASSERT_GT(valid, 0.25);
  ASSERT_LT(valid, 0.75);
  const LatentModel& model = Trained().model;
  const std::vector<float> p = model.PredictValidity(model.Encode(test.samples));
  double correct = 0.0;
  for (std::size_t i = 0; i < test.count(); ++i) correct += (p[i] >= 0.5F) == (test.valid[i] != 0) ? 1.0 : 0.0;
  const double accuracy = correct / static_cast<double>(test.count());
  EXPECT_GT(accuracy, std::max(valid, 1.0 - valid) + 0.2) << "held-out accuracy " << accuracy;
  EXPECT_GT(Trained().epochs.back().area, 0.0);
  EXPECT_LT(Trained().epochs.back().area, 0.5 * Trained().epochs.front().area);
}

TEST(EnvelopeModelTest, ItsDistanceToTheAnchorRanksTheEyeAreas) {
  const WindowSet test = NoisyEyes(300, 4);
  const LatentModel& model = Trained().model;
  const McStats stats = McDropout(model, 20, 1).Encode(test.samples);
  const AnchorDistance distance(model.header().geometry);
  std::vector<double> closeness, area;
  for (std::size_t i = 0; i < test.count(); ++i) {
    const std::span<const float> mean(stats.mean.data() + i * stats.dim, stats.dim);
    closeness.push_back(-distance.Sw2(mean));
    area.push_back(test.area_mv_ps[i]);
  }
  const double rho = RankCorrelation(closeness, area);
  EXPECT_GT(rho, 0.45) << "Spearman of -SW2 and the eye area " << rho;
}

TEST(EnvelopeModelTest, ItsModelFileRoundTrips) {
  const fs::path file =
      fs::temp_directory_path() / ("eqbench-envelope-" + std::to_string(std::random_device{}()) + ".model");
  const LatentModel& model = Trained().model;
  model.Save(file);
  const LatentModel loaded = LatentModel::Load(file);
  fs::remove(file);
  EXPECT_EQ(loaded.config().input, InputTransform::kEnvelopes);
  EXPECT_EQ(loaded.config().lambda_area, 1.0);
  const ModelHeader& h = loaded.header();
  ASSERT_EQ(h.tensors.front().name, "encoder.1.weight");
  EXPECT_EQ(h.tensors.front().shape, (std::vector<std::int64_t>{64, 314}));  // 2 x 157 envelope features
  EXPECT_EQ(h.tensors.back().name, "area.2.bias");
  const WindowSet windows = NoisyEyes(5, 9);
  EXPECT_EQ(loaded.Encode(windows.samples), model.Encode(windows.samples));
  EXPECT_EQ(loaded.ReconstructionError(windows.samples), model.ReconstructionError(windows.samples));
  EXPECT_EQ(McDropout(loaded, 10, 2).Encode(windows.samples).mean,
            McDropout(model, 10, 2).Encode(windows.samples).mean);
}

}  // namespace
}  // namespace eqbench::latent
