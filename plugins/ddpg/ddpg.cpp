// DDPG with sequential parameter choice, the paper's appendix "Policy Optimization Baseline
// Implementation" (deep deterministic policy gradient, Lillicrap et al.): the agent sets the d
// parameters in d interactions. At step j the state is the parameters chosen so far, zero-padded,
//
//   s_0 = (0, ..., 0),  s_j = (t_1, ..., t_j, 0, ..., 0) ∈ [0,1]^d,
//
// the deterministic actor μ(s_{j-1}) -> t_j ∈ [0,1] (d -> 128 -> 64 -> 1, sigmoid) and the critic
// Q(s, t) (d + 1 -> 128 -> 64 -> 1) learn from a replay of 50,000 transitions with exploration
// noise clip(N(0, 0.075²), -0.025, 0.025) on every action, target networks moved softly, and
//
//   critic: (Q(s, t) - (r + γ (1 - done) Q'(s', μ'(s'))))²,      actor: maximize Q(s, μ(s)).
//
// The reward comes after the last parameter: R = 100 (1 - BER). A plugin sees the objective's
// value, not the eye, so the BER is estimated from it: BER = Φ(-z), the Gaussian tail of the
// objective value standardized by the calibration (z = (v - mean) / scale over uniform random
// parameters): a value 2 spreads above the random mean gives BER 0.023. It is a monotone stand-in
// for the error rate, not a physical BER (docs/learning_plugins.md). The network learns R / 100.
//
// By default s_j also holds the window's state (the state every learning row sees: the latent state or
// the 22 window features); observe_window = false is the appendix's state, which holds no window
// information, so the policy then answers every window alike.
#include <torch/torch.h>

#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "eqbench/rl_common/blocks.hpp"
#include "eqbench/rl_common/learning_method.hpp"
#include "eqbench/sdk/fields.hpp"
#include "eqbench/sdk/metrics.hpp"
#include "eqbench/sdk/plugin.hpp"

namespace eqbench::plugins {

// Hyperparameters; the appendix's (replay, noise) where it gives one, else marked "ours".
struct DdpgConfig {
  rl::LoopSettings loop = [] {
    rl::LoopSettings loop;
    loop.replay_capacity = 50'000;
    loop.early_stopping = rl::EarlyStopping::kMean;  // it maximizes the mean return
    loop.min_epochs = 50;  // ours: the critic needs a few dozen epochs before the actor improves (measured)
    return loop;           // epochs 300, patience 20, K = 64 episodes, 16 updates, batch 64, γ 0.98: ours
  }();
  double actor_lr = 1e-4;   // ours: the DDPG paper's
  double critic_lr = 1e-3;  // ours: the DDPG paper's
  double target_tau = 0.005;
  double noise_std = 0.075;
  double noise_clip = 0.025;
  bool observe_window = true;  // ours: the appendix's state has no window information (false)
};

// The appendix gives DDPG its replay and noise, not the loop's other values (DR-IB-A2C's).
sdk::FieldTable<DdpgConfig> DdpgFields() {
  using C = DdpgConfig;
  constexpr sdk::OptionOrigin kPaper = sdk::OptionOrigin::kPaper, kOurs = sdk::OptionOrigin::kOurs;
  return sdk::FieldTable<C>()
      .Include(&C::loop, rl::LoopFields(kOurs))
      .SetOrigin(kPaper, &C::loop, &rl::LoopSettings::replay_capacity)
      .Double(&C::actor_lr, "actor_lr", 0.0, 1.0, kOurs, "Adam learning rate of the actor")
      .Double(&C::critic_lr, "critic_lr", 0.0, 1.0, kOurs, "Adam learning rate of the critic")
      .Double(&C::target_tau, "target_tau", 0.0, 1.0, kOurs, "soft target update rate per training step")
      .Double(&C::noise_std, "noise_std", 0.0, 1.0, kPaper, "standard deviation of the exploration noise")
      .Double(&C::noise_clip, "noise_clip", 0.0, 1.0, kPaper,
              "the exploration noise is clipped to [-noise_clip, noise_clip]")
      .Bool(&C::observe_window, "observe_window", kOurs,
            "append the window's state to the parameters so far (false: the appendix's state, blind to the window)");
}

sdk::OptionsSchema DdpgSchema() { return DdpgFields().Schema(); }

class Ddpg final : public rl::LearningMethod {
 public:
  explicit Ddpg(const DdpgConfig& config)
      : LearningMethod("ddpg", config.loop, 0.0, "actor's parameters"), config_(config) {}

