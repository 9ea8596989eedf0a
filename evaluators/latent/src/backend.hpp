// Internal to the latent library: the table of functions libeqbench_latent_torch.so exports (the
// network, training and inference in LibTorch) and the dispatch in latent_model.cpp calls. Both
// sides are built together, so C++ types cross the boundary.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <vector>

#include "eqbench/latent/latent_model.hpp"

namespace eqbench::latent {

inline constexpr int kBackendVersion = 1;

struct Backend {
  int version;  // kBackendVersion
  void (*set_threads)(int threads);
  std::shared_ptr<const LatentModel::Impl> (*train)(const EncoderConfig& config, const TrainingWindows& windows,
                                                    const DatasetProvenance& dataset,
                                                    const TrainingCallbacks& callbacks,
                                                    std::vector<EpochMetrics>* epochs, bool* diverged);
  std::shared_ptr<const LatentModel::Impl> (*load)(const std::filesystem::path& file,
                                                   const ModelExpectations& expected);
  const ModelHeader& (*header)(const LatentModel::Impl& model);
  void (*save)(const LatentModel::Impl& model, const std::filesystem::path& file);
  void (*encode_gaussian)(const LatentModel::Impl& model, std::span<const float> windows, std::vector<float>* mean,
                          std::vector<float>* log_variance);
  std::vector<float> (*predict_validity)(const LatentModel::Impl& model, std::span<const float> latents);
  std::vector<double> (*reconstruction_error)(const LatentModel::Impl& model, std::span<const float> windows);
  std::shared_ptr<const void> (*make_masks)(const LatentModel::Impl& model, std::size_t samples, std::uint64_t seed);
  McStats (*mc_encode)(const LatentModel::Impl& model, const void* masks, std::span<const float> windows,
                       bool keep_samples, bool naive);
};

}  // namespace eqbench::latent

// The library's one exported symbol.
extern "C" const eqbench::latent::Backend* eqbench_latent_backend();
