// The figures of an encoder on held-out windows (Table III, docs/latent.md "Encoder metrics"):
// silhouette, reconstruction MSE, accuracy, variational bounds on I(Z;Y) and I(Z;D_o), and the
// proxy's fidelity (rank correlation of its improvement with the true eye's).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eqbench/datasets/dataset.hpp"
#include "eqbench/latent/latent_model.hpp"

namespace eqbench::cli {

struct EncoderMetricsOptions {
  std::vector<int> units;              // held-out units
  std::size_t windows_per_unit = 200;  // raw windows per unit (plus equalized copies)
  std::size_t equalized_per_window = 1;
  std::size_t mc_samples = 100;
  std::uint64_t seed = 1;  // masks, copies and fidelity vectors
  std::size_t fidelity_windows_per_unit = 8;
  std::size_t fidelity_vectors = 16;  // random parameter vectors per fidelity window
  std::string fidelity_equalizer = "ctle-dfe4";
};

struct EncoderMetrics {
  std::string kind;
  std::size_t windows = 0;
  double valid_fraction = 0.0;
  double silhouette = 0.0;          // NaN when the windows hold one label only
  double reconstruction_mse = 0.0;  // per sample of the normalized window
  double accuracy = 0.0;
  double mi_zy_lower_bits = 0.0;          // H(Y) - cross-entropy of the classifier
  double mi_zd_upper_bits = 0.0;          // E KL(q(z|d) || r(z)), r the aggregate posterior's Gaussian
  double fidelity_spearman = 0.0;         // pooled over (window, vector) pairs
  double fidelity_spearman_within = 0.0;  // mean of the per-window rank correlations
  std::size_t fidelity_pairs = 0;
  double fidelity_closed_fraction =
      0.0;  // of the pairs, those whose equalized eye is closed (area 0): ties for the ranks

  nlohmann::json ToJson() const;
};

// The held-out windows' deterministic latent means (count x l) and labels: the projection figure's data.
struct HeldOutLatents {
  std::vector<float> means;
  std::vector<int> valid;
};

// Throws InputError for units the dataset lacks or a model that does not fit the dataset's windows.
// `latents`, when given, receives the held-out latents the figures were measured on.
EncoderMetrics MeasureEncoder(const latent::LatentModel& model, const Dataset& dataset,
                              const EncoderMetricsOptions& options, HeldOutLatents* latents = nullptr);

// Spearman's rank correlation (average ranks for ties); NaN when either side is constant or n < 3.
double Spearman(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace eqbench::cli
