// Internal to the latent library (includes LibTorch): the trained network as frozen tensors, shared
// by the inference code (network.cpp) and the training code (training.cpp).
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "eqbench/latent/input_features.hpp"
#include "eqbench/latent/latent_model.hpp"

namespace eqbench::latent {

// One fully connected layer y = x W^T + b, frozen (no gradient).
struct FrozenLinear {
  torch::Tensor weight;  // out x in
  torch::Tensor bias;    // out

  // One row goes through a matrix-vector product: BLAS's gemv reads the weights about three times
  // faster than its gemm does for a single row (the memory-bound case of one window).
  torch::Tensor operator()(const torch::Tensor& x) const {
    return x.size(0) == 1 ? torch::addmv(bias, weight, x[0]).unsqueeze(0) : torch::addmm(bias, x, weight.t());
  }
};

// The names and shapes of a config's tensors, in the model file's order, for an input of
// `input_width` features per window.
std::vector<TensorEntry> ArchitectureTensors(const EncoderConfig& config, std::size_t input_width);

// What the first layer of a model with this header sees (its input transform on its windows' time base).
InputFeatures FeaturesOf(const ModelHeader& header);

struct LatentModel::Impl {
  ModelHeader header;
  InputFeatures features;
  FrozenLinear encoder1, encoder2, encoder3;  // n_x -> hidden1 -> hidden2 -> outputs (2l or l)
  FrozenLinear encoder_mean;                  // the mean rows of encoder3 (all of it for the autoencoders)
  FrozenLinear classifier1, classifier2;      // l -> classifier_hidden -> 1
  FrozenLinear decoder1, decoder2, decoder3;  // l -> hidden2 -> hidden1 -> input width
  FrozenLinear area1, area2;                  // l -> classifier_hidden -> 1 (only when lambda_area > 0)

  // Builds the network from tensors in ArchitectureTensors order (checked by the caller).
  Impl(ModelHeader header, std::vector<torch::Tensor> tensors);

  std::vector<torch::Tensor> Tensors() const;  // in ArchitectureTensors order

  // (features(d) - mean) / std of a whole number of windows: count x input width.
  torch::Tensor Input(std::span<const float> windows) const;
  // relu(encoder1(normalized)): the deterministic first layer, before any dropout.
  torch::Tensor FirstLayer(const torch::Tensor& normalized) const { return torch::relu(encoder1(normalized)); }
  // The encoder's full output from the first layer's output, dropout off.
  torch::Tensor EncoderOutput(const torch::Tensor& first) const { return encoder3(torch::relu(encoder2(first))); }
  torch::Tensor ClassifierLogits(const torch::Tensor& z) const { return classifier2(torch::relu(classifier1(z))); }
  torch::Tensor Decode(const torch::Tensor& z) const {
    return decoder3(torch::relu(decoder2(torch::relu(decoder1(z)))));
  }
};

// torch::set_num_threads, and once per process a single inter-op thread.
void SetThreads(int threads);

// The deterministic latent means (and the ib encoder's log-variances) of a batch of windows.
void EncodeGaussian(const LatentModel::Impl& model, std::span<const float> windows, std::vector<float>* mean,
                    std::vector<float>* log_variance);

// LatentModel::Train (training.cpp).
std::shared_ptr<const LatentModel::Impl> TrainModel(const EncoderConfig& config, const TrainingWindows& windows,
                                                    const DatasetProvenance& dataset,
                                                    const TrainingCallbacks& callbacks,
                                                    std::vector<EpochMetrics>* epochs, bool* diverged);

// The features of `windows` as a count x width tensor; raw windows are not copied (a read-only
// view of the caller's memory), the other transforms are computed into a new tensor.
torch::Tensor FeatureTensor(const InputFeatures& features, std::span<const float> windows);

// A read-only count x n tensor over caller memory (not copied; never written).
torch::Tensor WindowsTensor(std::span<const float> windows, std::size_t length);

std::vector<float> ToVector(const torch::Tensor& t);

}  // namespace eqbench::latent
