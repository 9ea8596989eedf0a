// Q-learning with action branching, the paper's appendix "Q-learning Baseline Implementation"
// (after Usama et al.): each of the d parameters is one decision step j = 1..d with k = 16 levels
// {0, 1/15, ..., 1} and its own Q network
//
//   Q_j : [s, t_1, ..., t_{j-1}] ∈ R^{22 + j - 1}  ->  128 -> 64 -> k   (ReLU)
//
// s the state every learning row sees (state = "full": the latent state or the 22 window features);
// the appendix's ℓ(d_o), the latent mean alone, is state = "mean". An episode picks t_1..t_d
// ε-greedily, the objective scores them, and the reward R comes after the last step. TD targets
// across steps:
//
//   y_j = γ max_a' Q'_{j+1}(s_{j+1}, a')   (j < d),      y_d = R,
//   L   = Σ_j (Q_j(s_j, t_j) - y_j)²  (mean over a minibatch of episodes)
//
// with target networks Q' updated softly (τ = 0.01) every 10 training steps; ε falls linearly
// from 0.9 to 0.1 over 200 epochs; replay 50,000 episodes, minibatches of 256, Adam at 1e-3. The
// answer is the greedy choice step by step. The appendix writes y_j = R + γ max Q_{j+1}: R is the
// final reward, so we count it once, at the last step (docs/learning_plugins.md).
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

#include "eqbench/rl_common/blocks.hpp"
#include "eqbench/rl_common/learning_method.hpp"
#include "eqbench/sdk/fields.hpp"
#include "eqbench/sdk/metrics.hpp"
#include "eqbench/sdk/plugin.hpp"

namespace eqbench::plugins {

// Hyperparameters; the appendix's except where marked "ours".
struct QLearningConfig {
  rl::LoopSettings loop = [] {
    rl::LoopSettings loop;
    loop.batch = 256;
    loop.replay_capacity = 50'000;
    loop.early_stopping = rl::EarlyStopping::kMean;  // it maximizes the mean return
    loop.min_epochs = 200;  // ours: no policy is kept before ε has fallen to its floor (DecayEpochs)
    return loop;  // epochs 300, patience 20, K = 64 episodes, 16 updates, γ 0.98: ours (the appendix gives none)
  }();
  int levels = 16;  // k per parameter
  double learning_rate = 1e-3;
  double epsilon_start = 0.9;
  double epsilon_end = 0.1;
  int epsilon_epochs = 200;  // ε reaches epsilon_end after this many epochs (at most 2/3 of the epochs)
  double target_tau = 0.01;
  int target_every = 10;  // training steps between soft target updates
};

// The appendix gives Q-learning its batch and replay, not the loop's other values (DR-IB-A2C's).
sdk::FieldTable<QLearningConfig> QLearningFields() {
  using C = QLearningConfig;
  constexpr sdk::OptionOrigin kPaper = sdk::OptionOrigin::kPaper;
  return sdk::FieldTable<C>()
      .Include(&C::loop, rl::LoopFields(sdk::OptionOrigin::kOurs))
      .SetOrigin(kPaper, &C::loop, &rl::LoopSettings::batch)
      .SetOrigin(kPaper, &C::loop, &rl::LoopSettings::replay_capacity)
      .Int(&C::levels, "levels", 2, 1024, kPaper, "k: discrete levels per parameter, 0 to 1 evenly")
      .Double(&C::learning_rate, "learning_rate", 0.0, 1.0, kPaper, "Adam learning rate of every Q network")
      .Double(&C::epsilon_start, "epsilon_start", 0.0, 1.0, kPaper, "exploration rate at the first epoch")
      .Double(&C::epsilon_end, "epsilon_end", 0.0, 1.0, kPaper, "exploration rate from epsilon_epochs on")
      .Int(&C::epsilon_epochs, "epsilon_epochs", 1, 1'000'000, kPaper, "epochs over which epsilon falls linearly")
      .Double(&C::target_tau, "target_tau", 0.0, 1.0, kPaper, "soft target update rate")
      .Int(&C::target_every, "target_every", 1, 1'000'000, kPaper, "training steps between soft target updates");
}

sdk::OptionsSchema QLearningSchema() { return QLearningFields().Schema(); }

// The epochs over which ε falls: epsilon_epochs, but at most two thirds of the epochs, so that a
// shorter run does not answer from Q values learned on mostly random actions.
int DecayEpochs(const QLearningConfig& config) {
  return std::max(1, std::min(config.epsilon_epochs, 2 * config.loop.epochs / 3));
}

// min_epochs shrinks with the ε schedule: the first policy that may be kept is the first at ε's floor.
rl::LoopSettings QLearningLoop(const QLearningConfig& config) {
  rl::LoopSettings loop = config.loop;
  loop.min_epochs = std::min(loop.min_epochs, DecayEpochs(config));
  return loop;
}

class QLearning final : public rl::LearningMethod {
 public:
  explicit QLearning(const QLearningConfig& config)
      : LearningMethod("qlearning", QLearningLoop(config), 0.0, "greedy levels"), config_(config) {}

