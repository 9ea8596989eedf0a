// Training of the latent encoder (the paper's "Network Architecture and Training"): the kinds'
// losses, spectral normalization by power iteration, Adam, validation per epoch, the last good
// checkpoint when a loss diverges, then the anchor and the distances' geometry.
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "network.hpp"

namespace eqbench::latent {

namespace {

using torch::indexing::Slice;

// Power iterations run once at initialization, so that the first steps already divide by a good
// estimate of each spectral norm (training then runs one every spectral_norm_every steps).
constexpr int kInitialPowerIterations = 10;
// The contractive penalty's finite-difference step in normalized input units: for ReLU networks
// ||f(x + e) - f(x)||^2 / s^2 with e ~ N(0, s^2 I) is an unbiased one-sample estimate of ||J||_F^2
// within a linear region.
constexpr double kContractiveStep = 1e-2;
// Bounds on the log-variance before exp(): keeps the KL finite for any reachable weights.
constexpr double kMinLogVariance = -30.0;
constexpr double kMaxLogVariance = 20.0;
// The ib encoder's initial log-variance: sigma = e^-3 = 0.05 (docs/latent.md, "Architecture").
constexpr double kInitialLogVariance = -6.0;
constexpr std::int64_t kEvaluationChunk = 256;

std::int64_t I64(std::size_t x) { return static_cast<std::int64_t>(x); }

// A trainable fully connected layer, optionally spectrally normalized: W / sigma(W), sigma
// estimated as u^T W v with u, v from power iteration (no gradient through u and v).
struct TrainableLinear {
  torch::Tensor weight;
  torch::Tensor bias;
  bool spectral = false;
  torch::Tensor u;
  torch::Tensor v;

  TrainableLinear(std::int64_t inputs, std::int64_t outputs, bool spectral_norm) : spectral(spectral_norm) {
    // PyTorch's default initialization of nn.Linear: U(-1/sqrt(fan_in), 1/sqrt(fan_in)).
    const double bound = 1.0 / std::sqrt(static_cast<double>(inputs));
    weight = (torch::rand({outputs, inputs}) * 2.0 - 1.0).mul_(bound).set_requires_grad(true);
    bias = (torch::rand({outputs}) * 2.0 - 1.0).mul_(bound).set_requires_grad(true);
    if (spectral) {
      u = torch::nn::functional::normalize(torch::randn({outputs}),
                                           torch::nn::functional::NormalizeFuncOptions().dim(0));
      for (int i = 0; i < kInitialPowerIterations; ++i) PowerIteration();
    }
  }

  // Zeroes the weights of output rows [first, last) and sets their biases to `value`: those
  // outputs start at `value` for every input.
  void ZeroRows(std::int64_t first, std::int64_t last, double value) {
    torch::NoGradGuard no_grad;
    weight.index({Slice(first, last)}).zero_();
    bias.index({Slice(first, last)}).fill_(value);
    if (spectral)
      for (int i = 0; i < kInitialPowerIterations; ++i) PowerIteration();
  }

  void PowerIteration() {
    torch::NoGradGuard no_grad;
    const auto options = torch::nn::functional::NormalizeFuncOptions().dim(0).eps(1e-12);
    v = torch::nn::functional::normalize(torch::mv(weight.t(), u), options);
    u = torch::nn::functional::normalize(torch::mv(weight, v), options);
  }

  torch::Tensor EffectiveWeight() const {
    if (!spectral) return weight;
    return weight / torch::dot(u, torch::mv(weight, v));
  }

  torch::Tensor operator()(const torch::Tensor& x) const { return torch::addmm(bias, x, EffectiveWeight().t()); }

