// The latent proxy's encoder: its kinds (the paper's Information Bottleneck and the three ablation
// autoencoders of Table III) and every hyperparameter, with its default.
// docs/latent.md gives the architecture and the loss of each kind.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace eqbench::latent {

enum class EncoderKind {
  kIb,     // variational Information Bottleneck: BCE + beta KL + lambda_rec reconstruction
  kAe,     // plain autoencoder: reconstruction only (a validity probe is fitted on its frozen latents)
  kAeCls,  // autoencoder + classification head: BCE + lambda_rec reconstruction
  kCae,    // contractive autoencoder: reconstruction + lambda_contractive ||J||_F^2 (probe as for kAe)
};

// What the encoder's first layer sees of a window (docs/latent.md, "Input"; input_features.hpp
// computes it). The paper feeds the samples themselves; sorting them (the window's amplitude
// quantiles) forgets where each sample lies in time; the envelopes fold the window on the UI
// around the eye's centre, so the encoder sees the eye whatever the bit pattern and start phase.
enum class InputTransform {
  kRaw,        // the samples in time order (the paper)
  kSorted,     // the samples in increasing order
  kEnvelopes,  // per eye column, U_j - y_c and y_c - L_j, centred on the eye (2N features)
};

std::string_view InputTransformName(InputTransform input);  // "raw", "sorted", "envelopes"
std::vector<std::string> InputTransformNames();
std::optional<InputTransform> InputTransformFromName(std::string_view name);

std::string_view KindName(EncoderKind kind);  // "ib", "ae", "ae-cls", "cae"
std::optional<EncoderKind> KindFromName(std::string_view name);
std::vector<std::string> KindNames();

// The defaults are the paper's except two, without which the encoder does not learn the label on
// this repository's data (docs/latent.md, "What we measured"): the envelope input (the paper:
// raw samples) and the eye-area head (the paper has none).
struct EncoderConfig {
  EncoderKind kind = EncoderKind::kIb;
  InputTransform input = InputTransform::kEnvelopes;
  std::size_t input_length = 10000;    // n_x: samples per window
  std::size_t latent_dim = 11;         // l
  std::size_t hidden1 = 512;           // encoder n_x -> hidden1 -> hidden2 -> 2l (l for the autoencoders)
  std::size_t hidden2 = 256;           // the decoder mirrors it: l -> hidden2 -> hidden1 -> n_x
  std::size_t classifier_hidden = 64;  // classifier l -> 64 -> 1 (sigmoid)
  double beta = 0.01;                  // weight of KL(q(z|d) || N(0, I)) (ib only)
  double lambda_rec = 0.1;             // weight of the reconstruction MSE (ib, ae-cls; ae and cae: 1)
  double lambda_contractive = 0.01;    // weight of ||J_f(d)||_F^2 (cae only)
  double lambda_area = 1.0;            // weight of the eye-area regression head's MSE (0: no head)
  double dropout = 0.1;                // on the encoder's two hidden layers, in training and inference
  bool spectral_norm = true;           // every encoder and classifier weight divided by its spectral norm
  int spectral_norm_every = 5;         // training steps between power iterations (the paper: 5)
  double learning_rate = 1e-3;         // Adam
  std::size_t batch_size = 256;
  int epochs = 60;                  // the paper trains 200 (docs/latent.md: why 60)
  std::uint64_t seed = 1;           // torch::manual_seed, projections, reference sample
  std::size_t projections = 50;     // L: sliced-Wasserstein directions
  std::size_t mmd_reference = 256;  // valid training latents kept for the MMD distance
  int threads = 1;                  // torch intra-op threads (results depend on it)

  // True when usable; otherwise false with a one-line reason naming the field.
  bool IsValid(std::string* error) const;
  // The encoder's output width: 2l (mean and log-variance) for ib, l for the autoencoders.
  std::size_t encoder_outputs() const { return kind == EncoderKind::kIb ? 2 * latent_dim : latent_dim; }
};

// How many windows of `input_length` samples `windows` holds. Throws std::invalid_argument unless
// it holds a whole number (at least one) of them, every sample finite.
std::size_t WindowCount(std::span<const float> windows, std::size_t input_length);

}  // namespace eqbench::latent
