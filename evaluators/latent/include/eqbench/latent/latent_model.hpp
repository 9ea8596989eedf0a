// The trained encoder as the rest of eqbench sees it: training, the model file, deterministic and
// Monte-Carlo-dropout encodings, predicted validity and reconstruction. LibTorch stays behind the
// pointers: the network lives in libeqbench_latent_torch.so, which the first call here loads
// (dlopen), so a process that never uses the latent proxy never loads LibTorch (about a second of
// start-up). This header compiles without LibTorch.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "eqbench/latent/encoder_config.hpp"
#include "eqbench/latent/model_file.hpp"
#include "eqbench/latent/training_data.hpp"

namespace eqbench::latent {

// The LibTorch backend library (libeqbench_latent_torch.so) that the program `executable` loads on
// first use: the first that exists of $EQBENCH_LATENT_BACKEND, lib/ beside the executable's folder
// and the build tree's lib/; nullopt when none does.
std::optional<std::filesystem::path> BackendLibraryOf(const std::filesystem::path& executable);

// Sets LibTorch's intra-op thread count (and, once per process, its inter-op pool to one thread).
void SetTorchThreads(int threads);

class LatentModel;

struct TrainingCallbacks {
  std::function<void(const EpochMetrics&)> epoch_done;  // after every epoch (a diverged one too)
  std::function<void(int epoch, std::size_t batch, std::size_t batches)> batch_done;
};

struct TrainingOutcome;

class LatentModel {
 public:
  // Trains an encoder of `config` on `windows.train` (validation figures on `windows.validation`),
  // then computes the anchor and the distances' geometry from the training windows' latents. A
  // batch whose loss is not finite stops training: the model keeps the weights of the last
  // completed epoch (the initial weights when it was the first) and says so in its header.
  // Throws std::invalid_argument for an invalid config, windows of another length than
  // config.input_length, no training window, or no valid training window.
  static TrainingOutcome Train(const EncoderConfig& config, const TrainingWindows& windows,
                               const DatasetProvenance& dataset, const TrainingCallbacks& callbacks = {});

  // Reads and checks a model file (ReadModelHeader with the payload's checksum, then the weights'
  // names and shapes against the header's architecture). Throws InputError naming the file.
  static LatentModel Load(const std::filesystem::path& file, const ModelExpectations& expected = {});

  // Writes the model file atomically.
  void Save(const std::filesystem::path& file) const;

  const ModelHeader& header() const;
  const EncoderConfig& config() const { return header().config; }
  std::size_t input_length() const { return config().input_length; }
  std::size_t latent_dim() const { return config().latent_dim; }

  // Throws std::invalid_argument unless `windows` holds a whole number of windows of
  // input_length() samples, every one finite; returns how many.
  std::size_t CheckWindows(std::span<const float> windows) const;

  // Deterministic latents (dropout off): the encoder's mean for each window, row-major count x l.
  std::vector<float> Encode(std::span<const float> windows) const;
  // The ib encoder's log-variance with its mean (the autoencoders: log-variance empty).
  void EncodeGaussian(std::span<const float> windows, std::vector<float>* mean, std::vector<float>* log_variance) const;
  // The classifier's probability that each latent (count x l) is a valid window.
  std::vector<float> PredictValidity(std::span<const float> latents) const;
  // Mean squared error per sample between each normalized window and the decoder's output for its
  // deterministic latent.
  std::vector<double> ReconstructionError(std::span<const float> windows) const;

  LatentModel(const LatentModel&) = default;
  LatentModel& operator=(const LatentModel&) = default;
  ~LatentModel();

  struct Impl;  // the network (in the LibTorch library)
  explicit LatentModel(std::shared_ptr<const Impl> impl);
  const Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<const Impl> impl_;
};

struct TrainingOutcome {
  LatentModel model;
  std::vector<EpochMetrics> epochs;  // every epoch run, a diverged one last
  bool diverged = false;
};

// Cuts and labels the windows of `windows.units` (BuildTrainingWindows), calls `windows_ready` with
// them, and trains an encoder of `config` on them; the model records the dataset's provenance.
// `config.input_length` must be `windows.length`. Throws what BuildTrainingWindows and Train throw.
TrainingOutcome TrainOnDataset(const Dataset& dataset, const WindowSetOptions& windows, const EncoderConfig& config,
                               const TrainingCallbacks& callbacks = {},
                               const std::function<void(const TrainingWindows&)>& windows_ready = {});

// Whether `header` is of a model TrainOnDataset would make from these arguments (the settings
// that change the weights: kind, sizes, losses, optimizer, seed, data and windows).
bool TrainedWith(const ModelHeader& header, const Dataset& dataset, const WindowSetOptions& windows,
                 const EncoderConfig& config);

// The Monte-Carlo-dropout statistics of a batch of windows, per window (row-major count x l).
struct McStats {
  std::size_t count = 0;
  std::size_t dim = 0;
  std::vector<float> mean;        // mu_z = (1/M) sum_m z^(m)
  std::vector<float> spread;      // diag(Sigma_z)^{1/2}, Sigma_z with the 1/(M-1) normalization
  std::vector<double> sigma_unc;  // || diag(Sigma_z)^{1/2} ||_2
  std::vector<float> samples;     // when asked for: M x count x l, the passes' latents
};

// M dropout masks, drawn once from a seed: every window of every batch is encoded with the same M
// masks (common random numbers), so within one McDropout the statistics are a deterministic
// function of the window. The encoder's first layer is deterministic (dropout acts on its output),
// so it is computed once per window; only the layers after a dropout run M times, all windows and
// passes of a batch in one matrix product per layer.
// The most MC-dropout passes: the masks take passes x (hidden widths) floats (300 MB at the
// default widths), and 10^5 passes estimate a spread far beyond any use.
inline constexpr std::size_t kMaxMcDropoutPasses = 100000;

class McDropout {
 public:
  // 2 <= `samples` <= kMaxMcDropoutPasses passes. Throws std::invalid_argument otherwise.
  McDropout(const LatentModel& model, std::size_t samples, std::uint64_t seed);
  ~McDropout();
  McDropout(McDropout&&) noexcept;
  McDropout& operator=(McDropout&&) noexcept;

  std::size_t samples() const;
  // Statistics of every window (a whole number of windows of the model's input length).
  McStats Encode(std::span<const float> windows, bool keep_samples = false) const;
  // The same with every pass run from the input (the first layer M times): the reference the
  // optimized path is tested against.
  McStats EncodeNaive(std::span<const float> windows, bool keep_samples = false) const;

 private:
  LatentModel model_;
  std::shared_ptr<const void> masks_;  // the LibTorch library's masks
  std::size_t samples_ = 0;
};

}  // namespace eqbench::latent