  FrozenLinear Freeze() const {
    torch::NoGradGuard no_grad;
    return {EffectiveWeight().detach().clone(), bias.detach().clone()};
  }
};

// What a forward pass gives the loss.
struct Forward {
  torch::Tensor mean;
  torch::Tensor log_variance;  // ib only
  torch::Tensor z;             // the decoder's and classifier's input
};

// The losses of one batch, each a 0-d tensor.
struct Losses {
  torch::Tensor total, bce, kl, reconstruction, contractive, area;
};

// A batch: the normalized features, the labels (count x 1) and the standardized eye areas (count x
// 1; undefined without an area head).
struct Batch {
  torch::Tensor input, labels, area;
};

class Trainer {
 public:
  // `features`: the training windows' input features (count x width), before normalization.
  Trainer(const EncoderConfig& config, const torch::Tensor& features) : c_(config) {
    const bool sn = c_.spectral_norm;
    const auto n = features.size(1), l = I64(c_.latent_dim), h1 = I64(c_.hidden1), h2 = I64(c_.hidden2),
               ch = I64(c_.classifier_hidden);
    layers_.emplace_back(n, h1, sn);
    layers_.emplace_back(h1, h2, sn);
    layers_.emplace_back(h2, I64(c_.encoder_outputs()), sn);
    // The log-variance starts at kInitialLogVariance whatever the window: a random start gives
    // log-variances of +-20 with a 10,000-sample input (a first epoch spent undoing exp(20)), and
    // a start at the prior's unit variance buries the latent means, which a 1-Lipschitz encoder
    // keeps small, in noise the classifier cannot see through.
    if (c_.kind == EncoderKind::kIb) layers_.back().ZeroRows(l, 2 * l, kInitialLogVariance);
    layers_.emplace_back(l, ch, sn);
    layers_.emplace_back(ch, 1, sn);
    layers_.emplace_back(l, h2, false);  // the decoder is not part of the proxy: no Lipschitz bound
    layers_.emplace_back(h2, h1, false);
    layers_.emplace_back(h1, n, false);
    if (c_.lambda_area > 0.0) {  // the eye-area head, normalized like the classifier: it shapes the latent too
      layers_.emplace_back(l, ch, sn);
      layers_.emplace_back(ch, 1, sn);
    }
    // Normalization statistics of the training windows' features (all values, in double).
    const torch::Tensor x = features.to(torch::kFloat64);
    mean_ = x.mean().item<double>();
    std_ = x.std().item<double>();
    if (!(std_ > 1e-12)) std_ = 1.0;  // a constant training set: nothing to scale
  }

  double mean() const { return mean_; }
  double std() const { return std_; }

  std::vector<torch::Tensor> Parameters() const {
    std::vector<torch::Tensor> parameters;
    for (const TrainableLinear& layer : layers_) parameters.insert(parameters.end(), {layer.weight, layer.bias});
    return parameters;
  }

  void PowerIterations() {
    for (TrainableLinear& layer : layers_)
      if (layer.spectral) layer.PowerIteration();
  }

  // The parameters and power-iteration vectors, to return to after a diverged epoch.
  std::vector<torch::Tensor> Snapshot() const {
    torch::NoGradGuard no_grad;
    std::vector<torch::Tensor> state;
    for (const TrainableLinear& layer : layers_) {
      state.insert(state.end(), {layer.weight.detach().clone(), layer.bias.detach().clone()});
      if (layer.spectral) state.insert(state.end(), {layer.u.clone(), layer.v.clone()});
    }
    return state;
  }

  void Restore(const std::vector<torch::Tensor>& state) {
    torch::NoGradGuard no_grad;
    std::size_t next = 0;
    for (TrainableLinear& layer : layers_) {
      layer.weight.copy_(state[next++]);
      layer.bias.copy_(state[next++]);
      if (layer.spectral) {
        layer.u = state[next++].clone();
        layer.v = state[next++].clone();
      }
    }
  }

  Forward Encode(const torch::Tensor& normalized, bool train) const {
    const double p = c_.dropout;
    torch::Tensor h = torch::dropout(torch::relu(layers_[0](normalized)), p, train);
    h = torch::dropout(torch::relu(layers_[1](h)), p, train);
    const torch::Tensor out = layers_[2](h);
    const auto l = I64(c_.latent_dim);
    Forward f;
    f.mean = out.index({Slice(), Slice(0, l)});
    if (c_.kind == EncoderKind::kIb) {
      f.log_variance = out.index({Slice(), Slice(l, 2 * l)}).clamp(kMinLogVariance, kMaxLogVariance);
      // Reparameterization in training; the mean itself when evaluating.
      f.z = train ? f.mean + torch::exp(0.5 * f.log_variance) * torch::randn_like(f.mean) : f.mean;
    } else {
      f.z = f.mean;
    }
    return f;
  }

