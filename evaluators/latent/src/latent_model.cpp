// LatentModel and McDropout without LibTorch: every call goes to libeqbench_latent_torch.so,
// loaded on first use. Where it is looked for (BackendLibraryOf): $EQBENCH_LATENT_BACKEND, then lib/
// beside the executable's folder (build/bin/eqbench -> build/lib/), then the build tree's lib/ folder.
#include <dlfcn.h>
#include <unistd.h>

#include <array>
#include <mutex>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "backend.hpp"
#include "eqbench/latent/latent_model.hpp"

namespace eqbench::latent {

namespace {

namespace fs = std::filesystem;

constexpr const char* kBackendFile = "libeqbench_latent_torch.so";

fs::path ThisExecutable() {
  std::array<char, 4096> buffer{};
  const ssize_t length = readlink("/proc/self/exe", buffer.data(), buffer.size() - 1);
  return length > 0 ? fs::path(std::string(buffer.data(), static_cast<std::size_t>(length))) : fs::path();
}

std::vector<fs::path> Candidates(const fs::path& executable) {
  std::vector<fs::path> candidates;
  if (const char* path = std::getenv("EQBENCH_LATENT_BACKEND")) candidates.emplace_back(path);
  if (!executable.empty()) candidates.push_back(executable.parent_path().parent_path() / "lib" / kBackendFile);
  candidates.push_back(fs::path(EQBENCH_LATENT_BACKEND_DIR) / kBackendFile);
  return candidates;
}

// The library stays loaded until the process exits (LibTorch's threads must not be unloaded).
const Backend& LoadBackend() {
  const fs::path executable = ThisExecutable();
  std::string tried;
  for (const fs::path& candidate : Candidates(executable)) {
    std::error_code ec;
    if (!fs::exists(candidate, ec)) {
      tried += (tried.empty() ? "" : ", ") + candidate.string();
      continue;
    }
    void* library = dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (library == nullptr) throw std::runtime_error(fmt::format("cannot load {}: {}", candidate.string(), dlerror()));
    using Entry = const Backend* (*)();
    const auto entry = reinterpret_cast<Entry>(dlsym(library, "eqbench_latent_backend"));
    if (entry == nullptr) throw std::runtime_error(fmt::format("{} has no eqbench_latent_backend", candidate.string()));
    const Backend* backend = entry();
    if (backend->version != kBackendVersion)
      throw std::runtime_error(fmt::format("{} is backend version {}, this eqbench needs {}", candidate.string(),
                                           backend->version, kBackendVersion));
    return *backend;
  }
  throw std::runtime_error(fmt::format("the latent proxy's LibTorch library {} is not in {}", kBackendFile, tried));
}

const Backend& Torch() {
  static const Backend& backend = LoadBackend();
  return backend;
}

}  // namespace

std::optional<fs::path> BackendLibraryOf(const fs::path& executable) {
  for (const fs::path& candidate : Candidates(executable)) {
    std::error_code ec;
    if (fs::exists(candidate, ec)) return candidate;
  }
  return std::nullopt;
}

void SetTorchThreads(int threads) { Torch().set_threads(threads); }

LatentModel::LatentModel(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
LatentModel::~LatentModel() = default;

TrainingOutcome LatentModel::Train(const EncoderConfig& config, const TrainingWindows& windows,
                                   const DatasetProvenance& dataset, const TrainingCallbacks& callbacks) {
  std::vector<EpochMetrics> epochs;
  bool diverged = false;
  LatentModel model(Torch().train(config, windows, dataset, callbacks, &epochs, &diverged));
  return TrainingOutcome{std::move(model), std::move(epochs), diverged};
}

LatentModel LatentModel::Load(const fs::path& file, const ModelExpectations& expected) {
  return LatentModel(Torch().load(file, expected));
}

void LatentModel::Save(const fs::path& file) const { Torch().save(*impl_, file); }

const ModelHeader& LatentModel::header() const { return Torch().header(*impl_); }

std::size_t LatentModel::CheckWindows(std::span<const float> windows) const {
  return WindowCount(windows, input_length());
}

std::vector<float> LatentModel::Encode(std::span<const float> windows) const {
  std::vector<float> mean;
  EncodeGaussian(windows, &mean, nullptr);
  return mean;
}

void LatentModel::EncodeGaussian(std::span<const float> windows, std::vector<float>* mean,
                                 std::vector<float>* log_variance) const {
  Torch().encode_gaussian(*impl_, windows, mean, log_variance);
}

std::vector<float> LatentModel::PredictValidity(std::span<const float> latents) const {
  return Torch().predict_validity(*impl_, latents);
}

std::vector<double> LatentModel::ReconstructionError(std::span<const float> windows) const {
  return Torch().reconstruction_error(*impl_, windows);
}

TrainingOutcome TrainOnDataset(const Dataset& dataset, const WindowSetOptions& windows, const EncoderConfig& config,
                               const TrainingCallbacks& callbacks,
                               const std::function<void(const TrainingWindows&)>& windows_ready) {
  const TrainingWindows cut = BuildTrainingWindows(dataset, windows);
  if (windows_ready) windows_ready(cut);
  DatasetProvenance provenance;
  provenance.checksum = dataset.manifest().Checksum();
  provenance.train_units = windows.units;
  provenance.windows_per_unit = windows.windows_per_unit;
  provenance.equalized_per_window = windows.equalized_per_window;
  provenance.validation_fraction = windows.validation_fraction;
  provenance.record_samples = windows.record_samples;
  provenance.dt_ps = dataset.manifest().dt_ps;
  provenance.ui_ps = dataset.manifest().ui_ps;
  return LatentModel::Train(config, cut, provenance, callbacks);
}

bool TrainedWith(const ModelHeader& header, const Dataset& dataset, const WindowSetOptions& windows,
                 const EncoderConfig& config) {
  const EncoderConfig& c = header.config;
  const DatasetProvenance& d = header.dataset;
  return header.training_version == kTrainingVersion && c.kind == config.kind && c.input == config.input &&
         c.input_length == config.input_length && c.latent_dim == config.latent_dim && c.hidden1 == config.hidden1 &&
         c.hidden2 == config.hidden2 && c.classifier_hidden == config.classifier_hidden && c.beta == config.beta &&
         c.lambda_rec == config.lambda_rec && c.lambda_contractive == config.lambda_contractive &&
         c.lambda_area == config.lambda_area && c.dropout == config.dropout &&
         c.spectral_norm == config.spectral_norm && c.spectral_norm_every == config.spectral_norm_every &&
         c.learning_rate == config.learning_rate && c.batch_size == config.batch_size && c.epochs == config.epochs &&
         c.seed == config.seed && c.projections == config.projections && c.mmd_reference == config.mmd_reference &&
         c.threads == config.threads && d.checksum == dataset.manifest().Checksum() && d.train_units == windows.units &&
         d.windows_per_unit == windows.windows_per_unit && d.equalized_per_window == windows.equalized_per_window &&
         d.validation_fraction == windows.validation_fraction && d.record_samples == windows.record_samples;
}

McDropout::McDropout(const LatentModel& model, std::size_t samples, std::uint64_t seed) : model_(model) {
  if (samples < 2 || samples > kMaxMcDropoutPasses)
    throw std::invalid_argument(fmt::format("MC dropout: {} passes is outside [2, {}] (at least 2: a covariance)",
                                            samples, kMaxMcDropoutPasses));
  masks_ = Torch().make_masks(model_.impl(), samples, seed);
  samples_ = samples;
}

McDropout::~McDropout() = default;
McDropout::McDropout(McDropout&&) noexcept = default;
McDropout& McDropout::operator=(McDropout&&) noexcept = default;

std::size_t McDropout::samples() const { return samples_; }

McStats McDropout::Encode(std::span<const float> windows, bool keep_samples) const {
  return Torch().mc_encode(model_.impl(), masks_.get(), windows, keep_samples, false);
}

McStats McDropout::EncodeNaive(std::span<const float> windows, bool keep_samples) const {
  return Torch().mc_encode(model_.impl(), masks_.get(), windows, keep_samples, true);
}

}  // namespace eqbench::latent
