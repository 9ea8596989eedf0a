#include "eqbench/rl_common/blocks.hpp"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>

namespace eqbench::rl {

namespace F = torch::nn::functional;

namespace {

torch::Tensor Normalized(const torch::Tensor& x) {
  return F::normalize(x, F::NormalizeFuncOptions().dim(0).eps(1e-12));
}

// Whether the Bellman target has a bootstrap term (some transition is not terminal).
bool Bootstraps(const torch::Tensor& next_actions) { return next_actions.defined(); }

// Target samples r + γ (1 - done) Z_target(s', a') ([B, N]), or r ([B, 1]) when nothing bootstraps.
torch::Tensor TargetSamples(const Transitions& batch, const torch::Tensor& next_actions, ReturnCriticImpl& target,
                            double gamma) {
  const torch::Tensor rewards = batch.rewards.unsqueeze(1);
  if (!Bootstraps(next_actions)) return rewards;
  torch::NoGradGuard no_grad;
  const torch::Tensor next = target.Quantiles(batch.next_states, next_actions);
  return rewards + gamma * (1.0 - batch.done).unsqueeze(1) * next;
}

class QuantileCriticImpl final : public ReturnCriticImpl {
 public:
  explicit QuantileCriticImpl(const CriticOptions& o) : kappa_(o.huber_kappa) {
    net_ = register_module("net",
                           Mlp(MlpOptions{.inputs = o.states + o.actions, .hidden = o.hidden, .outputs = o.quantiles}));
    taus_ = register_buffer("taus", QuantileMidpoints(o.quantiles));
  }
  torch::Tensor Quantiles(const torch::Tensor& states, const torch::Tensor& actions) override {
    return std::get<0>(net_->forward(CriticInput(states, actions)).sort(-1));
  }
  torch::Tensor Loss(const Transitions& batch, const torch::Tensor& next_actions, ReturnCriticImpl& target,
                     double gamma, at::Generator&) override {
    // Output i is trained towards the τ_i-quantile (unsorted: sorting would swap their targets).
    const torch::Tensor predictions = net_->forward(CriticInput(batch.states, batch.actions));
    return QuantileHuberLoss(predictions, taus_, TargetSamples(batch, next_actions, target, gamma), kappa_);
  }

 private:
  double kappa_;
  Mlp net_{nullptr};
  torch::Tensor taus_;
};

class ValueCriticImpl final : public ReturnCriticImpl {
 public:
  explicit ValueCriticImpl(const CriticOptions& o) {
    net_ = register_module("net", Mlp(MlpOptions{.inputs = o.states, .hidden = o.hidden, .outputs = 1}));
  }
  torch::Tensor Quantiles(const torch::Tensor& states, const torch::Tensor& /*actions: V(s)*/) override {
    return net_->forward(states);
  }
  torch::Tensor Loss(const Transitions& batch, const torch::Tensor& next_actions, ReturnCriticImpl& target,
                     double gamma, at::Generator&) override {
    const torch::Tensor targets = TargetSamples(batch, next_actions, target, gamma);  // [B, 1]
    return F::mse_loss(net_->forward(batch.states), targets);
  }

