// The one-step distributional actor-critic of DR-IB-A2C (the paper's Algorithm 1, phase 2) with
// its ablation variants, and the A2C baselines that are special cases of it (plugins dr-ib-a2c,
// a2c, bayesian-a2c). This header needs no LibTorch: the algorithm is in actor_critic.cpp.
#pragma once

#include <memory>
#include <string>

#include "eqbench/rl_common/training.hpp"
#include "eqbench/sdk/fields.hpp"
#include "eqbench/sdk/optimizer.hpp"
#include "eqbench/sdk/options.hpp"

namespace eqbench::rl {

// Hyperparameters. The defaults are the paper's DR-IB-A2C ("Hyperparameters" section) where it
// gives one; the others are marked "ours" and docs/learning_plugins.md says why.
struct ActorCriticConfig {
  // epochs 300, early stop after 20 epochs without a better validation CVaR, batch 64, γ 0.98,
  // replay 50,000 (ours: the paper gives no size), K = 64 episodes and 16 updates per epoch (ours).
  // The state is loop.state: s = [latent mean, latent spread] ∈ R^22 (or the 22 window features).
  LoopSettings loop;
  // Policy 22 -> 128 -> 64 -> 2d (mean, log std), ReLU; the critic 22 + d -> 128 -> 64 -> N.
  std::string normalization = "spectral";  // of the policy's layers: spectral | none | batchnorm | layernorm
  std::string action_bound =
      "squash";  // squash: a = sigmoid(4 (u - 1/2)) (ours); clip: the Gaussian on a, clamped to [0,1]
  std::string critic = "quantile";   // quantile | value | categorical | iqn
  int quantiles = 51;                // N
  double huber_kappa = 1.0;          // κ of the quantile Huber loss
  double categorical_support = 5.0;  // C51 atoms on [-support, support] (standardized reward units; ours)
  double target_tau = 0.005;         // EMA rate of the target critic per update (ours)
  int critic_warmup = 2000;          // critic updates on the calibration episodes before the first epoch (ours)
  std::string risk = "cvar";         // cvar | mean-var | expectile | var | mean
  double risk_parameter = 0.1;       // α (cvar, var), λ (mean-var), τ (expectile)
  int actor_samples = 8;             // action draws per state in the policy gradient (ours)
  double actor_lr = 3e-4;
  double critic_lr = 1e-3;
  double entropy = 0.01;            // β_h
  std::string regularizer = "pac";  // pac | none | l2 | dropout
  double pac_lambda = 0.001;        // λ_PAC
  double prior_variance = 1.0;      // σ_P²
  double l2_weight = 0.001;
  double dropout = 0.3;
  int actions_per_task = 1;       // actions evaluated per sampled window (ours; 1 = Algorithm 1)
  double variance_penalty = 0.0;  // mean-variance reward v - λ u² with the objective's uncertainty u
  // Table VIII, measured after Fit on the validation windows (docs/learning_plugins.md, "Robustness"):
  double robustness_epsilon = 0.01;   // ε of the FGSM step on the standardized state
  double certified_tolerance = 0.01;  // the answer's allowed move per parameter behind the certified radius
};

// The A2C baselines' starting point: DR-IB-A2C's learning rates, entropy bonus, batch and epochs
// (the paper gives the baselines none of their own) with a scalar state-value critic V(s), the
// mean, no regularizer and no normalization, learning on-policy: each epoch's episodes are used
// about twice (8 minibatches of 64 from 256 episodes; many steps on the same on-policy batch make
// the policy gradient diverge, measured), and early stopping on the validation mean, which it
// maximizes.
ActorCriticConfig A2cBaseline();

// Which options a plugin's schema exposes: every hyperparameter, or the ablation variants too.
enum class ActorCriticOptions { kBaseline, kWithVariants };

// The options of a plugin built on ActorCritic: its schema is ActorCriticFields(exposed).Schema(defaults),
// its configuration ActorCriticFields(exposed).Read(options, defaults) (what is not exposed keeps
// `defaults`). With kBaseline every default's origin is ours.
sdk::FieldTable<ActorCriticConfig> ActorCriticFields(ActorCriticOptions exposed);

// A plugin's options on ActorCritic, from its defaults and what it exposes: Schema() for
// EQBENCH_PLUGIN, Config(options) for ActorCriticOptimizer.
template <ActorCriticConfig (*kDefaults)(), ActorCriticOptions kExposed>
struct ActorCriticPluginOptions {
  static sdk::OptionsSchema Schema() { return ActorCriticFields(kExposed).Schema(kDefaults()); }
  static ActorCriticConfig Config(const sdk::Options& options) {
    return ActorCriticFields(kExposed).Read(options, kDefaults());
  }
};

class ActorCritic {
 public:
  // `plugin` names it in messages. Throws std::invalid_argument for a combination the schema cannot
  // refuse (a value critic with a risk other than the mean, batch normalization with batches of 1...).
  ActorCritic(std::string plugin, const ActorCriticConfig& config);
  ~ActorCritic();
  ActorCritic(const ActorCritic&) = delete;
  ActorCritic& operator=(const ActorCritic&) = delete;

  void Fit(sdk::TrainingSet& training, sdk::Progress& progress);
  // One forward pass (the policy's mean for the task's state) and one objective evaluation of the
  // answer for the message. Throws std::logic_error before Fit.
  sdk::OptimizeResult Optimize(sdk::Task& task);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The sdk::Optimizer of the three plugins.
class ActorCriticOptimizer : public sdk::Optimizer {
 public:
  static constexpr sdk::MethodKind kKind = sdk::MethodKind::kLearning;
  ActorCriticOptimizer(std::string plugin, const ActorCriticConfig& config) : agent_(std::move(plugin), config) {}
  void Fit(sdk::TrainingSet& training, sdk::Progress& progress) override { agent_.Fit(training, progress); }
  sdk::OptimizeResult Optimize(sdk::Task& task) override { return agent_.Optimize(task); }

 private:
  ActorCritic agent_;
};

}  // namespace eqbench::rl