 private:
  void Build() override {
    latent_ = static_cast<std::int64_t>(calibration_.state.size());
    dim_ = static_cast<std::int64_t>(calibration_.dim);
    std::vector<torch::Tensor> parameters;
    for (std::int64_t j = 0; j < dim_; ++j) {
      const rl::MlpOptions options{.inputs = latent_ + j, .hidden = {128, 64}, .outputs = config_.levels};
      networks_.push_back(rl::Mlp(options));
      targets_.push_back(rl::Mlp(options));
      rl::SoftUpdate(*targets_.back(), *networks_.back(), 1.0);
      for (const torch::Tensor& p : networks_.back()->parameters()) parameters.push_back(p);
    }
    optimizer_.emplace(parameters, torch::optim::AdamOptions(config_.learning_rate));
    // One row per episode: the latent state, the chosen level of each step, the reward. (The
    // calibration's uniform actions are not levels: the buffer starts with the first epoch.)
    replay_.emplace(static_cast<std::size_t>(loop_.replay_capacity), std::vector<std::int64_t>{latent_, dim_, 1});
  }

  // The value of level `level` as a parameter in [0, 1].
  double LevelValue(std::int64_t level) const { return static_cast<double>(level) / (config_.levels - 1); }

  // s_j = [latent, t_1..t_{j-1}] for a batch: latent [B, n], chosen levels [B, d] (as floats).
  torch::Tensor StepInput(const torch::Tensor& latent, const torch::Tensor& levels, std::int64_t j) const {
    if (j == 0) return latent;
    const torch::Tensor previous = 2.0 * levels.narrow(1, 0, j) / (config_.levels - 1) - 1.0;  // in [-1, 1]
    return torch::cat({latent, previous}, 1);
  }

  // The greedy (or ε-greedy) levels for one standardized state.
  std::vector<std::int64_t> ChooseLevels(std::span<const float> state, double epsilon) {
    torch::NoGradGuard no_grad;
    const torch::Tensor latent = rl::RowTensor(state);
    torch::Tensor chosen = torch::zeros({1, dim_});
    std::vector<std::int64_t> levels;
    for (std::int64_t j = 0; j < dim_; ++j) {
      std::int64_t level;
      if (epsilon > 0.0 && rng_->Uniform() < epsilon) {
        level = static_cast<std::int64_t>(rng_->UniformInt(static_cast<std::uint64_t>(config_.levels)));
      } else {
        level = networks_[static_cast<std::size_t>(j)]
                    ->forward(StepInput(latent, chosen, j))
                    .argmax(1)
                    .item<std::int64_t>();
      }
      chosen[0][j] = static_cast<float>(level);
      levels.push_back(level);
    }
    return levels;
  }