 private:
  Mlp net_{nullptr};
};

class CategoricalCriticImpl final : public ReturnCriticImpl {
 public:
  explicit CategoricalCriticImpl(const CriticOptions& o) {
    net_ = register_module("net",
                           Mlp(MlpOptions{.inputs = o.states + o.actions, .hidden = o.hidden, .outputs = o.quantiles}));
    atoms_ = register_buffer("atoms", torch::linspace(-o.support, o.support, o.quantiles));
    taus_ = register_buffer("taus", QuantileMidpoints(o.quantiles));
  }
  torch::Tensor Probabilities(const torch::Tensor& states, const torch::Tensor& actions) {
    return torch::softmax(net_->forward(CriticInput(states, actions)), -1);
  }
  // The inverse of the categorical CDF at τ_i: the smallest atom whose cumulative probability reaches τ_i.
  torch::Tensor Quantiles(const torch::Tensor& states, const torch::Tensor& actions) override {
    const torch::Tensor cdf = Probabilities(states, actions).cumsum(-1).contiguous();
    const torch::Tensor levels = taus_.unsqueeze(0).expand_as(cdf).contiguous();
    const torch::Tensor index = torch::searchsorted(cdf, levels).clamp_max(atoms_.size(0) - 1);
    return atoms_.index({index});
  }
  torch::Tensor Loss(const Transitions& batch, const torch::Tensor& next_actions, ReturnCriticImpl& target,
                     double gamma, at::Generator&) override {
    torch::Tensor projected;
    {
      torch::NoGradGuard no_grad;
      const std::int64_t n = atoms_.size(0);
      if (Bootstraps(next_actions)) {
        auto& categorical = dynamic_cast<CategoricalCriticImpl&>(target);
        projected = ProjectCategorical(batch.rewards, batch.done,
                                       categorical.Probabilities(batch.next_states, next_actions), atoms_, gamma);
      } else {  // terminal: the whole mass at r, whatever the next distribution
        projected = ProjectCategorical(batch.rewards, torch::ones_like(batch.rewards),
                                       torch::full({batch.rewards.size(0), n}, 1.0 / n, batch.rewards.options()),
                                       atoms_, gamma);
      }
    }
    const torch::Tensor log_probs = torch::log_softmax(net_->forward(CriticInput(batch.states, batch.actions)), -1);
    return -(projected * log_probs).sum(-1).mean();
  }

 private:
  Mlp net_{nullptr};
  torch::Tensor atoms_;
  torch::Tensor taus_;
};

// Implicit quantile network (Dabney et al. 2018): Z_τ(s, a) = f(ψ(s, a) ⊙ φ(τ)) with the cosine
// embedding φ(τ) = ReLU(W [cos(π k τ)]_{k=0..K-1} + b). Its cost grows with the number of levels it
// is read at, so it is trained on kIqnSamples random levels per transition (Dabney et al.'s N = 8)
// and read at kIqnLevels midpoints (CVaR_0.1 then averages the two lowest, τ = 0.025 and 0.075).
constexpr std::int64_t kIqnSamples = 8;
constexpr std::int64_t kIqnLevels = 20;

class IqnCriticImpl final : public ReturnCriticImpl {
 public:
  explicit IqnCriticImpl(const CriticOptions& o) : kappa_(o.huber_kappa), embedding_(o.cosine_embedding) {
    const std::int64_t width = o.hidden.front();
    psi_ = register_module("psi", torch::nn::Linear(o.states + o.actions, width));
    phi_ = register_module("phi", torch::nn::Linear(o.cosine_embedding, width));
    head_ = register_module(
        "head",
        Mlp(MlpOptions{
            .inputs = width, .hidden = std::vector<std::int64_t>(o.hidden.begin() + 1, o.hidden.end()), .outputs = 1}));
    levels_ = register_buffer("levels", QuantileMidpoints(kIqnLevels));
  }
  // Z at levels `taus`, [B, T] (per transition) or [T] (the same for all) -> [B, T].
  torch::Tensor Values(const torch::Tensor& states, const torch::Tensor& actions, const torch::Tensor& taus) {
    const torch::Tensor state_action = torch::relu(psi_->forward(CriticInput(states, actions)));  // [B, H]
    const torch::Tensor k = torch::arange(embedding_, taus.options());
    const torch::Tensor level = torch::relu(phi_->forward(torch::cos(std::numbers::pi * taus.unsqueeze(-1) * k)));
    const torch::Tensor joint =
        state_action.unsqueeze(1) * (taus.dim() == 1 ? level.unsqueeze(0) : level);  // [B, T, H]
    return head_->forward(joint).squeeze(-1);
  }
  torch::Tensor Quantiles(const torch::Tensor& states, const torch::Tensor& actions) override {
    return std::get<0>(Values(states, actions, levels_).sort(-1));
  }
  torch::Tensor Loss(const Transitions& batch, const torch::Tensor& next_actions, ReturnCriticImpl& target,
                     double gamma, at::Generator& generator) override {
    const torch::Tensor taus = torch::rand({batch.states.size(0), kIqnSamples}, generator, batch.states.options());
    return QuantileHuberLoss(Values(batch.states, batch.actions, taus), taus,
                             TargetSamples(batch, next_actions, target, gamma), kappa_);
  }

