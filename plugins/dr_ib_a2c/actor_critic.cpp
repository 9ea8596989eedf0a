// DR-IB-A2C, the paper's Algorithm 1, phase 2 (the encoder of phase 1 is the harness's latent
// model, which fills Task::state), readable top to bottom:
//
//   calibrate: episodes with uniform random actions fix the state and reward standardization
//   for epoch = 1..E (early stop after `patience` epochs without a better validation CVaR):
//     for episode = 1..K:  s <- state of a training window,  u ~ N(μθ(s), σθ(s)²),  a = bound(u),
//                          R <- reward of the objective at a,  store (s, a, u, R)
//     repeat `updates_per_epoch` times, on a minibatch:
//       critic:  quantile Huber loss of θω(s, a) against R + γ (1 - done) θω'(s', a')   (Eq. quantile_loss)
//       actor:   ∇θ (1/Nα) Σ_{i<=Nα} log πθ(a|s) θω_i(s, a)  + β_h entropy             (Eq. actor_update)
//                - λ_PAC ||θ||² / (2 σ_P²)                                              (Eq. pac_regularization)
//       target:  ω' <- τ ω + (1 - τ) ω'
//   answer: bound(μθ(s_test))
//
// Episodes are one step (all d parameters at once), so every transition is terminal and the
// bootstrap term of the target vanishes; the general form is kept (Transitions::done) and the
// blocks are tested with it. The variants (critic, risk measure, regularizer, normalization) and
// the A2C baselines are options of the same loop; docs/learning_plugins.md has every equation.
#include "actor_critic.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "eqbench/rl_common/blocks.hpp"
#include "eqbench/rl_common/learning_method.hpp"
#include "eqbench/sdk/metrics.hpp"
#include "eqbench/sdk/text.hpp"