 private:
  void Build() override {
    dim_ = static_cast<std::int64_t>(calibration_.dim);
    window_ = config_.observe_window ? static_cast<std::int64_t>(calibration_.state.size()) : 0;
    const std::int64_t state = dim_ + window_;
    const rl::MlpOptions actor{.inputs = state, .hidden = {128, 64}, .outputs = 1};
    const rl::MlpOptions critic{.inputs = state + 1, .hidden = {128, 64}, .outputs = 1};
    actor_ = rl::Mlp(actor);
    actor_target_ = rl::Mlp(actor);
    critic_ = rl::Mlp(critic);
    critic_target_ = rl::Mlp(critic);
    rl::SoftUpdate(*actor_target_, *actor_, 1.0);
    rl::SoftUpdate(*critic_target_, *critic_, 1.0);
    actor_optimizer_.emplace(actor_->parameters(), torch::optim::AdamOptions(config_.actor_lr));
    critic_optimizer_.emplace(critic_->parameters(), torch::optim::AdamOptions(config_.critic_lr));
    // Fields: s_j, t_{j+1}, r, s_{j+1}, done.
    replay_.emplace(static_cast<std::size_t>(loop_.replay_capacity), std::vector<std::int64_t>{state, 1, 1, state, 1});
    for (const rl::CalibrationEpisode& episode : calibration_.episodes) {
      const std::vector<float> action(episode.action.begin(), episode.action.end());
      StoreEpisode(episode.state, action, episode.reward);
    }
  }

  // R / 100 = 1 - BER = Φ(z) for the standardized objective value z.
  static float Reward(double z) { return static_cast<float>(0.5 * std::erfc(-z / std::sqrt(2.0))); }

  // s_j for a standardized window state and the first j chosen parameters.
  std::vector<float> State(std::span<const float> window, const std::vector<float>& chosen, std::size_t j) const {
    std::vector<float> s(static_cast<std::size_t>(dim_), 0.0f);
    std::copy(chosen.begin(), chosen.begin() + static_cast<std::ptrdiff_t>(j), s.begin());
    if (window_ > 0) s.insert(s.end(), window.begin(), window.end());
    return s;
  }

  void StoreEpisode(std::span<const float> window, const std::vector<float>& chosen, double z) {
    for (std::size_t j = 0; j < chosen.size(); ++j) {
      const bool last = j + 1 == chosen.size();
      const float reward = last ? Reward(z) : 0.0f, done = last ? 1.0f : 0.0f;
      replay_->Add({State(window, chosen, j), std::span(&chosen[j], 1), std::span(&reward, 1),
                    State(window, chosen, j + 1), std::span(&done, 1)});
    }
  }

  // The d parameters, each from the actor at the state so far (+ clipped noise when exploring).
  std::vector<float> Rollout(std::span<const float> window, bool explore) {
    actor_->eval();
    torch::NoGradGuard no_grad;
    std::vector<float> chosen(static_cast<std::size_t>(dim_), 0.0f);
    for (std::size_t j = 0; j < chosen.size(); ++j) {
      double t = torch::sigmoid(actor_->forward(rl::RowTensor(State(window, chosen, j)))).item<double>();
      if (explore)
        t += std::clamp(config_.noise_std * torch::randn({1}, generator_).item<double>(), -config_.noise_clip,
                        config_.noise_clip);
      chosen[j] = static_cast<float>(std::clamp(t, 0.0, 1.0));
    }
    return chosen;
  }

