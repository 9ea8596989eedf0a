// Inference with a trained latent model (LibTorch): the model file, deterministic and MC-dropout
// encodings, and the table of functions libeqbench_latent_torch.so exports (backend.hpp).
#include "network.hpp"

#include "backend.hpp"

#include <cmath>
#include <mutex>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/random.hpp"

namespace eqbench::latent {

namespace {

// Windows per chunk of a deterministic pass, and rows (windows x passes) per chunk of an MC pass:
// large enough for efficient matrix products, small enough to keep the activations in tens of MB.
constexpr std::int64_t kWindowsPerChunk = 256;
constexpr std::int64_t kMcRowsPerChunk = 8192;

using torch::indexing::Slice;

std::int64_t I64(std::size_t x) { return static_cast<std::int64_t>(x); }

// Windows [start, start + rows) of a whole number of windows of `length` samples (fewer at the end).
std::span<const float> Rows(std::span<const float> windows, std::size_t length, std::int64_t start, std::int64_t rows) {
  const std::size_t first = static_cast<std::size_t>(start) * length;
  return windows.subspan(first, std::min(static_cast<std::size_t>(rows) * length, windows.size() - first));
}

FrozenLinear Layer(std::vector<torch::Tensor>& tensors, std::size_t& next) {
  FrozenLinear layer{tensors[next], tensors[next + 1]};
  next += 2;
  return layer;
}

}  // namespace

void SetThreads(int threads) {
  torch::set_num_threads(threads);
  static std::once_flag interop;
  std::call_once(interop, [] {
    try {
      torch::set_num_interop_threads(1);  // allowed once, before any inter-op work
    } catch (const std::exception&) {
    }
  });
}

std::vector<TensorEntry> ArchitectureTensors(const EncoderConfig& c, std::size_t input_width) {
  const auto n = I64(input_width), l = I64(c.latent_dim), h1 = I64(c.hidden1), h2 = I64(c.hidden2),
             ch = I64(c.classifier_hidden), out = I64(c.encoder_outputs());
  std::vector<TensorEntry> tensors;
  auto linear = [&](const std::string& name, std::int64_t outputs, std::int64_t inputs) {
    tensors.push_back({name + ".weight", {outputs, inputs}});
    tensors.push_back({name + ".bias", {outputs}});
  };
  linear("encoder.1", h1, n);
  linear("encoder.2", h2, h1);
  linear("encoder.3", out, h2);
  linear("classifier.1", ch, l);
  linear("classifier.2", 1, ch);
  linear("decoder.1", h2, l);
  linear("decoder.2", h1, h2);
  linear("decoder.3", n, h1);
  if (c.lambda_area > 0.0) {
    linear("area.1", ch, l);
    linear("area.2", 1, ch);
  }
  return tensors;
}

InputFeatures FeaturesOf(const ModelHeader& header) {
  return InputFeatures(header.config.input, header.config.input_length, header.dataset.dt_ps, header.dataset.ui_ps);
}

LatentModel::Impl::Impl(ModelHeader model_header, std::vector<torch::Tensor> tensors)
    : header(std::move(model_header)), features(FeaturesOf(header)) {
  std::size_t next = 0;
  encoder1 = Layer(tensors, next);
  encoder2 = Layer(tensors, next);
  encoder3 = Layer(tensors, next);
  classifier1 = Layer(tensors, next);
  classifier2 = Layer(tensors, next);
  decoder1 = Layer(tensors, next);
  decoder2 = Layer(tensors, next);
  decoder3 = Layer(tensors, next);
  if (next < tensors.size()) {
    area1 = Layer(tensors, next);
    area2 = Layer(tensors, next);
  }
  const auto l = I64(header.config.latent_dim);
  encoder_mean = {encoder3.weight.index({Slice(0, l)}).contiguous(), encoder3.bias.index({Slice(0, l)}).contiguous()};
}

std::vector<torch::Tensor> LatentModel::Impl::Tensors() const {
  std::vector<torch::Tensor> tensors = {encoder1.weight,    encoder1.bias,    encoder2.weight,    encoder2.bias,
                                        encoder3.weight,    encoder3.bias,    classifier1.weight, classifier1.bias,
                                        classifier2.weight, classifier2.bias, decoder1.weight,    decoder1.bias,
                                        decoder2.weight,    decoder2.bias,    decoder3.weight,    decoder3.bias};
  if (area1.weight.defined()) tensors.insert(tensors.end(), {area1.weight, area1.bias, area2.weight, area2.bias});
  return tensors;
}

torch::Tensor FeatureTensor(const InputFeatures& features, std::span<const float> windows) {
  if (features.input() == InputTransform::kRaw) return WindowsTensor(windows, features.input_length());
  std::vector<float> values = features.Compute(windows);
  return torch::from_blob(values.data(), {I64(values.size() / features.width()), I64(features.width())},
                          torch::kFloat32)
      .clone();
}

torch::Tensor LatentModel::Impl::Input(std::span<const float> windows) const {
  return (FeatureTensor(features, windows) - header.input_mean) / header.input_std;
}

torch::Tensor WindowsTensor(std::span<const float> windows, std::size_t length) {
  return torch::from_blob(const_cast<float*>(windows.data()), {I64(windows.size() / length), I64(length)},
                          torch::kFloat32);
}

std::vector<float> ToVector(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kFloat32).contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

namespace {

const ModelHeader& Header(const LatentModel::Impl& model) { return model.header; }

std::shared_ptr<const LatentModel::Impl> Load(const std::filesystem::path& file, const ModelExpectations& expected) {
  const std::string where = file.string();
  ModelHeader header = ReadModelHeader(file, expected);
  std::size_t width = 0;
  try {
    width = FeaturesOf(header).width();
  } catch (const std::invalid_argument& e) {
    throw InputError(where, fmt::format("model header: the {} input cannot fold its windows: {}",
                                        InputTransformName(header.config.input), e.what()));
  }
  const std::vector<TensorEntry> architecture = ArchitectureTensors(header.config, width);
  if (header.tensors.size() != architecture.size())
    throw InputError(where, fmt::format("{} tensors, the '{}' architecture has {}", header.tensors.size(),
                                        KindName(header.config.kind), architecture.size()));
  for (std::size_t i = 0; i < architecture.size(); ++i) {
    const TensorEntry& have = header.tensors[i];
    const TensorEntry& want = architecture[i];
    if (have.name != want.name || have.shape != want.shape)
      throw InputError(where, fmt::format("tensor {} is '{}' [{}], the architecture needs '{}' [{}]", i + 1, have.name,
                                          fmt::join(have.shape, ", "), want.name, fmt::join(want.shape, ", ")));
  }
  const std::vector<float> payload = ReadModelPayload(file, header);
  std::vector<torch::Tensor> tensors;
  std::size_t offset = 0;
  for (const TensorEntry& entry : header.tensors) {
    tensors.push_back(
        torch::from_blob(const_cast<float*>(payload.data() + offset), entry.shape, torch::kFloat32).clone());
    offset += entry.elements();
  }
  return std::make_shared<const LatentModel::Impl>(std::move(header), std::move(tensors));
}

void Save(const LatentModel::Impl& model, const std::filesystem::path& file) {
  ModelHeader header = model.header;
  header.tensors = ArchitectureTensors(header.config, model.features.width());
  std::vector<float> payload;
  for (const torch::Tensor& t : model.Tensors()) {
    const std::vector<float> values = ToVector(t);
    payload.insert(payload.end(), values.begin(), values.end());
  }
  WriteModelFile(file, std::move(header), payload);
}

}  // namespace

void EncodeGaussian(const LatentModel::Impl& m, std::span<const float> windows, std::vector<float>* mean,
                    std::vector<float>* log_variance) {
  const std::size_t n = m.header.config.input_length;
  const std::size_t count = WindowCount(windows, n);
  torch::NoGradGuard no_grad;
  const auto l = I64(m.header.config.latent_dim);
  std::vector<torch::Tensor> means, log_variances;
  for (std::int64_t start = 0; start < I64(count); start += kWindowsPerChunk) {
    const torch::Tensor out = m.EncoderOutput(m.FirstLayer(m.Input(Rows(windows, n, start, kWindowsPerChunk))));
    means.push_back(out.index({Slice(), Slice(0, l)}));
    if (out.size(1) > l) log_variances.push_back(out.index({Slice(), Slice(l, 2 * l)}));
  }
  if (mean) *mean = ToVector(torch::cat(means));
  if (log_variance) *log_variance = log_variances.empty() ? std::vector<float>() : ToVector(torch::cat(log_variances));
}

namespace {

std::vector<float> PredictValidity(const LatentModel::Impl& m, std::span<const float> latents) {
  const std::size_t l = m.header.config.latent_dim;
  if (latents.empty() || latents.size() % l != 0)
    throw std::invalid_argument(
        fmt::format("PredictValidity: {} values are not latents of dimension {}", latents.size(), l));
  torch::NoGradGuard no_grad;
  const torch::Tensor z = WindowsTensor(latents, l);
  return ToVector(torch::sigmoid(m.ClassifierLogits(z)).reshape({-1}));
}

std::vector<double> ReconstructionError(const LatentModel::Impl& m, std::span<const float> windows) {
  const std::size_t n = m.header.config.input_length;
  const std::size_t count = WindowCount(windows, n);
  torch::NoGradGuard no_grad;
  const auto l = I64(m.header.config.latent_dim);
  std::vector<double> errors;
  for (std::int64_t start = 0; start < I64(count); start += kWindowsPerChunk) {
    const torch::Tensor normalized = m.Input(Rows(windows, n, start, kWindowsPerChunk));
    const torch::Tensor mu = m.EncoderOutput(m.FirstLayer(normalized)).index({Slice(), Slice(0, l)});
    const torch::Tensor mse = (m.Decode(mu) - normalized).pow(2).mean(1).to(torch::kFloat64).contiguous();
    errors.insert(errors.end(), mse.data_ptr<double>(), mse.data_ptr<double>() + mse.numel());
  }
  return errors;
}

// M dropout masks of 0 or 1/(1-p), on the outputs of the encoder's two hidden layers.
struct Masks {
  std::int64_t samples = 0;
  torch::Tensor first;   // M x 1 x hidden1
  torch::Tensor second;  // M x 1 x hidden2
};

std::shared_ptr<const void> MakeMasks(const LatentModel::Impl& m, std::size_t samples, std::uint64_t seed) {
  const EncoderConfig& c = m.header.config;
  const double keep = 1.0 - c.dropout;
  Rng rng(StreamSeed(seed, 0, "latent-mc-dropout-masks"));
  auto draw = [&](std::size_t width) {
    torch::Tensor mask = torch::empty({I64(samples), 1, I64(width)}, torch::kFloat32);
    float* values = mask.data_ptr<float>();
    for (std::int64_t i = 0; i < mask.numel(); ++i)
      values[i] = rng.Uniform() < keep ? static_cast<float>(1.0 / keep) : 0.0f;
    return mask;
  };
  auto masks = std::make_shared<Masks>();
  masks->samples = I64(samples);
  masks->first = draw(c.hidden1);
  masks->second = draw(c.hidden2);
  return masks;
}

// Mean, spread and sigma_unc of the passes' latents z (M x B x l), appended to `stats`.
void AppendStatistics(const torch::Tensor& z, bool keep_samples, std::vector<torch::Tensor>& samples, McStats& stats) {
  const torch::Tensor variance = z.var(0, /*unbiased=*/true);  // the 1/(M-1) covariance's diagonal
  const std::vector<float> mean = ToVector(z.mean(0));
  const std::vector<float> spread = ToVector(variance.sqrt());
  const torch::Tensor sigma = variance.to(torch::kFloat64).sum(1).sqrt().contiguous();
  stats.mean.insert(stats.mean.end(), mean.begin(), mean.end());
  stats.spread.insert(stats.spread.end(), spread.begin(), spread.end());
  stats.sigma_unc.insert(stats.sigma_unc.end(), sigma.data_ptr<double>(), sigma.data_ptr<double>() + sigma.numel());
  if (keep_samples) samples.push_back(z);
}

McStats Encode(const LatentModel::Impl& m, const Masks& masks, std::span<const float> windows, bool keep_samples) {
  const EncoderConfig& c = m.header.config;
  const std::size_t count = WindowCount(windows, c.input_length);
  torch::NoGradGuard no_grad;
  const std::int64_t passes = masks.samples;
  const auto h1 = I64(c.hidden1), h2 = I64(c.hidden2), l = I64(c.latent_dim);
  const std::int64_t chunk = std::max<std::int64_t>(1, kMcRowsPerChunk / passes);
  McStats stats;
  stats.count = count;
  stats.dim = c.latent_dim;
  std::vector<torch::Tensor> samples;
  for (std::int64_t start = 0; start < I64(count); start += chunk) {
    const torch::Tensor first = m.FirstLayer(m.Input(Rows(windows, c.input_length, start, chunk)));  // B x h1, once
    const std::int64_t b = first.size(0);
    // Every pass of every window in one product per layer: rows (pass, window).
    const torch::Tensor dropped1 = (first.unsqueeze(0) * masks.first).reshape({passes * b, h1});
    const torch::Tensor dropped2 =
        torch::relu(m.encoder2(dropped1)).reshape({passes, b, h2}).mul_(masks.second).reshape({passes * b, h2});
    AppendStatistics(m.encoder_mean(dropped2).reshape({passes, b, l}), keep_samples, samples, stats);
  }
  if (keep_samples) stats.samples = ToVector(torch::cat(samples, 1));
  return stats;
}

McStats EncodeNaive(const LatentModel::Impl& m, const Masks& masks, std::span<const float> windows, bool keep_samples) {
  const EncoderConfig& c = m.header.config;
  const std::size_t count = WindowCount(windows, c.input_length);
  torch::NoGradGuard no_grad;
  const torch::Tensor input = m.Input(windows);
  McStats stats;
  stats.count = count;
  stats.dim = c.latent_dim;
  std::vector<torch::Tensor> samples;
  std::vector<torch::Tensor> passes;
  for (std::int64_t pass = 0; pass < masks.samples; ++pass) {
    const torch::Tensor first = m.FirstLayer(input) * masks.first[pass];
    passes.push_back(m.encoder_mean(torch::relu(m.encoder2(first)) * masks.second[pass]));
  }
  AppendStatistics(torch::stack(passes), keep_samples, samples, stats);
  if (keep_samples) stats.samples = ToVector(samples.front());
  return stats;
}

McStats McEncode(const LatentModel::Impl& m, const void* masks, std::span<const float> windows, bool keep_samples,
                 bool naive) {
  const Masks& mc = *static_cast<const Masks*>(masks);
  return naive ? EncodeNaive(m, mc, windows, keep_samples) : Encode(m, mc, windows, keep_samples);
}

}  // namespace

}  // namespace eqbench::latent

extern "C" __attribute__((visibility("default"))) const eqbench::latent::Backend* eqbench_latent_backend() {
  using namespace eqbench::latent;
  static const Backend backend{.version = kBackendVersion,
                               .set_threads = SetThreads,
                               .train = TrainModel,
                               .load = Load,
                               .header = Header,
                               .save = Save,
                               .encode_gaussian = EncodeGaussian,
                               .predict_validity = PredictValidity,
                               .reconstruction_error = ReconstructionError,
                               .make_masks = MakeMasks,
                               .mc_encode = McEncode};
  return &backend;
}