namespace eqbench::rl {

namespace {

enum class Regularizer { kPac, kNone, kL2, kDropout };

Regularizer ParseRegularizer(std::string_view name) {
  if (name == "pac") return Regularizer::kPac;
  if (name == "none") return Regularizer::kNone;
  if (name == "l2") return Regularizer::kL2;
  if (name == "dropout") return Regularizer::kDropout;
  throw std::invalid_argument("unknown regularizer '" + std::string(name) + "' (pac, none, l2, dropout)");
}

// Actions drawn at the state whose return distribution is recorded after Fit (RecordReturnDistribution):
// enough rewards for the N = 51 empirical quantiles, whatever actions_per_task is (1 by default).
constexpr std::int64_t kReturnDistributionDraws = 64;
const std::vector<std::string> kCritics{"quantile", "value", "categorical", "iqn"};
const std::vector<std::string> kRisks{"cvar", "mean-var", "expectile", "var", "mean"};
const std::vector<std::string> kRegularizers{"pac", "none", "l2", "dropout"};
const std::vector<std::string> kNormalizations{"spectral", "none", "batchnorm", "layernorm"};

}  // namespace

ActorCriticConfig A2cBaseline() {
  ActorCriticConfig config;
  config.critic = "value";  // V(s), advantage R - V(s)
  config.risk = "mean";
  config.regularizer = "none";
  config.normalization = "none";
  config.loop.episodes_per_epoch = 256;
  config.loop.updates_per_epoch = 8;
  config.loop.early_stopping = EarlyStopping::kMean;
  return config;
}

sdk::FieldTable<ActorCriticConfig> ActorCriticFields(ActorCriticOptions exposed) {
  using C = ActorCriticConfig;
  constexpr sdk::OptionOrigin kOurs = sdk::OptionOrigin::kOurs;
  // The paper gives the A2C baselines no values of their own: every default they borrow is ours.
  const sdk::OptionOrigin papers = exposed == ActorCriticOptions::kWithVariants ? sdk::OptionOrigin::kPaper : kOurs;
  sdk::FieldTable<C> fields;
  fields.Include(&C::loop, LoopFields(papers))
      .Double(&C::actor_lr, "actor_lr", 0.0, 1.0, papers, "Adam learning rate of the policy (eta_theta)")
      .Double(&C::critic_lr, "critic_lr", 0.0, 1.0, papers, "Adam learning rate of the critic (eta_omega)")
      .Double(&C::entropy, "entropy", 0.0, {}, papers, "entropy bonus beta_h of the policy loss")
      .Int(&C::actor_samples, "actor_samples", 1, 4096, kOurs, "action draws per state in the policy gradient")
      .Int(&C::actions_per_task, "actions_per_task", 1, 4096, kOurs,
           "actions evaluated (one batch) per sampled training window")
      .Double(&C::variance_penalty, "variance_penalty", 0.0, {}, papers,
              "reward v - lambda u^2 with the objective's uncertainty u (objective units)")
      .String(&C::action_bound, "action_bound", {"clip", "squash"}, kOurs,
              "squash: a = sigmoid(4 (u - 1/2)); clip: the Gaussian draw clamped to [0,1]")
      .Double(&C::target_tau, "target_tau", 0.0, 1.0, kOurs, "EMA rate of the target critic per update")
      .Int(&C::critic_warmup, "critic_warmup", 0, 1'000'000, kOurs,
           "critic updates on the calibration episodes before the first epoch");
  if (exposed == ActorCriticOptions::kBaseline) return fields;
  return fields
      .String(&C::critic, "critic", kCritics, papers,
              "return critic: quantile, value (A2C's V(s)), categorical (C51), iqn")
      .Int(&C::quantiles, "quantiles", 2, 1000, papers, "N: quantiles of the quantile critic, atoms of C51")
      .Double(&C::huber_kappa, "huber_kappa", 1e-6, {}, papers, "kappa of the quantile Huber loss")
      .Double(&C::categorical_support, "categorical_support", 1e-3, {}, kOurs,
              "C51 atoms on [-support, support] (standardized rewards)")
      .String(&C::risk, "risk", kRisks, papers, "risk measure the actor maximizes over the critic's distribution")
      .Double(&C::risk_parameter, "risk_parameter", 0.0, {}, papers,
              "alpha (cvar, var), lambda (mean-var), tau (expectile)")
      .String(&C::regularizer, "regularizer", kRegularizers, papers, "policy regularizer: PAC-Bayes, none, L2, dropout")
      .Double(&C::pac_lambda, "pac_lambda", 0.0, {}, papers, "lambda_PAC of the PAC-Bayes penalty")
      .Double(&C::prior_variance, "prior_variance", 1e-12, {}, papers, "sigma_P^2 of the PAC-Bayes prior")
      .Double(&C::l2_weight, "l2_weight", 0.0, {}, papers, "weight of ||theta||^2 with regularizer l2")
      .Double(&C::dropout, "dropout", 0.0, 0.95, papers,
              "dropout rate of the policy's hidden layers with regularizer dropout")
      .String(&C::normalization, "normalization", kNormalizations, papers,
              "policy layer normalization: spectral (Lipschitz 1), none, batchnorm, layernorm")
      .Double(&C::robustness_epsilon, "robustness_epsilon", 0.0, {}, papers,
              "FGSM step on the standardized state after Fit (curve fgsm_improvement)")
      .Double(&C::certified_tolerance, "certified_tolerance", 1e-9, 1.0, kOurs,
              "answer move per parameter the certified radius guarantees (spectral only)");
}

struct ActorCritic::Impl final : LearningMethod {
  Impl(std::string plugin_name, const ActorCriticConfig& c)
      : LearningMethod(std::move(plugin_name), c.loop, c.variance_penalty, "policy mean"),
        config(c),
        critic_kind(ParseCriticKind(c.critic)),
        risk{ParseRiskKind(c.risk), c.risk_parameter},
        regularizer(ParseRegularizer(c.regularizer)),
        normalization(ParseNormalization(c.normalization)),
        bound(ParseActionBound(c.action_bound)) {
    const auto fail = [&](const std::string& why) { throw std::invalid_argument(plugin_ + ": " + why); };
    if (critic_kind == CriticKind::kValue && risk.kind != RiskKind::kMean)
      fail("critic 'value' learns only the mean return: use risk 'mean' (or a distributional critic)");
    if ((risk.kind == RiskKind::kCvar || risk.kind == RiskKind::kVar) &&
        !(c.risk_parameter > 0.0 && c.risk_parameter <= 1.0))
      fail("risk '" + c.risk + "' needs risk_parameter alpha in (0, 1], not " + sdk::NumberText(c.risk_parameter));
    if (risk.kind == RiskKind::kExpectile && !(c.risk_parameter > 0.0 && c.risk_parameter < 1.0))
      fail("risk 'expectile' needs risk_parameter tau in (0, 1), not " + sdk::NumberText(c.risk_parameter));
    if (normalization == Normalization::kBatchNorm && c.loop.batch < 2)
      fail("normalization 'batchnorm' needs batch >= 2 (batch statistics of one row are undefined)");
  }