 private:
  double kappa_;
  std::int64_t embedding_;
  torch::nn::Linear psi_{nullptr};
  torch::nn::Linear phi_{nullptr};
  Mlp head_{nullptr};
  torch::Tensor levels_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------

at::Generator SeedTorch(sdk::Rng& rng) {
  torch::manual_seed(rng.engine()());
  return at::detail::createCPUGenerator(rng.engine()());
}

void UseThreads(int threads) {
  if (torch::get_num_threads() != threads) torch::set_num_threads(threads);
}

Normalization ParseNormalization(std::string_view name) {
  if (name == "none") return Normalization::kNone;
  if (name == "spectral") return Normalization::kSpectral;
  if (name == "batchnorm") return Normalization::kBatchNorm;
  if (name == "layernorm") return Normalization::kLayerNorm;
  throw std::invalid_argument("unknown normalization '" + std::string(name) +
                              "' (none, spectral, batchnorm, layernorm)");
}

SpectralLinearImpl::SpectralLinearImpl(std::int64_t inputs, std::int64_t outputs) {
  linear_ = register_module("linear", torch::nn::Linear(inputs, outputs));
  u_ = register_buffer("u", Normalized(torch::randn({outputs})));
}

torch::Tensor SpectralLinearImpl::NormalizedWeight() {
  const torch::Tensor& weight = linear_->weight;
  torch::Tensor v;
  {
    torch::NoGradGuard no_grad;
    if (is_training()) u_.copy_(Normalized(weight.mv(Normalized(weight.t().mv(u_)))));
    v = Normalized(weight.t().mv(u_));
  }
  // σ = uᵀ W v, differentiated through W only. Dividing by max(1, σ) bounds the layer's Lipschitz
  // constant by 1 without scaling up a weight whose σ is below 1: W / σ (exactly 1) divides by ~0
  // when a layer's weights decay, as they do under the PAC-Bayes penalty on a constant input.
  return weight / torch::clamp_min(torch::dot(u_, weight.mv(v)), 1.0);
}

double SpectralLinearImpl::SpectralNormEstimate() const {
  torch::NoGradGuard no_grad;
  const torch::Tensor& weight = linear_->weight;
  return torch::dot(u_, weight.mv(Normalized(weight.t().mv(u_)))).item<double>();
}

torch::Tensor SpectralLinearImpl::forward(const torch::Tensor& x) {
  return F::linear(x, NormalizedWeight(), linear_->bias);
}

MlpImpl::MlpImpl(const MlpOptions& options) {
  layers_ = register_module("layers", torch::nn::Sequential());
  const auto add_linear = [&](std::int64_t inputs, std::int64_t outputs) {
    if (options.normalization == Normalization::kSpectral)
      layers_->push_back(SpectralLinear(inputs, outputs));
    else
      layers_->push_back(torch::nn::Linear(inputs, outputs));
  };
  std::int64_t width = options.inputs;
  for (std::int64_t hidden : options.hidden) {
    add_linear(width, hidden);
    if (options.normalization == Normalization::kBatchNorm) layers_->push_back(torch::nn::BatchNorm1d(hidden));
    if (options.normalization == Normalization::kLayerNorm)
      layers_->push_back(torch::nn::LayerNorm(torch::nn::LayerNormOptions({hidden})));
    layers_->push_back(torch::nn::ReLU());
    if (options.dropout > 0.0) layers_->push_back(torch::nn::Dropout(options.dropout));
    width = hidden;
  }
  add_linear(width, options.outputs);
}

torch::Tensor MlpImpl::forward(torch::Tensor x) { return layers_->forward(x); }

double MlpImpl::LipschitzBound() {
  torch::NoGradGuard no_grad;
  double bound = 1.0;
  for (const auto& layer : layers_->children()) {
    torch::Tensor weight;
    if (auto* linear = layer->as<torch::nn::Linear>()) weight = linear->weight;
    if (auto* spectral = layer->as<SpectralLinear>()) {
      const bool training = spectral->is_training();
      spectral->eval();  // no power-iteration step for a report
      weight = spectral->NormalizedWeight();
      spectral->train(training);
    }
    if (weight.defined()) bound *= at::linalg_svdvals(weight.to(torch::kDouble)).max().item<double>();
  }
  return bound;
}

ActionBound ParseActionBound(std::string_view name) {
  if (name == "clip") return ActionBound::kClip;
  if (name == "squash") return ActionBound::kSquash;
  throw std::invalid_argument("unknown action bound '" + std::string(name) + "' (clip, squash)");
}

GaussianPolicyImpl::GaussianPolicyImpl(const GaussianPolicyOptions& options) : options_(options) {
  MlpOptions body = options.body;
  body.inputs = options.states;
  body.outputs = 2 * options.actions;
  body_ = register_module("body", Mlp(body));
}

GaussianPolicyImpl::Distribution GaussianPolicyImpl::forward(const torch::Tensor& states) {
  const torch::Tensor out = body_->forward(states);
  const torch::Tensor head = out.narrow(-1, 0, options_.actions);
  const torch::Tensor spread = out.narrow(-1, options_.actions, options_.actions);
  const double log_min = std::log(options_.min_std), log_max = std::log(options_.max_std);
  return {.mean = head + 0.5, .log_std = log_min + (log_max - log_min) * torch::sigmoid(spread)};
}

torch::Tensor GaussianPolicyImpl::Bound(const torch::Tensor& u) const {
  return options_.bound == ActionBound::kClip ? u.clamp(0.0, 1.0) : torch::sigmoid(4.0 * (u - 0.5));
}

torch::Tensor GaussianPolicyImpl::Answer(const torch::Tensor& states) { return Bound(forward(states).mean); }

namespace {
// mean and log std broadcast against draws [B, S, d] when there are S per state.
std::pair<torch::Tensor, torch::Tensor> Broadcast(const GaussianPolicyImpl::Distribution& d,
                                                  const torch::Tensor& like) {
  if (like.dim() == d.mean.dim() + 1) return {d.mean.unsqueeze(1), d.log_std.unsqueeze(1)};
  return {d.mean, d.log_std};
}
}  // namespace

torch::Tensor GaussianPolicyImpl::Sample(const Distribution& distribution, const torch::Tensor& noise) {
  const auto [mean, log_std] = Broadcast(distribution, noise);
  return mean + log_std.exp() * noise;
}

torch::Tensor GaussianPolicyImpl::LogProb(const Distribution& distribution, const torch::Tensor& u) {
  const auto [mean, log_std] = Broadcast(distribution, u);
  const torch::Tensor z = (u - mean) * (-log_std).exp();
  return (-0.5 * z * z - log_std - 0.5 * std::log(2.0 * std::numbers::pi)).sum(-1);
}

torch::Tensor GaussianPolicyImpl::Entropy(const Distribution& distribution) {
  return (distribution.log_std + 0.5 * (1.0 + std::log(2.0 * std::numbers::pi))).sum(-1);
}

// ---------------------------------------------------------------------------------------------

torch::Tensor QuantileMidpoints(std::int64_t n, torch::TensorOptions options) {
  return (2.0 * torch::arange(1, n + 1, options) - 1.0) / (2.0 * static_cast<double>(n));
}

torch::Tensor QuantileHuberLoss(const torch::Tensor& predictions, const torch::Tensor& taus,
                                const torch::Tensor& targets, double kappa) {
  const torch::Tensor delta = targets.unsqueeze(1) - predictions.unsqueeze(2);  // [B, N, M]: T_j - θ_i
  const torch::Tensor magnitude = delta.abs();
  const torch::Tensor huber = torch::where(magnitude <= kappa, 0.5 * delta * delta, kappa * (magnitude - 0.5 * kappa));
  const torch::Tensor levels = taus.dim() == 1 ? taus.view({1, -1, 1}) : taus.unsqueeze(2);
  const torch::Tensor weight = (levels - (delta.detach() < 0).to(delta.scalar_type())).abs();
  return (weight * huber).mean();
}

torch::Tensor ProjectCategorical(const torch::Tensor& rewards, const torch::Tensor& done,
                                 const torch::Tensor& next_probs, const torch::Tensor& atoms, double gamma) {
  const std::int64_t batch = rewards.size(0), n = atoms.size(0);
  const double v_min = atoms[0].item<double>(), v_max = atoms[n - 1].item<double>();
  const double spacing = (v_max - v_min) / static_cast<double>(n - 1);
  const torch::Tensor shifted =
      (rewards.unsqueeze(1) + gamma * (1.0 - done).unsqueeze(1) * atoms.unsqueeze(0)).clamp(v_min, v_max);
  const torch::Tensor position = ((shifted - v_min) / spacing).clamp(0.0, static_cast<double>(n - 1));
  const torch::Tensor lower = position.floor(), upper = position.ceil();
  // On an atom (lower == upper) the whole mass stays there.
  const torch::Tensor lower_weight = (upper - position) + (lower == upper).to(position.scalar_type());
  const torch::Tensor upper_weight = position - lower;
  const torch::Tensor offset = (torch::arange(batch, torch::kLong) * n).unsqueeze(1);
  torch::Tensor projected = torch::zeros({batch * n}, next_probs.options());
  projected.index_add_(0, (lower.to(torch::kLong) + offset).view(-1), (next_probs * lower_weight).view(-1));
  projected.index_add_(0, (upper.to(torch::kLong) + offset).view(-1), (next_probs * upper_weight).view(-1));
  return projected.view({batch, n});
}

CriticKind ParseCriticKind(std::string_view name) {
  if (name == "quantile") return CriticKind::kQuantile;
  if (name == "value") return CriticKind::kValue;
  if (name == "categorical") return CriticKind::kCategorical;
  if (name == "iqn") return CriticKind::kIqn;
  throw std::invalid_argument("unknown critic '" + std::string(name) + "' (quantile, value, categorical, iqn)");
}

std::shared_ptr<ReturnCriticImpl> MakeCritic(const CriticOptions& options) {
  switch (options.kind) {
    case CriticKind::kQuantile: return std::make_shared<QuantileCriticImpl>(options);
    case CriticKind::kValue: return std::make_shared<ValueCriticImpl>(options);
    case CriticKind::kCategorical: return std::make_shared<CategoricalCriticImpl>(options);
    case CriticKind::kIqn: return std::make_shared<IqnCriticImpl>(options);
  }
  throw std::invalid_argument("MakeCritic: unknown critic kind");
}

torch::Tensor CriticInput(const torch::Tensor& states, const torch::Tensor& actions) {
  return torch::cat({states, 2.0 * actions - 1.0}, -1);
}

// ---------------------------------------------------------------------------------------------

RiskKind ParseRiskKind(std::string_view name) {
  if (name == "cvar") return RiskKind::kCvar;
  if (name == "mean-var") return RiskKind::kMeanVariance;
  if (name == "expectile") return RiskKind::kExpectile;
  if (name == "var") return RiskKind::kVar;
  if (name == "mean") return RiskKind::kMean;
  throw std::invalid_argument("unknown risk measure '" + std::string(name) +
                              "' (cvar, mean-var, expectile, var, mean)");
}

torch::Tensor RiskMeasure::operator()(const torch::Tensor& quantiles) const {
  const std::int64_t n = quantiles.size(-1);
  const std::int64_t tail = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::floor(parameter * n + 1e-9)));
  switch (kind) {
    case RiskKind::kCvar: return quantiles.narrow(-1, 0, std::min(tail, n)).mean(-1);
    case RiskKind::kVar: return quantiles.select(-1, std::min(tail, n) - 1);
    case RiskKind::kMean: return quantiles.mean(-1);
    case RiskKind::kMeanVariance: {
      const torch::Tensor mean = quantiles.mean(-1, /*keepdim=*/true);
      return mean.squeeze(-1) - parameter * (quantiles - mean).pow(2).mean(-1);
    }
    case RiskKind::kExpectile: {
      // e = Σ w z / Σ w with w = τ above e and 1 - τ below: the expectile's fixed point, reached by
      // iterating from the mean (iteratively reweighted least squares; 64 steps exceed float precision).
      torch::Tensor e = quantiles.mean(-1, /*keepdim=*/true);
      for (int step = 0; step < 64; ++step) {
        const torch::Tensor w = torch::where(quantiles > e, parameter, 1.0 - parameter).to(quantiles.scalar_type());
        e = (w * quantiles).sum(-1, true) / w.sum(-1, true);
      }
      return e.squeeze(-1);
    }
  }
  throw std::invalid_argument("RiskMeasure: unknown kind");
}

// ---------------------------------------------------------------------------------------------

namespace {
// ρ(Z(s_b, bound(u_bk))) for draws u [B, S, d]: [B, S].
torch::Tensor RiskOfDraws(GaussianPolicyImpl& policy, ReturnCriticImpl& critic, const RiskMeasure& measure,
                          const torch::Tensor& states, const torch::Tensor& u) {
  const std::int64_t batch = u.size(0), draws = u.size(1);
  const torch::Tensor repeated =
      states.unsqueeze(1).expand({batch, draws, states.size(1)}).reshape({batch * draws, -1});
  const torch::Tensor actions = policy.Bound(u).reshape({batch * draws, -1});
  return measure(critic.Quantiles(repeated, actions)).view({batch, draws});
}
}  // namespace

ActorLoss RiskPolicyGradientLoss(GaussianPolicyImpl& policy, ReturnCriticImpl& critic, const RiskMeasure& measure,
                                 const torch::Tensor& states, const torch::Tensor& noise) {
  const GaussianPolicyImpl::Distribution distribution = policy.forward(states);
  const torch::Tensor u = GaussianPolicyImpl::Sample(distribution, noise).detach();
  torch::Tensor risk, advantage;
  {
    torch::NoGradGuard no_grad;
    risk = RiskOfDraws(policy, critic, measure, states, u);
    const std::int64_t draws = risk.size(1);
    const torch::Tensor baseline =
        draws > 1 ? (risk.sum(1, true) - risk) / static_cast<double>(draws - 1) : torch::zeros_like(risk);
    advantage = risk - baseline;
  }
  return {.loss = -(GaussianPolicyImpl::LogProb(distribution, u) * advantage).mean(),
          .risk = risk,
          .distribution = distribution};
}

torch::Tensor ExpectedRisk(GaussianPolicyImpl& policy, ReturnCriticImpl& critic, const RiskMeasure& measure,
                           const torch::Tensor& states, const torch::Tensor& noise) {
  const torch::Tensor u = GaussianPolicyImpl::Sample(policy.forward(states), noise);
  return RiskOfDraws(policy, critic, measure, states, u).mean();
}

ActorLoss AdvantageLoss(GaussianPolicyImpl& policy, ReturnCriticImpl& value, const torch::Tensor& states,
                        const torch::Tensor& raw_actions, const torch::Tensor& rewards) {
  torch::Tensor advantage;
  {
    torch::NoGradGuard no_grad;
    advantage = rewards - value.Quantiles(states, {}).squeeze(-1);
  }
  const GaussianPolicyImpl::Distribution distribution = policy.forward(states);
  return {.loss = -(GaussianPolicyImpl::LogProb(distribution, raw_actions) * advantage).mean(),
          .risk = rewards.unsqueeze(1),
          .distribution = distribution};
}

// ---------------------------------------------------------------------------------------------

torch::Tensor SquaredNorm(const std::vector<torch::Tensor>& parameters) {
  torch::Tensor total = torch::zeros({}, parameters.empty() ? torch::TensorOptions() : parameters.front().options());
  for (const torch::Tensor& p : parameters) total = total + p.pow(2).sum();
  return total;
}

torch::Tensor PacPenalty(const std::vector<torch::Tensor>& parameters, double lambda, double prior_variance) {
  return lambda * SquaredNorm(parameters) / (2.0 * prior_variance);
}

double KlPosteriorPrior(const std::vector<torch::Tensor>& parameters, double posterior_variance,
                        double prior_variance) {
  torch::NoGradGuard no_grad;
  double count = 0.0;
  for (const torch::Tensor& p : parameters) count += static_cast<double>(p.numel());
  const double ratio = posterior_variance / prior_variance;
  return 0.5 * (count * (ratio - 1.0 - std::log(ratio)) + SquaredNorm(parameters).item<double>() / prior_variance);
}

// ---------------------------------------------------------------------------------------------

ReplayBuffer::ReplayBuffer(std::size_t capacity, std::vector<std::int64_t> widths) : capacity_(capacity) {
  if (capacity == 0) throw std::invalid_argument("ReplayBuffer: capacity must be at least 1");
  for (std::int64_t width : widths) fields_.push_back(torch::zeros({static_cast<std::int64_t>(capacity), width}));
}

void ReplayBuffer::Add(const std::vector<std::span<const float>>& fields) {
  if (fields.size() != fields_.size())
    throw std::invalid_argument("ReplayBuffer::Add: " + std::to_string(fields.size()) + " fields for " +
                                std::to_string(fields_.size()));
  for (std::size_t f = 0; f < fields.size(); ++f) {
    const auto width = static_cast<std::size_t>(fields_[f].size(1));
    if (fields[f].size() != width)
      throw std::invalid_argument("ReplayBuffer::Add: field " + std::to_string(f) + " has " +
                                  std::to_string(fields[f].size()) + " values, not " + std::to_string(width));
    std::memcpy(fields_[f].data_ptr<float>() + next_ * width, fields[f].data(), width * sizeof(float));
  }
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
}

std::vector<torch::Tensor> ReplayBuffer::Sample(std::size_t batch, sdk::Rng& rng, std::size_t newest) const {
  if (size_ == 0) throw std::logic_error("ReplayBuffer::Sample: the buffer is empty");
  const std::size_t among = newest == 0 ? size_ : std::min(newest, size_);
  torch::Tensor rows = torch::empty({static_cast<std::int64_t>(batch)}, torch::kLong);
  auto index = rows.accessor<std::int64_t, 1>();
  for (std::size_t i = 0; i < batch; ++i)
    index[static_cast<std::int64_t>(i)] =
        static_cast<std::int64_t>((next_ + capacity_ - among + rng.UniformInt(among)) % capacity_);
  std::vector<torch::Tensor> sample;
  for (const torch::Tensor& field : fields_) sample.push_back(field.index_select(0, rows));
  return sample;
}

void SoftUpdate(torch::nn::Module& target, const torch::nn::Module& source, double tau) {
  torch::NoGradGuard no_grad;
  const auto blend = [tau](std::vector<torch::Tensor> to, const std::vector<torch::Tensor>& from) {
    if (to.size() != from.size()) throw std::invalid_argument("SoftUpdate: the modules differ in structure");
    for (std::size_t i = 0; i < to.size(); ++i) {
      if (to[i].is_floating_point())
        to[i].mul_(1.0 - tau).add_(from[i], tau);
      else
        to[i].copy_(from[i]);  // a counter (batch normalization's batches seen)
    }
  };
  blend(target.parameters(), source.parameters());
  blend(target.buffers(), source.buffers());
}

std::vector<torch::Tensor> Snapshot(const torch::nn::Module& module) {
  std::vector<torch::Tensor> copy;
  for (const torch::Tensor& p : module.parameters()) copy.push_back(p.detach().clone());
  for (const torch::Tensor& b : module.buffers()) copy.push_back(b.detach().clone());
  return copy;
}

void Restore(torch::nn::Module& module, const std::vector<torch::Tensor>& snapshot) {
  torch::NoGradGuard no_grad;
  std::size_t i = 0;
  for (torch::Tensor& p : module.parameters()) p.copy_(snapshot.at(i++));
  for (torch::Tensor& b : module.buffers()) b.copy_(snapshot.at(i++));
}

torch::Tensor RowsTensor(const std::vector<std::vector<float>>& rows) {
  const std::int64_t width = rows.empty() ? 0 : static_cast<std::int64_t>(rows.front().size());
  torch::Tensor tensor = torch::empty({static_cast<std::int64_t>(rows.size()), width});
  for (std::size_t i = 0; i < rows.size(); ++i)
    std::memcpy(tensor.data_ptr<float>() + i * static_cast<std::size_t>(width), rows[i].data(),
                rows[i].size() * sizeof(float));
  return tensor;
}

torch::Tensor RowTensor(std::span<const float> row) {
  torch::Tensor tensor = torch::empty({1, static_cast<std::int64_t>(row.size())});
  std::memcpy(tensor.data_ptr<float>(), row.data(), row.size() * sizeof(float));
  return tensor;
}

std::vector<double> ToDoubles(const torch::Tensor& row) {
  const torch::Tensor flat = row.detach().to(torch::kDouble).contiguous().view(-1);
  return std::vector<double>(flat.data_ptr<double>(), flat.data_ptr<double>() + flat.numel());
}

}  // namespace eqbench::rl
