// The LibTorch building blocks the learning plugins share: seeding, an MLP with optional spectral,
// batch or layer normalization and dropout, the Gaussian policy head, the return critics
// (quantile, scalar value, categorical C51, implicit quantile), their losses, the replay buffer,
// target-network updates, risk measures over quantiles, the CVaR (risk) policy gradient and the
// PAC-Bayes penalty. Every block works in the dtype of its inputs (float in the plugins, double in
// the gradient tests). docs/learning_plugins.md sets each next to the paper's equation.
#pragma once

#include <torch/torch.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "eqbench/sdk/rng.hpp"

namespace eqbench::rl {

// ---------------------------------------------------------------------------------------------
// Seeding and threads.

// Seeds LibTorch's global generator (which initializes every module's weights) and returns a
// private generator for the plugin's own sampling, both from two draws of `rng` (the Fit stream).
at::Generator SeedTorch(sdk::Rng& rng);

// torch::set_num_threads(threads) when it differs (the setting is process-wide).
void UseThreads(int threads);

// ---------------------------------------------------------------------------------------------
// Layers.

enum class Normalization { kNone, kSpectral, kBatchNorm, kLayerNorm };
Normalization ParseNormalization(std::string_view name);  // "none" | "spectral" | "batchnorm" | "layernorm"

// A linear layer whose weight is divided by its largest singular value when that exceeds 1,
// W / max(1, sigma(W)) (spectral normalization, Miyato et al. 2018, as a bound): the layer is at
// most 1-Lipschitz. sigma is estimated by power iteration with a persistent vector u, one
// iteration per forward pass in training mode; in evaluation mode u is left as it is (the answer
// does not depend on how often it was asked).
class SpectralLinearImpl : public torch::nn::Module {
 public:
  SpectralLinearImpl(std::int64_t inputs, std::int64_t outputs);
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor NormalizedWeight();
  double SpectralNormEstimate() const;  // sigma(W) from the current u

 private:
  torch::nn::Linear linear_{nullptr};
  torch::Tensor u_;
};
TORCH_MODULE(SpectralLinear);

struct MlpOptions {
  std::int64_t inputs = 1;
  std::vector<std::int64_t> hidden{128, 64};
  std::int64_t outputs = 1;
  Normalization normalization =
      Normalization::kNone;  // spectral: every linear layer; batch/layer: after each hidden one
  double dropout = 0.0;      // after each hidden ReLU, training mode only
};

// inputs -> hidden... -> outputs with ReLU between layers and a linear output.
class MlpImpl : public torch::nn::Module {
 public:
  explicit MlpImpl(const MlpOptions& options);
  torch::Tensor forward(torch::Tensor x);
  // The product of the layers' spectral norms, an upper bound of the network's Lipschitz constant
  // (1 with spectral normalization up to the power iteration's accuracy; batch normalization's
  // rescaling is not included). Exact per layer via the SVD: for reports, not for training.
  double LipschitzBound();

 private:
  torch::nn::Sequential layers_;
};
TORCH_MODULE(Mlp);

// ---------------------------------------------------------------------------------------------
// Gaussian policy: s -> (mean, log standard deviation) of a Gaussian over u in R^d, mean = 0.5 +
// the network's head, and the action a = bound(u) in [0,1]^d the equalizer receives.

enum class ActionBound {
  kClip,    // the paper's Gaussian on a itself, a = clamp(u, 0, 1); a mean outside the box gets no
            // gradient from the draws clamped with it (it can stay stuck at a corner)
  kSquash,  // a = sigmoid(4 (u - 1/2)): the same as clip to first order at the centre (slope 1),
            // strictly inside the box, smooth at its edges
};
ActionBound ParseActionBound(std::string_view name);  // "clip" | "squash"

struct GaussianPolicyOptions {
  std::int64_t states = 22;
  std::int64_t actions = 4;
  MlpOptions body;  // inputs and outputs are set from states and 2 actions
  ActionBound bound = ActionBound::kClip;
  double min_std = 0.01;  // the standard deviation stays in [min_std, max_std]:
  double max_std = 1.0;   // log std = log min + (log max - log min) sigmoid(head)
};

class GaussianPolicyImpl : public torch::nn::Module {
 public:
  explicit GaussianPolicyImpl(const GaussianPolicyOptions& options);

  struct Distribution {
    torch::Tensor mean;     // [B, d], of u
    torch::Tensor log_std;  // [B, d]
  };
  Distribution forward(const torch::Tensor& states);

  torch::Tensor Bound(const torch::Tensor& u) const;
  // The deterministic answer: bound(mean).
  torch::Tensor Answer(const torch::Tensor& states);
  // u = mean + std * noise (noise [B, d] or [B, S, d]: S draws per state).
  static torch::Tensor Sample(const Distribution& distribution, const torch::Tensor& noise);
  // log N(u; mean, std^2) summed over the d coordinates; u [B, d] or [B, S, d].
  static torch::Tensor LogProb(const Distribution& distribution, const torch::Tensor& u);
  // The Gaussian's differential entropy, summed over coordinates ([B]): of u, before the bound.
  static torch::Tensor Entropy(const Distribution& distribution);