  // --- Fit ---------------------------------------------------------------------------------

  void Build() override {
    const auto states = static_cast<std::int64_t>(calibration_.state.size());
    const auto actions = static_cast<std::int64_t>(calibration_.dim);
    policy = GaussianPolicy(GaussianPolicyOptions{
        .states = states,
        .actions = actions,
        .body = MlpOptions{.normalization = normalization,
                           .dropout = regularizer == Regularizer::kDropout ? config.dropout : 0.0},
        .bound = bound});
    const CriticOptions critic_options{.kind = critic_kind,
                                       .states = states,
                                       .actions = actions,
                                       .quantiles = config.quantiles,
                                       .huber_kappa = config.huber_kappa,
                                       .support = config.categorical_support};
    critic = MakeCritic(critic_options);
    target = MakeCritic(critic_options);
    SoftUpdate(*target, *critic, 1.0);
    actor_optimizer.emplace(policy->parameters(), torch::optim::AdamOptions(config.actor_lr));
    critic_optimizer.emplace(critic->parameters(), torch::optim::AdamOptions(config.critic_lr));

    // Fields: state, action a (what the equalizer got), pre-bound draw u, reward.
    replay.emplace(static_cast<std::size_t>(config.loop.replay_capacity),
                   std::vector<std::int64_t>{states, actions, actions, 1});
    for (const CalibrationEpisode& episode : calibration_.episodes) {
      const std::vector<float> action(episode.action.begin(), episode.action.end());
      const float reward = static_cast<float>(episode.reward);
      replay->Add({episode.state, action, action, std::span(&reward, 1)});
    }
    // The actor climbs the critic's risk value at actions the critic may not have seen: fitted first on
    // the random calibration episodes, the critic is accurate there from the first epoch on (with 200
    // updates on 256 episodes it overestimated the actions the policy moved to by 1-1.6 reward
    // standard deviations, and the validation collapsed: docs/learning_plugins.md).
    for (int update = 0; update < config.critic_warmup; ++update) CriticStep(Sample(0).first);
  }

  // A minibatch from the replay (from its newest `newest` rows; 0: all) and the draws u behind it.
  std::pair<Transitions, torch::Tensor> Sample(std::size_t newest) {
    const std::vector<torch::Tensor> b = replay->Sample(static_cast<std::size_t>(config.loop.batch), *rng_, newest);
    return {Transitions{.states = b[0],
                        .actions = b[1],
                        .rewards = b[3].squeeze(1),
                        .next_states = {},
                        .done = torch::ones({b[0].size(0)})},
            b[2]};
  }