  torch::Tensor ClassifierLogits(const torch::Tensor& z) const { return layers_[4](torch::relu(layers_[3](z))); }
  torch::Tensor PredictedArea(const torch::Tensor& z) const { return layers_[9](torch::relu(layers_[8](z))); }
  torch::Tensor Decode(const torch::Tensor& z) const {
    return layers_[7](torch::relu(layers_[6](torch::relu(layers_[5](z)))));
  }

  // The loss of each kind (docs/latent.md, "Losses").
  Losses Loss(const Batch& batch, bool train) const {
    const torch::Tensor& normalized = batch.input;
    const Forward f = Encode(normalized, train);
    const torch::Tensor zero = torch::zeros({}, normalized.options());
    Losses losses{zero, zero, zero, zero, zero, zero};
    losses.reconstruction = torch::mse_loss(Decode(f.z), normalized);
    // ae and cae learn nothing from the labels: their validity probe (and area probe) see the latents detached.
    const bool supervised = c_.kind == EncoderKind::kIb || c_.kind == EncoderKind::kAeCls;
    const torch::Tensor z_heads = supervised ? f.z : f.z.detach();
    losses.bce = torch::binary_cross_entropy_with_logits(ClassifierLogits(z_heads), batch.labels);
    if (c_.lambda_area > 0.0) losses.area = torch::mse_loss(PredictedArea(z_heads), batch.area);
    switch (c_.kind) {
      case EncoderKind::kIb:
        losses.kl = (0.5 * (f.mean.pow(2) + f.log_variance.exp() - 1.0 - f.log_variance).sum(1)).mean();
        losses.total =
            losses.bce + c_.beta * losses.kl + c_.lambda_rec * losses.reconstruction + c_.lambda_area * losses.area;
        break;
      case EncoderKind::kAeCls:
        losses.total = losses.bce + c_.lambda_rec * losses.reconstruction + c_.lambda_area * losses.area;
        break;
      case EncoderKind::kCae: {
        const torch::Tensor clean = Encode(normalized, false).mean;
        const torch::Tensor shifted = Encode(normalized + kContractiveStep * torch::randn_like(normalized), false).mean;
        losses.contractive = (shifted - clean).pow(2).sum(1).mean() / (kContractiveStep * kContractiveStep);
        losses.total = losses.reconstruction + c_.lambda_contractive * losses.contractive + losses.bce + losses.area;
        break;
      }
      case EncoderKind::kAe: losses.total = losses.reconstruction + losses.bce + losses.area; break;
    }
    return losses;
  }

  // Validation figures of the deterministic network (dropout off).
  void Validate(const WindowSet& validation, const torch::Tensor& features, EpochMetrics& metrics) const {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    metrics.validation_bce = metrics.validation_accuracy = metrics.validation_reconstruction = nan;
    if (validation.count() == 0) return;
    torch::NoGradGuard no_grad;
    const torch::Tensor& x = features;
    const torch::Tensor y = Labels(validation);
    double bce = 0.0, correct = 0.0, reconstruction = 0.0;
    for (std::int64_t start = 0; start < x.size(0); start += kEvaluationChunk) {
      const torch::Tensor xb = Normalize(x.index({Slice(start, start + kEvaluationChunk)}));
      const torch::Tensor yb = y.index({Slice(start, start + kEvaluationChunk)});
      const torch::Tensor z = Encode(xb, false).mean;
      const torch::Tensor logits = ClassifierLogits(z);
      const auto rows = static_cast<double>(xb.size(0));
      bce += rows * torch::binary_cross_entropy_with_logits(logits, yb).item<double>();
      correct += (logits.gt(0.0).to(torch::kFloat32) == yb).sum().item<double>();
      reconstruction += rows * torch::mse_loss(Decode(z), xb).item<double>();
    }
    const auto count = static_cast<double>(validation.count());
    metrics.validation_bce = bce / count;
    metrics.validation_accuracy = correct / count;
    metrics.validation_reconstruction = reconstruction / count;
  }