  std::vector<std::pair<std::string, double>> Epoch(int /*epoch*/) override {
    double reward_sum = 0.0;
    std::size_t stored = 0;
    for (int episode = 0; episode < loop_.episodes_per_epoch; ++episode) {
      sdk::Task& task = training_->SampleTask(*rng_);
      const std::vector<float> window = rl::StandardizedObservation(task, view_, calibration_, plugin_);
      const std::vector<float> chosen = Rollout(window, /*explore=*/true);
      const std::vector<double> params(chosen.begin(), chosen.end());
      double value = 0.0;
      if (rl::EvaluatePenalized(task.objective, params, std::span(&value, 1), 0.0) == 0 || !std::isfinite(value))
        continue;
      StoreEpisode(window, chosen, calibration_.reward(value));
      reward_sum += 100.0 * Reward(calibration_.reward(value));
      ++stored;
    }
    double actor_loss = 0.0, critic_loss = 0.0;
    actor_->train();
    for (int update = 0; update < loop_.updates_per_epoch; ++update) {
      const auto [critic_value, actor_value] = Update();
      critic_loss += critic_value;
      actor_loss += actor_value;
    }
    return {{std::string(sdk::metrics::kActorLoss), actor_loss / loop_.updates_per_epoch},
            {std::string(sdk::metrics::kCriticLoss), critic_loss / loop_.updates_per_epoch},
            {std::string(sdk::metrics::kMeanReward),
             stored > 0 ? reward_sum / static_cast<double>(stored) : std::numeric_limits<double>::quiet_NaN()}};
  }

  std::pair<double, double> Update() {
    const std::vector<torch::Tensor> b = replay_->Sample(static_cast<std::size_t>(loop_.batch), *rng_);
    const torch::Tensor &states = b[0], &actions = b[1], &rewards = b[2], &next_states = b[3], &done = b[4];
    torch::Tensor target;
    {
      torch::NoGradGuard no_grad;
      const torch::Tensor next_actions = torch::sigmoid(actor_target_->forward(next_states));
      target =
          rewards + loop_.gamma * (1.0 - done) * critic_target_->forward(torch::cat({next_states, next_actions}, 1));
    }
    const torch::Tensor critic_loss =
        torch::nn::functional::mse_loss(critic_->forward(torch::cat({states, actions}, 1)), target);
    critic_optimizer_->zero_grad();
    critic_loss.backward();
    critic_optimizer_->step();

    const torch::Tensor actor_loss =
        -critic_->forward(torch::cat({states, torch::sigmoid(actor_->forward(states))}, 1)).mean();
    actor_optimizer_->zero_grad();
    actor_loss.backward();  // also fills the critic's gradients, which its next zero_grad clears
    actor_optimizer_->step();

    rl::SoftUpdate(*actor_target_, *actor_, config_.target_tau);
    rl::SoftUpdate(*critic_target_, *critic_, config_.target_tau);
    return {Checked(critic_loss, "critic loss"), Checked(actor_loss, "actor loss")};
  }

  std::vector<double> Answer(std::span<const float> state) override {
    const std::vector<float> chosen = Rollout(state, /*explore=*/false);
    return {chosen.begin(), chosen.end()};
  }

  void SaveBest() override { best_ = rl::Snapshot(*actor_); }
  void RestoreBest() override { rl::Restore(*actor_, best_); }

  DdpgConfig config_;
  std::int64_t dim_ = 0;
  std::int64_t window_ = 0;  // size of the window state appended to s_j (0: the paper's state)
  rl::Mlp actor_{nullptr}, actor_target_{nullptr}, critic_{nullptr}, critic_target_{nullptr};
  std::optional<torch::optim::Adam> actor_optimizer_, critic_optimizer_;
  std::optional<rl::ReplayBuffer> replay_;
  std::vector<torch::Tensor> best_;
};

class DdpgOptimizer final : public rl::LearningPlugin<Ddpg> {
 public:
  explicit DdpgOptimizer(const sdk::Options& options) : LearningPlugin(DdpgFields().Read(options)) {}
};

}  // namespace eqbench::plugins

EQBENCH_PLUGIN(eqbench::plugins::DdpgOptimizer, "ddpg", "1.0.0",
               "DDPG choosing the parameters one at a time (state: the window's state and the parameters so far), "
               "reward 100 (1 - BER)",
               eqbench::plugins::DdpgSchema)