  // Algorithm 1's inner loop: K episodes, then the updates.
  std::vector<std::pair<std::string, double>> Epoch(int /*epoch*/) override {
    const std::size_t fresh = CollectEpisodes();
    // A2C learns on-policy, from this epoch's episodes only; the distributional critics from the replay.
    const bool on_policy = critic_kind == CriticKind::kValue;
    const int updates = on_policy && fresh == 0 ? 0 : config.loop.updates_per_epoch;
    double actor_loss = 0.0, critic_loss = 0.0;
    const double return_kl = fresh > 0 ? ReturnKl(Sample(fresh).first) : std::numeric_limits<double>::quiet_NaN();
    policy->train();
    for (int update = 0; update < updates; ++update) {
      const auto [batch, draws] = Sample(on_policy ? fresh : 0);
      critic_loss += CriticStep(batch);
      actor_loss += ActorStep(batch, draws);
    }
    // The losses are NaN (0/0) when an epoch stored nothing to learn from.
    return {{std::string(sdk::metrics::kActorLoss), actor_loss / updates},
            {std::string(sdk::metrics::kCriticLoss), critic_loss / updates},
            {std::string(sdk::metrics::kReturnKl), return_kl},
            {std::string(sdk::metrics::kMeanReward), epoch_reward},
            {std::string(sdk::metrics::kKlPosteriorPrior),
             KlPosteriorPrior(policy->parameters(), config.prior_variance, config.prior_variance)},
            {std::string(sdk::metrics::kPolicyLipschitzBound), policy->body()->LipschitzBound()}};
  }

  // K episodes of the current policy (evaluation mode: no dropout, frozen normalization); returns
  // how many transitions were stored.
  std::size_t CollectEpisodes() {
    policy->eval();
    torch::NoGradGuard no_grad;
    std::size_t stored = 0;
    double reward_sum = 0.0;
    const std::int64_t draws = config.actions_per_task, dim = static_cast<std::int64_t>(calibration_.dim);
    for (int episode = 0; episode < config.loop.episodes_per_epoch; ++episode) {
      sdk::Task& task = training_->SampleTask(*rng_);
      const std::vector<float> state = StandardizedObservation(task, view_, calibration_, plugin_);
      const GaussianPolicyImpl::Distribution distribution = policy->forward(RowTensor(state));
      const torch::Tensor u = GaussianPolicyImpl::Sample(distribution, torch::randn({draws, dim}, generator_));
      const torch::Tensor a = policy->Bound(u);
      const std::vector<double> points = ToDoubles(a);
      std::vector<double> values(static_cast<std::size_t>(draws));
      const std::size_t done = EvaluatePenalized(task.objective, points, values, config.variance_penalty);
      for (std::size_t i = 0; i < done; ++i) {
        if (!std::isfinite(values[i])) continue;  // a window the objective could not score
        const float reward = static_cast<float>(calibration_.reward(values[i]));
        const torch::Tensor a_i = a[static_cast<std::int64_t>(i)].contiguous(),
                            u_i = u[static_cast<std::int64_t>(i)].contiguous();
        replay->Add({state, std::span(a_i.data_ptr<float>(), calibration_.dim),
                     std::span(u_i.data_ptr<float>(), calibration_.dim), std::span(&reward, 1)});
        reward_sum += reward;
        ++stored;
      }
    }
    epoch_reward = stored > 0 ? reward_sum / static_cast<double>(stored) : std::numeric_limits<double>::quiet_NaN();
    return stored;
  }

  // Table IV's KL: the rewards this epoch's episodes drew against the critic's return distribution at
  // the same states and actions (before this epoch's updates), as pooled histograms (HistogramKl).
  double ReturnKl(const Transitions& batch) {
    torch::NoGradGuard no_grad;
    const std::vector<double> predicted = ToDoubles(critic->Quantiles(batch.states, batch.actions).flatten());
    const std::vector<double> empirical = ToDoubles(batch.rewards.flatten());
    return HistogramKl(empirical, predicted);
  }