  torch::Tensor Normalize(const torch::Tensor& features) const { return (features - mean_) / std_; }

  static torch::Tensor Labels(const WindowSet& set) {
    std::vector<float> labels(set.valid.begin(), set.valid.end());
    return torch::tensor(labels, torch::kFloat32).reshape({-1, 1});
  }

  // The eye areas standardized by the training windows' mean and standard deviation (count x 1).
  static torch::Tensor StandardizedAreas(const WindowSet& set, const WindowSet& train) {
    const torch::Tensor reference = torch::tensor(train.area_mv_ps, torch::kFloat64);
    const double mean = reference.mean().item<double>();
    double std = reference.std().item<double>();
    if (!(std > 1e-12)) std = 1.0;
    return ((torch::tensor(set.area_mv_ps, torch::kFloat64) - mean) / std).to(torch::kFloat32).reshape({-1, 1});
  }

  std::vector<torch::Tensor> FrozenTensors() const {
    std::vector<torch::Tensor> tensors;
    for (const TrainableLinear& layer : layers_) {
      const FrozenLinear frozen = layer.Freeze();
      tensors.insert(tensors.end(), {frozen.weight, frozen.bias});
    }
    return tensors;
  }

 private:
  EncoderConfig c_;
  std::vector<TrainableLinear> layers_;  // encoder 1-3, classifier 1-2, decoder 1-3, area head 1-2 (if any)
  double mean_ = 0.0;
  double std_ = 1.0;
};

void CheckTrainingInput(const EncoderConfig& config, const TrainingWindows& windows) {
  std::string error;
  if (!config.IsValid(&error)) throw std::invalid_argument("encoder config: " + error);
  for (const WindowSet* set : {&windows.train, &windows.validation}) {
    if (set->count() > 0 && set->length != config.input_length)
      throw std::invalid_argument(
          fmt::format("training windows of {} samples for an encoder of {}", set->length, config.input_length));
    if (set->samples.size() != set->count() * set->length)
      throw std::invalid_argument("training windows: samples and labels disagree");
  }
  if (config.lambda_area > 0.0 && windows.train.area_mv_ps.size() != windows.train.count())
    throw std::invalid_argument("training windows: an area head needs every window's eye area");
  if (windows.train.count() == 0) throw std::invalid_argument("no training windows");
  if (windows.train.valid_fraction() == 0.0)
    throw std::invalid_argument("no training window is valid: the anchor needs valid windows");
}

}  // namespace

std::shared_ptr<const LatentModel::Impl> TrainModel(const EncoderConfig& config, const TrainingWindows& windows,
                                                    const DatasetProvenance& dataset,
                                                    const TrainingCallbacks& callbacks,
                                                    std::vector<EpochMetrics>* epochs_out, bool* diverged_out) {
  CheckTrainingInput(config, windows);
  SetThreads(config.threads);
  torch::manual_seed(config.seed);
  const WindowSet& train = windows.train;
  // Every window's features once (a view of the samples for the raw input).
  const InputFeatures features(config.input, config.input_length, dataset.dt_ps, dataset.ui_ps);
  const torch::Tensor x = FeatureTensor(features, train.samples);
  const torch::Tensor validation_x =
      windows.validation.count() > 0 ? FeatureTensor(features, windows.validation.samples) : torch::Tensor();
  Trainer trainer(config, x);
  torch::optim::Adam adam(trainer.Parameters(), torch::optim::AdamOptions(config.learning_rate));

  const torch::Tensor y = Trainer::Labels(train);
  const torch::Tensor area = config.lambda_area > 0.0 ? Trainer::StandardizedAreas(train, train) : torch::Tensor();
  const auto count = I64(train.count());
  const auto batch = I64(config.batch_size);
  const std::size_t batches = static_cast<std::size_t>((count + batch - 1) / batch);

  std::vector<EpochMetrics> epochs;
  std::vector<torch::Tensor> checkpoint = trainer.Snapshot();  // the initial weights: epoch 0
  int completed = 0;
  std::int64_t step = 0;
  bool diverged = false;
  for (int epoch = 1; epoch <= config.epochs && !diverged; ++epoch) {
    const auto start = std::chrono::steady_clock::now();
    EpochMetrics metrics;
    metrics.epoch = epoch;
    const torch::Tensor order = torch::randperm(count, torch::kInt64);
    double loss = 0.0, bce = 0.0, kl = 0.0, reconstruction = 0.0, contractive = 0.0, area_mse = 0.0;
    for (std::size_t b = 0; b < batches; ++b) {
      const torch::Tensor rows = order.index({Slice(I64(b) * batch, (I64(b) + 1) * batch)});
      if (config.spectral_norm && step % config.spectral_norm_every == 0) trainer.PowerIterations();
      const Batch data{trainer.Normalize(x.index_select(0, rows)), y.index_select(0, rows),
                       area.defined() ? area.index_select(0, rows) : torch::Tensor()};
      const Losses losses = trainer.Loss(data, true);
      const double value = losses.total.item<double>();
      if (!std::isfinite(value)) {
        diverged = true;
        break;
      }
      adam.zero_grad();
      losses.total.backward();
      adam.step();
      ++step;
      const auto weight = static_cast<double>(rows.size(0)) / static_cast<double>(count);
      loss += weight * value;
      bce += weight * losses.bce.item<double>();
      kl += weight * losses.kl.item<double>();
      reconstruction += weight * losses.reconstruction.item<double>();
      contractive += weight * losses.contractive.item<double>();
      area_mse += weight * losses.area.item<double>();
      if (callbacks.batch_done) callbacks.batch_done(epoch, b + 1, batches);
    }
    if (diverged) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      metrics.loss = metrics.bce = metrics.kl = metrics.reconstruction = metrics.contractive = metrics.area = nan;
      metrics.validation_bce = metrics.validation_accuracy = metrics.validation_reconstruction = nan;
      metrics.diverged = true;
      trainer.Restore(checkpoint);
    } else {
      metrics.loss = loss;
      metrics.bce = bce;
      metrics.kl = kl;
      metrics.reconstruction = reconstruction;
      metrics.contractive = contractive;
      metrics.area = area_mse;
      trainer.Validate(windows.validation, validation_x, metrics);
      checkpoint = trainer.Snapshot();
      completed = epoch;
    }
    metrics.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    epochs.push_back(metrics);
    if (callbacks.epoch_done) callbacks.epoch_done(metrics);
  }

  ModelHeader header;
  header.config = config;
  header.dataset = dataset;
  header.input_mean = trainer.mean();
  header.input_std = trainer.std();
  header.epochs_completed = completed;
  if (diverged) header.diverged_at_epoch = completed + 1;
  header.train_windows = train.count();
  header.validation_windows = windows.validation.count();
  for (auto it = epochs.rbegin(); it != epochs.rend(); ++it)
    if (!it->diverged) {
      header.last_epoch = *it;
      break;
    }
  header.tensors = ArchitectureTensors(config, features.width());
  // The anchor and the distances' geometry from the frozen network's deterministic latents.
  auto model = std::make_shared<LatentModel::Impl>(header, trainer.FrozenTensors());
  std::vector<float> latents;
  EncodeGaussian(*model, train.samples, &latents, nullptr);
  model->header.geometry =
      LatentGeometry::FromLatents(std::vector<double>(latents.begin(), latents.end()), config.latent_dim, train.valid,
                                  config.projections, config.mmd_reference, config.seed);
  *epochs_out = std::move(epochs);
  *diverged_out = diverged;
  return model;
}

}  // namespace eqbench::latent
