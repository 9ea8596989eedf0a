// DR-IB-A2C, the paper's proposed method: a Gaussian policy on the latent state trained by the CVaR
// policy gradient of a quantile critic, with PAC-Bayes regularization and spectral normalization;
// one forward pass answers a window. The algorithm is actor_critic.cpp; this file is the plugin:
// its hyperparameters (the paper's, ActorCriticConfig's defaults) and its options, which include
// the ablation variants of Tables IV-VIII (critic, risk, regularizer, normalization).
#include "actor_critic.hpp"
#include "eqbench/sdk/plugin.hpp"

namespace eqbench::plugins {

// Hyperparameters: every default of rl::ActorCriticConfig (actor_critic.hpp), the paper's.
rl::ActorCriticConfig DrIbA2cDefaults() { return {}; }

using DrIbA2cOptions = rl::ActorCriticPluginOptions<DrIbA2cDefaults, rl::ActorCriticOptions::kWithVariants>;

class DrIbA2c final : public rl::ActorCriticOptimizer {
 public:
  explicit DrIbA2c(const sdk::Options& options) : ActorCriticOptimizer("dr-ib-a2c", DrIbA2cOptions::Config(options)) {}
};

}  // namespace eqbench::plugins

EQBENCH_PLUGIN(
    eqbench::plugins::DrIbA2c, "dr-ib-a2c", "1.0.0",
    "DR-IB-A2C: distributional CVaR actor-critic on the latent state (quantile critic, PAC-Bayes, spectral norm)",
    eqbench::plugins::DrIbA2cOptions::Schema)
