// Deterministic A2C, the paper's baseline (vi): advantage actor-critic with a Gaussian policy and a
// scalar state-value critic V(s), learning the mean reward on-policy (this epoch's episodes), on
// the latent mean alone (the deterministic encoding: no uncertainty half, no MC-dropout spread), with
// no distributional critic, no risk measure, no PAC-Bayes penalty and no spectral normalization.
// It is DR-IB-A2C's loop (dr_ib_a2c/actor_critic.cpp) with those parts switched off.
#include "actor_critic.hpp"
#include "eqbench/sdk/plugin.hpp"

namespace eqbench::plugins {

// Hyperparameters: DR-IB-A2C's learning rates, entropy bonus, batch and epochs (the paper gives the
// baselines none of their own), with these parts replaced:
rl::ActorCriticConfig A2cDefaults() {
  rl::ActorCriticConfig config;
  config.state_view = rl::StateView::kMean;  // s = latent mean ∈ R^11
  config.critic = "value";                   // V(s), advantage R - V(s)
  config.risk = "mean";
  config.regularizer = "none";
  config.normalization = "none";
  // On-policy: each epoch's episodes are used about twice (8 minibatches of 64 from 256 episodes);
  // many steps on the same on-policy batch make the policy gradient diverge (ours, measured).
  config.loop.episodes_per_epoch = 256;
  config.loop.updates_per_epoch = 8;
  config.loop.early_stopping = rl::EarlyStopping::kMean;  // it maximizes the mean
  return config;
}

sdk::OptionsSchema A2cSchema() { return rl::ActorCriticSchema(A2cDefaults(), rl::ActorCriticOptions::kBaseline); }

class A2c final : public rl::ActorCriticOptimizer {
 public:
  explicit A2c(const sdk::Options& options)
      : ActorCriticOptimizer("a2c", rl::ReadActorCriticOptions(options, A2cDefaults(), rl::ActorCriticOptions::kBaseline)) {}
};

}  // namespace eqbench::plugins

EQBENCH_PLUGIN(eqbench::plugins::A2c, "a2c", "1.0.0",
               "Deterministic A2C: Gaussian policy and state-value critic on the latent mean, mean reward, on-policy",
               eqbench::plugins::A2cSchema)