  double CriticStep(const Transitions& batch) {
    const torch::Tensor loss =
        critic->Loss(batch, /*next_actions: every transition is terminal*/ {}, *target, config.loop.gamma, generator_);
    critic_optimizer->zero_grad();
    loss.backward();
    critic_optimizer->step();
    SoftUpdate(*target, *critic, config.target_tau);
    return Checked(loss, "critic loss");
  }

  double ActorStep(const Transitions& batch, const torch::Tensor& raw_actions) {
    const std::int64_t rows = batch.states.size(0), dim = static_cast<std::int64_t>(calibration_.dim);
    const ActorLoss gradient =
        critic_kind == CriticKind::kValue
            ? AdvantageLoss(*policy, *critic, batch.states, raw_actions, batch.rewards)
            : RiskPolicyGradientLoss(*policy, *critic, risk, batch.states,
                                     torch::randn({rows, config.actor_samples, dim}, generator_));
    torch::Tensor loss = gradient.loss - config.entropy * GaussianPolicyImpl::Entropy(gradient.distribution).mean();
    if (regularizer == Regularizer::kPac)
      loss = loss + PacPenalty(policy->parameters(), config.pac_lambda, config.prior_variance);
    if (regularizer == Regularizer::kL2) loss = loss + config.l2_weight * SquaredNorm(policy->parameters());
    actor_optimizer->zero_grad();
    loss.backward();
    actor_optimizer->step();
    return Checked(loss, "actor loss");
  }

  // --- robustness (Table VIII) -----------------------------------------------------------------
  // The harness gives a plugin states, not the encoder's gradients, so the attack is on the state:
  // s' = s - ε sign(∇_s ρ(Z(s, answer(s)))), the step that most lowers the critic's risk value of the
  // answer to first order, and the answer at s' is scored on the clean window's objective.
  void AfterFit(Validator& validator, sdk::Progress& progress, int last_epoch) override {
    const auto clean = [&](std::span<const float> state) { return Answer(state); };
    const auto attacked = [&](std::span<const float> state) { return Answer(FgsmState(state)); };
    const double alpha = config.loop.validation_alpha;
    // C51 reads its quantiles off a step-function CDF: no gradient in s, so no FGSM figure.
    if (RiskValue(torch::zeros({1, static_cast<std::int64_t>(calibration_.state.size())}).set_requires_grad(true))
            .requires_grad()) {
      progress.Record(sdk::metrics::kFgsmCleanImprovement, last_epoch,
                      validator.Run(*training_, view_, calibration_, clean, alpha).mean_improvement);
      progress.Record(sdk::metrics::kFgsmImprovement, last_epoch,
                      validator.Run(*training_, view_, calibration_, attacked, alpha).mean_improvement);
    }
    // Spectral layers are each at most 1-Lipschitz and the squash has slope <= 1, so the answer moves
    // by at most L ||Δs||_2 per parameter: within tolerance / L it moves by at most the tolerance.
    if (normalization == Normalization::kSpectral) {
      const double lipschitz = policy->body()->LipschitzBound();
      progress.Record(sdk::metrics::kCertifiedRadius, last_epoch,
                      config.certified_tolerance / std::max(lipschitz, 1e-12));
    }
    RecordReturnDistribution(progress, last_epoch);
  }

