// Standard Bayesian A2C, the paper's baseline (vii): A2C on the full MC-dropout state [latent mean,
// latent spread] (from whatever latent model the experiment's evaluator uses: the paper's is a plain
// autoencoder, no Information Bottleneck) with a mean-variance reward v - λ u², u the objective's
// uncertainty (the MC-dropout spread of the latent score; none for the true eye, which reports no
// uncertainty), and no CVaR: a scalar value critic, the mean, no PAC-Bayes, no spectral norm.
// It is DR-IB-A2C's loop (dr_ib_a2c/actor_critic.cpp) with those parts switched off.
#include "actor_critic.hpp"
#include "eqbench/sdk/plugin.hpp"

namespace eqbench::plugins {

// Hyperparameters: rl::A2cBaseline() (actor_critic.hpp) with the mean-variance reward.
rl::ActorCriticConfig BayesianA2cDefaults() {
  rl::ActorCriticConfig config = rl::A2cBaseline();
  config.variance_penalty = 0.1;  // λ of the mean-variance reward (ours: the first of the paper's Table V values)
  return config;
}

using BayesianA2cOptions = rl::ActorCriticPluginOptions<BayesianA2cDefaults, rl::ActorCriticOptions::kBaseline>;

class BayesianA2c final : public rl::ActorCriticOptimizer {
 public:
  explicit BayesianA2c(const sdk::Options& options)
      : ActorCriticOptimizer("bayesian-a2c", BayesianA2cOptions::Config(options)) {}
};

}  // namespace eqbench::plugins

EQBENCH_PLUGIN(eqbench::plugins::BayesianA2c, "bayesian-a2c", "1.0.0",
               "Standard Bayesian A2C: A2C on the MC-dropout latent state with a mean-variance reward, no CVaR",
               eqbench::plugins::BayesianA2cOptions::Schema)