  Mlp body() const { return body_; }

 private:
  GaussianPolicyOptions options_;
  Mlp body_{nullptr};
};
TORCH_MODULE(GaussianPolicy);

// ---------------------------------------------------------------------------------------------
// Return critics.

// A batch of transitions (s, a, r, s', done); next_states is undefined when every done is 1.
struct Transitions {
  torch::Tensor states;       // [B, n]
  torch::Tensor actions;      // [B, d], in [0,1]
  torch::Tensor rewards;      // [B]
  torch::Tensor next_states;  // [B, n] or undefined
  torch::Tensor done;         // [B], 1 for a terminal transition
};

// τ_i = (2i - 1) / (2N), i = 1..N: the quantile midpoints (shape [N]).
torch::Tensor QuantileMidpoints(std::int64_t n, torch::TensorOptions options = {});

// The quantile Huber loss (QR-DQN): for predictions θ_i at levels τ_i and target samples T_j,
//   δ_ij = T_j - θ_i,  ρ = |τ_i - 1{δ_ij < 0}| L_κ(δ_ij),  L_κ(δ) = δ²/2 (|δ| <= κ) else κ(|δ| - κ/2),
// averaged over i, j and the batch. predictions [B, N], taus [N] or [B, N], targets [B, M].
torch::Tensor QuantileHuberLoss(const torch::Tensor& predictions, const torch::Tensor& taus,
                                const torch::Tensor& targets, double kappa);

// The C51 projection (Bellemare et al. 2017): the distribution of r + γ (1 - done) z_j, z_j with
// probabilities next_probs[b, j], projected onto the fixed support `atoms` (linearly spaced; values
// outside are clamped to its ends), mass split between the two nearest atoms. Returns [B, N].
torch::Tensor ProjectCategorical(const torch::Tensor& rewards, const torch::Tensor& done,
                                 const torch::Tensor& next_probs, const torch::Tensor& atoms, double gamma);

enum class CriticKind { kQuantile, kValue, kCategorical, kIqn };
CriticKind ParseCriticKind(std::string_view name);  // "quantile" | "value" | "categorical" | "iqn"

struct CriticOptions {
  CriticKind kind = CriticKind::kQuantile;
  std::int64_t states = 22;
  std::int64_t actions = 4;  // 0 for a state-value critic
  std::vector<std::int64_t> hidden{128, 64};
  std::int64_t quantiles = 51;  // N: quantile outputs or atoms (IQN: see blocks.cpp)
  double huber_kappa = 1.0;
  double support = 5.0;                // C51 atoms on [-support, support]
  std::int64_t cosine_embedding = 64;  // IQN: cos(π k τ), k = 0..63
};

// The return distribution Z(s, a) (or the state value V(s) for kValue, where actions are ignored).
class ReturnCriticImpl : public torch::nn::Module {
 public:
  // N values of the return distribution at the levels τ_i = (2i - 1) / (2N), ascending (sorted:
  // the network's outputs may cross): what the risk measures read. [B, N]; [B, 1] for kValue;
  // [B, 20] for kIqn, whatever `quantiles`.
  virtual torch::Tensor Quantiles(const torch::Tensor& states, const torch::Tensor& actions) = 0;
  // The critic's loss on `batch` against the distributional Bellman target
  // r + γ (1 - done) Z_target(s', a'), with Z_target = `target` (same kind, the EMA copy) at
  // next_actions (undefined when every transition is terminal). `generator`: IQN's τ samples.
  virtual torch::Tensor Loss(const Transitions& batch, const torch::Tensor& next_actions, ReturnCriticImpl& target,
                             double gamma, at::Generator& generator) = 0;
};

std::shared_ptr<ReturnCriticImpl> MakeCritic(const CriticOptions& options);

// The critic's input: [s, 2a - 1].
torch::Tensor CriticInput(const torch::Tensor& states, const torch::Tensor& actions);

// ---------------------------------------------------------------------------------------------
// Risk measures over a return distribution given as N ascending quantiles ([B, N] -> [B]).

enum class RiskKind {
  kCvar,          // mean of the N_α = max(1, floor(α N)) lowest quantiles
  kMeanVariance,  // mean - λ variance (over the quantiles)
  kExpectile,     // the τ-expectile: e with τ Σ (z - e)+ = (1 - τ) Σ (e - z)+
  kVar,           // the N_α-th lowest quantile
  kMean,          // mean
};
RiskKind ParseRiskKind(std::string_view name);  // "cvar" | "mean-var" | "expectile" | "var" | "mean"

struct RiskMeasure {
  RiskKind kind = RiskKind::kCvar;
  double parameter = 0.1;  // α (cvar, var), λ (mean-var), τ (expectile); unused for mean
  torch::Tensor operator()(const torch::Tensor& quantiles) const;
};

// ---------------------------------------------------------------------------------------------
// Policy gradients.

// The score-function (likelihood-ratio) estimate of the risk policy gradient
//   ∇θ E_s E_{a~π(.|s)} [ρ(Z(s, a))]  =  E_s E_a [∇θ log π(a|s) ρ(Z(s, a))]
// (the paper's CVaR policy gradient theorem when ρ = CVaR_α over the critic's quantiles), as a
// loss whose gradient is the negative estimate, with S draws per state from `noise` [B, S, d]:
//   L = -(1 / (B S)) Σ_b Σ_k log π(u_bk | s_b) (ρ_bk - β_bk),   u_bk = mean(s_b) + std(s_b) ε_bk,
// where β_bk is the mean of the other S - 1 draws' ρ (a leave-one-out baseline: it does not depend
// on u_bk, so the estimate stays unbiased, and it removes most of its variance; none when S = 1).
// The critic is evaluated without gradient.
struct ActorLoss {
  torch::Tensor loss;
  torch::Tensor risk;                             // ρ_bk [B, S] (the advantage's return for A2C)
  GaussianPolicyImpl::Distribution distribution;  // π(.|s_b), for the entropy bonus
};
ActorLoss RiskPolicyGradientLoss(GaussianPolicyImpl& policy, ReturnCriticImpl& critic, const RiskMeasure& measure,
                                 const torch::Tensor& states, const torch::Tensor& noise);

// E_s E_ε[ρ(Z(s, bound(mean(s) + std(s) ε)))] for the fixed draws `noise` [B, S, d]: the objective
// the gradient above estimates, with common random numbers (for finite differences).
torch::Tensor ExpectedRisk(GaussianPolicyImpl& policy, ReturnCriticImpl& critic, const RiskMeasure& measure,
                           const torch::Tensor& states, const torch::Tensor& noise);

// The advantage actor loss of A2C: -mean log π(u|s) (r - V(s)), V evaluated without gradient.
ActorLoss AdvantageLoss(GaussianPolicyImpl& policy, ReturnCriticImpl& value, const torch::Tensor& states,
                        const torch::Tensor& raw_actions, const torch::Tensor& rewards);

// ---------------------------------------------------------------------------------------------
// Regularization.

torch::Tensor SquaredNorm(const std::vector<torch::Tensor>& parameters);  // ||θ||², with gradient

// The PAC-Bayes penalty of the paper, λ ||θ||² / (2 σ_P²).
torch::Tensor PacPenalty(const std::vector<torch::Tensor>& parameters, double lambda, double prior_variance);

// KL(Q || P) for Q = N(θ, σ_Q² I) and P = N(0, σ_P² I) over the |θ| parameters:
//   ½ [ |θ| (σ_Q²/σ_P² - 1 - log(σ_Q²/σ_P²)) + ||θ||²/σ_P² ]
// (with σ_Q = σ_P it is ||θ||² / (2 σ_P²), the PAC penalty without λ).
double KlPosteriorPrior(const std::vector<torch::Tensor>& parameters, double posterior_variance, double prior_variance);

// ---------------------------------------------------------------------------------------------
// Replay, target networks, snapshots.

// A ring buffer of rows of fixed-width float fields; the oldest row is overwritten when full.
class ReplayBuffer {
 public:
  ReplayBuffer(std::size_t capacity, std::vector<std::int64_t> widths);
  // One row: one span per field, each of its field's width.
  void Add(const std::vector<std::span<const float>>& fields);
  // `batch` rows drawn uniformly with replacement (with `rng`) among the newest `newest` rows (0:
  // all of them): one tensor [batch, width] per field.
  std::vector<torch::Tensor> Sample(std::size_t batch, sdk::Rng& rng, std::size_t newest = 0) const;
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }

 private:
  std::size_t capacity_;
  std::vector<torch::Tensor> fields_;
  std::size_t size_ = 0;
  std::size_t next_ = 0;
};

// target <- τ source + (1 - τ) target over parameters and buffers (the exponential moving average
// of the target network); τ = 1 copies. The modules must have the same structure.
void SoftUpdate(torch::nn::Module& target, const torch::nn::Module& source, double tau);

// Deep copies of a module's parameters and buffers, and putting them back.
std::vector<torch::Tensor> Snapshot(const torch::nn::Module& module);
void Restore(torch::nn::Module& module, const std::vector<torch::Tensor>& snapshot);

// Rows of floats as a [rows, width] tensor.
torch::Tensor RowsTensor(const std::vector<std::vector<float>>& rows);
torch::Tensor RowTensor(std::span<const float> row);  // [1, width]
std::vector<double> ToDoubles(const torch::Tensor& row);

}  // namespace eqbench::rl