  std::vector<std::pair<std::string, double>> Epoch(int epoch) override {
    const double progress = std::min(1.0, static_cast<double>(epoch - 1) / DecayEpochs(config_));
    const double epsilon = config_.epsilon_start + (config_.epsilon_end - config_.epsilon_start) * progress;
    double reward_sum = 0.0;
    std::size_t stored = 0;
    for (int episode = 0; episode < loop_.episodes_per_epoch; ++episode) {
      sdk::Task& task = training_->SampleTask(*rng_);
      const std::vector<float> state = rl::StandardizedObservation(task, view_, calibration_, plugin_);
      const std::vector<std::int64_t> levels = ChooseLevels(state, epsilon);
      std::vector<double> params;
      for (std::int64_t level : levels) params.push_back(LevelValue(level));
      double value = 0.0;
      if (rl::EvaluatePenalized(task.objective, params, std::span(&value, 1), 0.0) == 0 || !std::isfinite(value))
        continue;
      const float reward = static_cast<float>(calibration_.reward(value));
      const std::vector<float> chosen(levels.begin(), levels.end());
      replay_->Add({state, chosen, std::span(&reward, 1)});
      reward_sum += reward;
      ++stored;
    }
    double loss_sum = 0.0;
    for (int update = 0; update < loop_.updates_per_epoch; ++update) loss_sum += Update();
    return {{std::string(sdk::metrics::kCriticLoss), loss_sum / loop_.updates_per_epoch},
            {std::string(sdk::metrics::kMeanReward),
             stored > 0 ? reward_sum / static_cast<double>(stored) : std::numeric_limits<double>::quiet_NaN()},
            {std::string(sdk::metrics::kExplorationEpsilon), epsilon}};
  }

  // One TD step over every decision step of a minibatch of episodes.
  double Update() {
    const std::vector<torch::Tensor> batch = replay_->Sample(static_cast<std::size_t>(loop_.batch), *rng_);
    const torch::Tensor& latent = batch[0];
    const torch::Tensor& levels = batch[1];
    const torch::Tensor rewards = batch[2].squeeze(1);
    torch::Tensor loss = torch::zeros({});
    for (std::int64_t j = 0; j < dim_; ++j) {
      torch::Tensor target;
      if (j + 1 < dim_) {
        torch::NoGradGuard no_grad;
        target =
            loop_.gamma *
            std::get<0>(targets_[static_cast<std::size_t>(j + 1)]->forward(StepInput(latent, levels, j + 1)).max(1));
      } else {
        target = rewards;
      }
      const torch::Tensor q = networks_[static_cast<std::size_t>(j)]->forward(StepInput(latent, levels, j));
      const torch::Tensor taken = q.gather(1, levels.narrow(1, j, 1).to(torch::kLong)).squeeze(1);
      loss = loss + torch::nn::functional::mse_loss(taken, target);
    }
    optimizer_->zero_grad();
    loss.backward();
    optimizer_->step();
    if (++steps_ % config_.target_every == 0)
      for (std::size_t j = 0; j < networks_.size(); ++j)
        rl::SoftUpdate(*targets_[j], *networks_[j], config_.target_tau);
    return Checked(loss, "TD loss");
  }

  std::vector<double> Answer(std::span<const float> state) override {
    std::vector<double> params;
    for (std::int64_t level : ChooseLevels(state, 0.0)) params.push_back(LevelValue(level));
    return params;
  }

  void SaveBest() override {
    best_.clear();
    for (const rl::Mlp& network : networks_) best_.push_back(rl::Snapshot(*network));
  }
  void RestoreBest() override {
    for (std::size_t j = 0; j < networks_.size(); ++j) rl::Restore(*networks_[j], best_[j]);
  }

  QLearningConfig config_;
  std::int64_t latent_ = 0;
  std::int64_t dim_ = 0;
  std::vector<rl::Mlp> networks_, targets_;
  std::optional<torch::optim::Adam> optimizer_;
  std::optional<rl::ReplayBuffer> replay_;
  std::vector<std::vector<torch::Tensor>> best_;
  std::int64_t steps_ = 0;
};

class QLearningOptimizer final : public rl::LearningPlugin<QLearning> {
 public:
  explicit QLearningOptimizer(const sdk::Options& options) : LearningPlugin(QLearningFields().Read(options)) {}
};

}  // namespace eqbench::plugins

EQBENCH_PLUGIN(eqbench::plugins::QLearningOptimizer, "qlearning", "1.0.0",
               "Q-learning with action branching: one Q network per parameter, k = 16 levels, epsilon-greedy",
               eqbench::plugins::QLearningSchema)
