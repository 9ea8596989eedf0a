// Deterministic A2C, the paper's baseline (vi): advantage actor-critic with a Gaussian policy and a
// scalar state-value critic V(s), learning the mean reward on-policy (this epoch's episodes), with
// no distributional critic, no risk measure, no PAC-Bayes penalty and no spectral normalization.
// It sees the state every learning row sees (state = "full"); the paper's deterministic encoding,
// the latent mean alone, is state = "mean" (an ablation row: docs/learning_plugins.md).
// It is DR-IB-A2C's loop (dr_ib_a2c/actor_critic.cpp) with those parts switched off.
#include "actor_critic.hpp"
#include "eqbench/sdk/plugin.hpp"

namespace eqbench::plugins {

// Hyperparameters: rl::A2cBaseline() (actor_critic.hpp).
rl::ActorCriticConfig A2cDefaults() { return rl::A2cBaseline(); }

using A2cOptions = rl::ActorCriticPluginOptions<A2cDefaults, rl::ActorCriticOptions::kBaseline>;

class A2c final : public rl::ActorCriticOptimizer {
 public:
  explicit A2c(const sdk::Options& options) : ActorCriticOptimizer("a2c", A2cOptions::Config(options)) {}
};

}  // namespace eqbench::plugins

EQBENCH_PLUGIN(eqbench::plugins::A2c, "a2c", "1.0.0",
               "Deterministic A2C: Gaussian policy and state-value critic, mean reward, on-policy",
               eqbench::plugins::A2cOptions::Schema)