  // The return distribution of one training state after Fit (the report's return_distribution
  // figure): for actions a_k ~ pi(s), the critic's quantiles of Z(s, a_k) pooled against the
  // standardized rewards the objective gave a_k, both as N quantiles at tau_i = (2i - 1) / 2N
  // (empirical: the order statistic at ceil(tau_i K)). Curves return_quantile_i and
  // empirical_return_quantile_i (i = 1..N) at the last epoch.
  void RecordReturnDistribution(sdk::Progress& progress, int last_epoch) {
    policy->eval();
    torch::NoGradGuard no_grad;
    sdk::Task& task = training_->SampleTask(*rng_);
    const std::vector<float> state = StandardizedObservation(task, view_, calibration_, plugin_);
    const std::int64_t draws = std::max<std::int64_t>(config.actions_per_task, kReturnDistributionDraws);
    const std::int64_t dim = static_cast<std::int64_t>(calibration_.dim);
    const torch::Tensor u =
        GaussianPolicyImpl::Sample(policy->forward(RowTensor(state)), torch::randn({draws, dim}, generator_));
    const torch::Tensor a = policy->Bound(u);
    std::vector<double> values(static_cast<std::size_t>(draws));
    const std::size_t done = EvaluatePenalized(task.objective, ToDoubles(a), values, config.variance_penalty);
    std::vector<double> empirical;
    for (std::size_t i = 0; i < done; ++i)
      if (std::isfinite(values[i])) empirical.push_back(calibration_.reward(values[i]));
    if (empirical.empty()) return;
    const torch::Tensor states = RowTensor(state).expand({draws, static_cast<std::int64_t>(state.size())});
    std::vector<double> predicted = ToDoubles(critic->Quantiles(states, a).flatten());
    const auto quantile = [](std::vector<double>& x, double tau) {
      std::sort(x.begin(), x.end());
      const auto k = static_cast<std::size_t>(std::ceil(tau * static_cast<double>(x.size())));
      return x[std::clamp<std::size_t>(k, 1, x.size()) - 1];
    };
    const int n = config.quantiles;
    for (int i = 1; i <= n; ++i) {
      const double tau = (2.0 * i - 1.0) / (2.0 * n);
      const std::string level = std::to_string(i);
      progress.Record(std::string(sdk::metrics::kReturnQuantilePrefix) + level, last_epoch, quantile(predicted, tau));
      progress.Record(std::string(sdk::metrics::kEmpiricalReturnQuantilePrefix) + level, last_epoch,
                      quantile(empirical, tau));
    }
  }

  // ρ(Z(s, answer(s))) summed over the rows of s (evaluation mode).
  torch::Tensor RiskValue(const torch::Tensor& s) {
    policy->eval();
    return risk(critic->Quantiles(s, policy->Bound(policy->forward(s).mean))).sum();
  }

  std::vector<float> FgsmState(std::span<const float> state) {
    torch::Tensor s = RowTensor(state).clone().set_requires_grad(true);
    const torch::Tensor gradient = torch::autograd::grad({RiskValue(s)}, {s})[0];
    const torch::Tensor moved = (s - config.robustness_epsilon * gradient.sign()).detach().contiguous();
    return std::vector<float>(moved.data_ptr<float>(), moved.data_ptr<float>() + moved.numel());
  }

  // --- answers -----------------------------------------------------------------------------

  std::vector<double> Answer(std::span<const float> state) override {
    policy->eval();
    torch::NoGradGuard no_grad;
    return ToDoubles(policy->Answer(RowTensor(state)));
  }

  void SaveBest() override { best = Snapshot(*policy); }
  void RestoreBest() override { Restore(*policy, best); }

  ActorCriticConfig config;
  CriticKind critic_kind;
  RiskMeasure risk;
  Regularizer regularizer;
  Normalization normalization;
  ActionBound bound;

  GaussianPolicy policy{nullptr};
  std::shared_ptr<ReturnCriticImpl> critic, target;
  std::optional<torch::optim::Adam> actor_optimizer, critic_optimizer;
  std::optional<ReplayBuffer> replay;
  std::vector<torch::Tensor> best;
  double epoch_reward = 0.0;
};

ActorCritic::ActorCritic(std::string plugin, const ActorCriticConfig& config)
    : impl_(std::make_unique<Impl>(std::move(plugin), config)) {}
ActorCritic::~ActorCritic() = default;
void ActorCritic::Fit(sdk::TrainingSet& training, sdk::Progress& progress) { impl_->Fit(training, progress); }
sdk::OptimizeResult ActorCritic::Optimize(sdk::Task& task) { return impl_->Optimize(task); }

}  // namespace eqbench::rl
