// The shared RL blocks: losses and projections on hand-computed cases, critics that learn a known
// return distribution, risk measures, spectral normalization, the Gaussian policy, the CVaR policy
// gradient against finite differences, replay, target updates, PAC-Bayes terms, the window
// features, calibration, validation and the epoch loop with early stopping.
#include <gtest/gtest.h>

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <tuple>

#include "eqbench/rl_common/blocks.hpp"
#include "eqbench/rl_common/training.hpp"
#include "eqbench/sdk/metrics.hpp"
#include "learning_test_support.hpp"

namespace eqbench::rl {
namespace {

using learning_test::ProblemKind;
using learning_test::RecordingProgress;
using learning_test::SyntheticProblem;
using learning_test::SyntheticTrainingSet;

torch::Tensor Row(std::vector<double> values) { return torch::tensor(values, torch::kDouble).unsqueeze(0); }

double Risk(RiskKind kind, double parameter, const torch::Tensor& quantiles) {
  return RiskMeasure{kind, parameter}(quantiles).item<double>();
}

TEST(QuantileMidpoints, AreTheCentresOfNEqualBins) {
  const torch::Tensor taus = QuantileMidpoints(51, torch::kDouble);
  ASSERT_EQ(taus.size(0), 51);
  EXPECT_DOUBLE_EQ(taus[0].item<double>(), 1.0 / 102.0);
  EXPECT_DOUBLE_EQ(taus[50].item<double>(), 101.0 / 102.0);
  EXPECT_NEAR(taus.mean().item<double>(), 0.5, 1e-12);
}

TEST(QuantileHuberLoss, MatchesTheDefinitionOnBothSidesOfKappa) {
  const torch::Tensor tau = torch::tensor({0.25}, torch::kDouble);
  // δ = 2 > κ: κ(|δ| - κ/2) = 1.5, weight |τ - 0| = 0.25.
  EXPECT_DOUBLE_EQ(QuantileHuberLoss(Row({0.0}), tau, Row({2.0}), 1.0).item<double>(), 0.375);
  // δ = -0.5: δ²/2 = 0.125, weight |τ - 1| = 0.75.
  EXPECT_DOUBLE_EQ(QuantileHuberLoss(Row({0.0}), tau, Row({-0.5}), 1.0).item<double>(), 0.09375);
  // Averaged over predictions and targets: two targets, one on each side.
  EXPECT_DOUBLE_EQ(QuantileHuberLoss(Row({0.0}), tau, Row({2.0, -0.5}), 1.0).item<double>(), (0.375 + 0.09375) / 2);
}

TEST(ProjectCategorical, SplitsMassBetweenNeighbouringAtomsAndClampsTheEnds) {
  const torch::Tensor atoms = torch::tensor({-1.0, 0.0, 1.0}, torch::kDouble);
  const torch::Tensor any = torch::tensor({{0.2, 0.3, 0.5}}, torch::kDouble);
  const torch::Tensor terminal = torch::ones({1}, torch::kDouble);
  // A terminal reward of 0.25 lies a quarter of the way from atom 0 to atom 1.
  EXPECT_TRUE(torch::allclose(ProjectCategorical(torch::tensor({0.25}, torch::kDouble), terminal, any, atoms, 0.9),
                              torch::tensor({{0.0, 0.75, 0.25}}, torch::kDouble)));
  // Out of the support: all of it on the end atom.
  EXPECT_TRUE(torch::allclose(ProjectCategorical(torch::tensor({5.0}, torch::kDouble), terminal, any, atoms, 0.9),
                              torch::tensor({{0.0, 0.0, 1.0}}, torch::kDouble)));
  // Bootstrapped: r + γ z_j with r = 0, γ = 0.5 moves the atoms to -0.5, 0, 0.5.
  const torch::Tensor next =
      ProjectCategorical(torch::zeros({1}, torch::kDouble), torch::zeros({1}, torch::kDouble), any, atoms, 0.5);
  EXPECT_TRUE(torch::allclose(next, torch::tensor({{0.1, 0.3 + 0.1 + 0.25, 0.25}}, torch::kDouble)));
  EXPECT_NEAR(next.sum().item<double>(), 1.0, 1e-12);
}

// Trains `kind` on a single state-action whose reward is uniform on [0, 1] (a known return
// distribution) and returns its quantiles at τ_i. κ = 0.01: with κ = 1 (the paper's) every error
// on [0, 1] is in the Huber loss's quadratic zone, where it learns expectiles, not quantiles.
torch::Tensor LearnUniformReturns(CriticKind kind) {
  torch::manual_seed(3);
  at::Generator generator = at::detail::createCPUGenerator(5);
  const CriticOptions options{
      .kind = kind, .states = 2, .actions = 1, .quantiles = 21, .huber_kappa = 0.01, .support = 1.5};
  std::shared_ptr<ReturnCriticImpl> critic = MakeCritic(options), target = MakeCritic(options);
  torch::optim::Adam adam(critic->parameters(), torch::optim::AdamOptions(5e-3));
  const torch::Tensor states = torch::full({64, 2}, 0.3), actions = torch::full({64, 1}, 0.7);
  for (int step = 0; step < 400; ++step) {
    const Transitions batch{.states = states,
                            .actions = actions,
                            .rewards = torch::rand({64}, generator),
                            .next_states = {},
                            .done = torch::ones({64})};
    const torch::Tensor loss = critic->Loss(batch, {}, *target, 0.98, generator);
    adam.zero_grad();
    loss.backward();
    adam.step();
  }
  torch::NoGradGuard no_grad;
  return critic->Quantiles(states.narrow(0, 0, 1), actions.narrow(0, 0, 1)).squeeze(0);
}

TEST(ReturnCritics, LearnTheQuantilesOfAUniformReturn) {
  for (CriticKind kind : {CriticKind::kQuantile, CriticKind::kCategorical, CriticKind::kIqn}) {
    SCOPED_TRACE(static_cast<int>(kind));
    const torch::Tensor quantiles = LearnUniformReturns(kind);
    const torch::Tensor expected = QuantileMidpoints(quantiles.size(0));  // IQN is read at its own 20 levels
    // Within about two quantile spacings (0.048) everywhere, tails included, and centred: a critic
    // that learned only the mean would be 0.48 off at the ends.
    EXPECT_LT((quantiles - expected).abs().max().item<double>(), 0.12) << quantiles;
    EXPECT_NEAR(quantiles.mean().item<double>(), 0.5, 0.05);
  }
  const torch::Tensor value = LearnUniformReturns(CriticKind::kValue);
  ASSERT_EQ(value.size(0), 1);
  EXPECT_NEAR(value[0].item<double>(), 0.5, 0.05);
}

// --- The risk bandit (learning_test_support.hpp): known return distributions of two actions. ---

// The τ_i-quantiles of an arm at the midpoints τ_i = (2i - 1) / 2N, from its quantile function.
torch::Tensor AnalyticQuantiles(learning_test::BanditArm arm, std::int64_t n) {
  const torch::Tensor taus = QuantileMidpoints(n, torch::kDouble);
  std::vector<double> q;
  for (std::int64_t i = 0; i < n; ++i) q.push_back(learning_test::BanditReturn(arm, taus[i].item<double>()));
  return torch::tensor(q, torch::kDouble);
}

// The quantile loss alone, level by level in its output order (no network, no sorting): over a fine
// deterministic grid of an arm's returns (its quantile function at (j - 1/2) / M), the loss of level
// τ_i is larger 0.02 below and 0.02 above the analytic τ_i-quantile than at it, so its minimizer is
// within 0.02 of it, for each of the N = 51 levels. A flipped loss sign would put level i at the
// (1 - τ_i)-quantile (5 or more away in the risky arm's tail), a grid i/N instead of (2i - 1)/2N
// would move the risky tail's levels by 0.2. κ = 1e-3: a quantile regression (with a large κ the
// minimizer is a Huber quantile, pulled towards the mean: the next test).
TEST(RiskBandit, TheQuantileLossIsMinimizedAtTheAnalyticQuantiles) {
  constexpr std::int64_t kLevels = 51, kGrid = 20000;
  constexpr double kStep = 0.02, kKappa = 1e-3;
  const torch::Tensor taus = QuantileMidpoints(kLevels, torch::kDouble);
  for (const learning_test::BanditArm arm : {learning_test::BanditArm::kSafe, learning_test::BanditArm::kRisky}) {
    std::vector<double> grid;
    for (std::int64_t j = 0; j < kGrid; ++j) grid.push_back(learning_test::BanditReturn(arm, (j + 0.5) / kGrid));
    const torch::Tensor targets = torch::tensor(grid, torch::kDouble).unsqueeze(0);
    const torch::Tensor expected = AnalyticQuantiles(arm, kLevels);
    for (std::int64_t i = 0; i < kLevels; ++i) {
      const torch::Tensor level = taus.narrow(0, i, 1);
      const auto loss = [&](double theta) {
        return QuantileHuberLoss(Row({theta}), level, targets, kKappa).item<double>();
      };
      const double q = expected[i].item<double>();
      EXPECT_LT(loss(q), loss(q - kStep)) << "arm " << static_cast<int>(arm) << ", level " << i + 1;
      EXPECT_LT(loss(q), loss(q + kStep)) << "arm " << static_cast<int>(arm) << ", level " << i + 1;
    }
  }
}

// A critic trained as dr-ib-a2c trains it (Adam at its critic_lr 1e-3, minibatches of 64 terminal
// transitions, N = 51, 22 + 1 -> 128 -> 64 -> N) on the risk bandit: one shared state, the two
// arms' actions, each transition's reward the arm's return on a fresh window. Returns its
// quantiles at the safe and the risky action.
std::pair<torch::Tensor, torch::Tensor> LearnBanditQuantiles(CriticKind kind, double kappa, int steps) {
  torch::manual_seed(7);
  at::Generator generator = at::detail::createCPUGenerator(8);
  const CriticOptions options{.kind = kind, .states = 22, .actions = 1, .quantiles = 51, .huber_kappa = kappa};
  std::shared_ptr<ReturnCriticImpl> critic = MakeCritic(options), target = MakeCritic(options);
  torch::optim::Adam adam(critic->parameters(), torch::optim::AdamOptions(1e-3));
  constexpr std::int64_t kBatch = 64;
  const torch::Tensor states = torch::zeros({kBatch, 22});
  const torch::Tensor risky = torch::arange(kBatch) % 2 == 1;  // alternate rows: safe, risky
  const torch::Tensor actions =
      torch::where(risky, learning_test::kRiskyAction, learning_test::kSafeAction).unsqueeze(1).to(torch::kFloat);
  for (int step = 0; step < steps; ++step) {
    const torch::Tensor u = torch::rand({kBatch}, generator, torch::kDouble);
    const torch::Tensor safe_return = 0.9 + 0.2 * u;
    const torch::Tensor risky_return = torch::where(u < 0.1, -5.0 + 20.0 * u, 2.2 + 0.8 * (u - 0.1) / 0.9);
    const Transitions batch{.states = states,
                            .actions = actions,
                            .rewards = torch::where(risky, risky_return, safe_return).to(torch::kFloat),
                            .next_states = {},
                            .done = torch::ones({kBatch})};
    const torch::Tensor loss = critic->Loss(batch, {}, *target, 0.98, generator);
    adam.zero_grad();
    loss.backward();
    adam.step();
  }
  torch::NoGradGuard no_grad;
  const torch::Tensor one = torch::zeros({1, 22});
  const auto at = [&](double action) {
    return critic->Quantiles(one, torch::full({1, 1}, action)).squeeze(0).to(torch::kDouble);
  };
  return {at(learning_test::kSafeAction), at(learning_test::kRiskyAction)};
}

// The rewards here are BanditReturn itself (no standardization): the safe arm on [0.9, 1.1], the
// risky one on [-5, -3] (10 %) and [2.2, 3]. With κ = 0.1 the quantile critic recovers every one of
// the 51 quantiles of both arms within 0.2 (mean error within 0.05; measured 0.07 and 0.03); the CVaR at 10 % of its
// quantiles (the 5 lowest) prefers the safe arm and the mean the risky one, each within 0.15 of the
// analytic value. A CVaR reading the upper tail, or the quantiles of the wrong action, fails here.
TEST(RiskBandit, TheQuantileCriticRecoversEachActionsQuantiles) {
  const auto [safe, risky] = LearnBanditQuantiles(CriticKind::kQuantile, 0.1, 3000);
  using learning_test::BanditArm;
  for (const auto& [name, learned, arm] :
       {std::tuple("safe", safe, BanditArm::kSafe), std::tuple("risky", risky, BanditArm::kRisky)}) {
    SCOPED_TRACE(name);
    const torch::Tensor expected = AnalyticQuantiles(arm, 51);
    const torch::Tensor error = (learned - expected).abs();
    std::printf(
        "%s arm: quantile error max %.3f, mean %.3f; CVaR_0.1 %.3f (analytic %.3f), mean %.3f (analytic %.3f)\n", name,
        error.max().item<double>(), error.mean().item<double>(), Risk(RiskKind::kCvar, 0.1, learned.unsqueeze(0)),
        learning_test::BanditCvar(arm, 0.1), Risk(RiskKind::kMean, 0.0, learned.unsqueeze(0)),
        learning_test::BanditMean(arm));
    EXPECT_LT(error.max().item<double>(), 0.2) << learned;
    EXPECT_LT(error.mean().item<double>(), 0.05) << learned;
    // The CVaR at α = 0.1 of N = 51 quantiles averages the 5 lowest, τ = 0.0098..0.088: the mean of the
    // quantile function over [0, 0.098] (the 5/51 lowest tenth), not quite BanditCvar(0.1).
    EXPECT_NEAR(Risk(RiskKind::kCvar, 0.1, learned.unsqueeze(0)), expected.narrow(0, 0, 5).mean().item<double>(), 0.15);
    EXPECT_NEAR(Risk(RiskKind::kMean, 0.0, learned.unsqueeze(0)), learning_test::BanditMean(arm), 0.15);
  }
  EXPECT_GT(Risk(RiskKind::kCvar, 0.1, safe.unsqueeze(0)), Risk(RiskKind::kCvar, 0.1, risky.unsqueeze(0)));
  EXPECT_GT(Risk(RiskKind::kMean, 0.0, risky.unsqueeze(0)), Risk(RiskKind::kMean, 0.0, safe.unsqueeze(0)));
}

// With the paper's κ = 1 (dr-ib-a2c's default, on rewards of about this spread once standardized)
// the loss is quadratic for errors below 1: the levels are Huber quantiles, the tail ones pulled
// towards the mean (the analytic minimizers of the risky arm's 5 lowest levels average -3.56, not
// -4.02). The CVaR still ranks the arms as the analytic one does.
TEST(RiskBandit, WithThePapersKappaTheCvarStillPrefersTheSafeArm) {
  const auto [safe, risky] = LearnBanditQuantiles(CriticKind::kQuantile, 1.0, 3000);
  const double cvar_safe = Risk(RiskKind::kCvar, 0.1, safe.unsqueeze(0)),
               cvar_risky = Risk(RiskKind::kCvar, 0.1, risky.unsqueeze(0));
  std::printf("kappa 1: CVaR_0.1 safe %.3f, risky %.3f (analytic quantiles: %.3f, %.3f)\n", cvar_safe, cvar_risky,
              AnalyticQuantiles(learning_test::BanditArm::kSafe, 51).narrow(0, 0, 5).mean().item<double>(),
              AnalyticQuantiles(learning_test::BanditArm::kRisky, 51).narrow(0, 0, 5).mean().item<double>());
  EXPECT_GT(cvar_safe, cvar_risky + 2.0);
  EXPECT_GT(Risk(RiskKind::kMean, 0.0, risky.unsqueeze(0)), Risk(RiskKind::kMean, 0.0, safe.unsqueeze(0)) + 0.5);
}

TEST(ReturnCritics, BootstrapOnlyThroughNonTerminalTransitions) {
  torch::manual_seed(4);
  at::Generator generator = at::detail::createCPUGenerator(1);
  for (CriticKind kind : {CriticKind::kQuantile, CriticKind::kValue, CriticKind::kCategorical}) {
    const CriticOptions options{.kind = kind, .states = 3, .actions = 2, .quantiles = 11};
    std::shared_ptr<ReturnCriticImpl> critic = MakeCritic(options), target = MakeCritic(options);
    const torch::Tensor s = torch::randn({8, 3}), a = torch::rand({8, 2});
    const Transitions terminal{.states = s,
                               .actions = a,
                               .rewards = torch::rand({8}),
                               .next_states = torch::randn({8, 3}),
                               .done = torch::ones({8})};
    Transitions bootstrapped = terminal;
    bootstrapped.done = torch::zeros({8});
    const torch::Tensor next_actions = torch::rand({8, 2});
    const double without = critic->Loss(terminal, {}, *target, 0.98, generator).item<double>();
    EXPECT_NEAR(critic->Loss(terminal, next_actions, *target, 0.98, generator).item<double>(), without, 1e-6);
    EXPECT_NEAR(critic->Loss(bootstrapped, next_actions, *target, 0.0, generator).item<double>(), without, 1e-6);
    EXPECT_GT(std::abs(critic->Loss(bootstrapped, next_actions, *target, 0.98, generator).item<double>() - without),
              1e-4);
  }
}

TEST(RiskMeasure, OnKnownQuantiles) {
  const torch::Tensor q = (torch::arange(1, 11, torch::kDouble) / 10.0).unsqueeze(0);  // 0.1 ... 1.0
  EXPECT_NEAR(Risk(RiskKind::kCvar, 0.2, q), 0.15, 1e-12);                             // the 2 lowest
  EXPECT_NEAR(Risk(RiskKind::kCvar, 0.01, q), 0.1, 1e-12);                             // at least one
  EXPECT_NEAR(Risk(RiskKind::kVar, 0.2, q), 0.2, 1e-12);
  EXPECT_NEAR(Risk(RiskKind::kMean, 0.0, q), 0.55, 1e-12);
  EXPECT_NEAR(Risk(RiskKind::kMeanVariance, 0.5, q), 0.55 - 0.5 * 0.0825, 1e-12);
  EXPECT_NEAR(Risk(RiskKind::kExpectile, 0.5, q), 0.55, 1e-12);
  // The τ-expectile e solves τ Σ (z - e)+ = (1 - τ) Σ (e - z)+: check the balance directly.
  const double e = Risk(RiskKind::kExpectile, 0.1, q);
  double above = 0.0, below = 0.0;
  for (int i = 1; i <= 10; ++i) (i / 10.0 > e ? above : below) += std::abs(i / 10.0 - e);
  EXPECT_NEAR(0.1 * above, 0.9 * below, 1e-6);
  EXPECT_LT(e, 0.55);
}

TEST(SpectralNormalization, BoundsEveryLayerByOne) {
  torch::manual_seed(1);
  Mlp spectral(MlpOptions{.inputs = 22, .hidden = {128, 64}, .outputs = 8, .normalization = Normalization::kSpectral});
  Mlp plain(MlpOptions{.inputs = 22, .hidden = {128, 64}, .outputs = 8});
  {
    torch::NoGradGuard no_grad;
    for (torch::Tensor& p : spectral->parameters()) p.mul_(3.0);  // every layer's σ well above 1
    for (torch::Tensor& p : plain->parameters()) p.mul_(3.0);
  }
  for (int i = 0; i < 50; ++i) spectral->forward(torch::randn({4, 22}));  // power iterations
  EXPECT_NEAR(spectral->LipschitzBound(), 1.0, 0.02);
  EXPECT_GT(plain->LipschitzBound(), 10.0);
  SpectralLinear layer(10, 6);
  for (int i = 0; i < 50; ++i) layer->forward(torch::randn({2, 10}));
  layer->eval();
  EXPECT_LE(at::linalg_svdvals(layer->NormalizedWeight()).max().item<double>(), 1.0 + 1e-3);
  const torch::Tensor before = layer->NormalizedWeight();
  layer->forward(torch::randn({2, 10}));  // evaluation mode: no power-iteration step
  EXPECT_TRUE(torch::equal(before, layer->NormalizedWeight()));
  {
    torch::NoGradGuard no_grad;
    for (torch::Tensor& p : layer->parameters()) p.mul_(1e-3);  // σ below 1: left as it is
  }
  EXPECT_TRUE(torch::equal(layer->NormalizedWeight(), layer->parameters()[0]));
}

TEST(GaussianPolicy, LogProbEntropyAndBounds) {
  torch::manual_seed(2);
  for (ActionBound bound : {ActionBound::kClip, ActionBound::kSquash}) {
    GaussianPolicy policy(GaussianPolicyOptions{.states = 5, .actions = 3, .body = {}, .bound = bound});
    policy->to(torch::kDouble);
    const torch::Tensor s = torch::randn({4, 5}, torch::kDouble);
    const GaussianPolicyImpl::Distribution d = policy->forward(s);
    const torch::Tensor std = d.log_std.exp();
    EXPECT_TRUE((std >= 0.01 - 1e-12).all().item<bool>() && (std <= 1.0 + 1e-12).all().item<bool>());
    const torch::Tensor u = d.mean + 0.3;
    const torch::Tensor expected =
        (-0.5 * (0.3 / std).pow(2) - std.log() - 0.5 * std::log(2 * std::numbers::pi)).sum(-1);
    EXPECT_TRUE(torch::allclose(GaussianPolicyImpl::LogProb(d, u), expected));
    EXPECT_TRUE(torch::allclose(GaussianPolicyImpl::Entropy(d),
                                (0.5 * std::log(2 * std::numbers::pi * std::numbers::e) + std.log()).sum(-1)));
    const torch::Tensor far = policy->Bound(torch::tensor({-3.0, 0.5, 4.0}, torch::kDouble));
    EXPECT_TRUE((far >= 0).all().item<bool>() && (far <= 1).all().item<bool>());
    const torch::Tensor answer = policy->Answer(s);
    EXPECT_TRUE((answer >= 0).all().item<bool>() && (answer <= 1).all().item<bool>());
  }
}

// The paper checks its CVaR policy gradient against finite differences on three states (1.37 %
// mean relative error). Here: the score-function estimate the actor uses, with S draws per state,
// against central differences of the objective it estimates (the CVaR_0.1 of a random quantile
// critic's distribution, averaged over the same draws) along the estimate's direction and along a
// random direction, one state at a time, in double precision.
TEST(RiskPolicyGradient, MatchesFiniteDifferencesOnThreeStates) {
  torch::manual_seed(11);
  GaussianPolicy policy(
      GaussianPolicyOptions{.states = 22, .actions = 4, .body = MlpOptions{.normalization = Normalization::kSpectral}});
  std::shared_ptr<ReturnCriticImpl> critic = MakeCritic(CriticOptions{.states = 22, .actions = 4});
  policy->to(torch::kDouble);
  critic->to(torch::kDouble);
  policy->eval();
  const RiskMeasure cvar{RiskKind::kCvar, 0.1};
  const std::vector<torch::Tensor> parameters = policy->parameters();
  const auto shift = [&](const std::vector<torch::Tensor>& direction, double step) {
    torch::NoGradGuard no_grad;
    for (std::size_t i = 0; i < parameters.size(); ++i) parameters[i].add_(direction[i], step);
  };
  const auto unit = [](std::vector<torch::Tensor> v) {
    double norm = 0.0;
    for (const torch::Tensor& t : v) norm += t.pow(2).sum().item<double>();
    for (torch::Tensor& t : v) t = t / std::sqrt(norm);
    return v;
  };
  constexpr double kStep = 1e-4;
  double relative_error_sum = 0.0;
  for (int state = 0; state < 3; ++state) {
    const torch::Tensor s = torch::randn({1, 22}, torch::kDouble);
    const torch::Tensor noise = torch::randn({1, 20000, 4}, torch::kDouble);
    for (torch::Tensor& p : policy->parameters()) p.mutable_grad() = torch::Tensor();
    RiskPolicyGradientLoss(*policy, *critic, cvar, s, noise).loss.backward();
    std::vector<torch::Tensor> gradient, random;
    for (const torch::Tensor& p : parameters) {
      gradient.push_back(-p.grad().clone());  // the loss is the negative estimate
      random.push_back(torch::randn_like(p));
    }
    double norm = 0.0;
    for (const torch::Tensor& g : gradient) norm += g.pow(2).sum().item<double>();
    norm = std::sqrt(norm);
    for (const bool own : {true, false}) {
      const std::vector<torch::Tensor> direction = unit(own ? gradient : random);
      double analytic = 0.0;
      for (std::size_t i = 0; i < parameters.size(); ++i) analytic += (gradient[i] * direction[i]).sum().item<double>();
      torch::NoGradGuard no_grad;
      shift(direction, kStep);
      const double up = ExpectedRisk(*policy, *critic, cvar, s, noise).item<double>();
      shift(direction, -2 * kStep);
      const double down = ExpectedRisk(*policy, *critic, cvar, s, noise).item<double>();
      shift(direction, kStep);
      const double numeric = (up - down) / (2 * kStep);
      // Along the estimate's own direction the analytic value is its norm: a relative error. Along
      // a random direction the projection can be small: its error is measured against the norm.
      EXPECT_LT(std::abs(analytic - numeric), 0.05 * norm)
          << "state " << state << ": " << analytic << " vs " << numeric;
      if (own) relative_error_sum += std::abs(analytic - numeric) / std::abs(numeric);
    }
  }
  const double mean_relative_error = relative_error_sum / 3;
  RecordProperty("mean_relative_error", std::to_string(mean_relative_error));
  std::printf("CVaR policy gradient vs finite differences: mean relative error %.2f %% over 3 states\n",
              100 * mean_relative_error);
  EXPECT_LT(mean_relative_error, 0.05);
}

TEST(ReplayBuffer, OverwritesTheOldestAndSamplesTheNewest) {
  ReplayBuffer buffer(3, {2, 1});
  for (int i = 0; i < 5; ++i) {
    const std::vector<float> a{float(i), float(10 * i)}, b{float(-i)};
    buffer.Add({a, b});
  }
  EXPECT_EQ(buffer.size(), 3u);
  sdk::Rng rng(1);
  const std::vector<torch::Tensor> all = buffer.Sample(200, rng);
  EXPECT_EQ(all[0].sizes(), (std::vector<std::int64_t>{200, 2}));
  EXPECT_GE(all[0].select(1, 0).min().item<float>(), 2.0f);  // rows 0 and 1 were overwritten
  EXPECT_TRUE(torch::equal(all[1].squeeze(1), -all[0].select(1, 0)));
  const std::vector<torch::Tensor> newest = buffer.Sample(50, rng, 1);
  EXPECT_TRUE((newest[0].select(1, 0) == 4.0f).all().item<bool>());
  const std::vector<float> wrong{1.0f};
  EXPECT_THROW(buffer.Add({wrong, wrong}), std::invalid_argument);
}

TEST(TargetNetworks, SoftUpdateSnapshotAndRestore) {
  torch::manual_seed(5);
  Mlp source(MlpOptions{.inputs = 3, .hidden = {4}, .outputs = 2}),
      target(MlpOptions{.inputs = 3, .hidden = {4}, .outputs = 2});
  const std::vector<torch::Tensor> before = Snapshot(*target);
  SoftUpdate(*target, *source, 0.25);
  EXPECT_TRUE(torch::allclose(target->parameters()[0], 0.75 * before[0] + 0.25 * source->parameters()[0]));
  SoftUpdate(*target, *source, 1.0);
  EXPECT_TRUE(torch::equal(target->parameters()[1], source->parameters()[1]));
  Restore(*target, before);
  EXPECT_TRUE(torch::equal(target->parameters()[0], before[0]));
}

TEST(PacBayes, PenaltyAndKl) {
  const std::vector<torch::Tensor> theta{torch::tensor({1.0, 2.0}, torch::kDouble),
                                         torch::tensor({{2.0}}, torch::kDouble)};
  EXPECT_DOUBLE_EQ(SquaredNorm(theta).item<double>(), 9.0);
  EXPECT_DOUBLE_EQ(PacPenalty(theta, 0.001, 1.0).item<double>(), 0.001 * 9.0 / 2.0);
  EXPECT_DOUBLE_EQ(KlPosteriorPrior(theta, 1.0, 1.0), 4.5);  // σ_Q = σ_P: ||θ||² / (2 σ_P²)
  EXPECT_NEAR(KlPosteriorPrior(theta, 0.5, 2.0), 0.5 * (3 * (0.25 - 1 - std::log(0.25)) + 9.0 / 2.0), 1e-12);
}

TEST(WindowFeatures, ConstantAndPeriodicWindows) {
  const std::vector<float> flat(1000, 0.3f);
  std::vector<float> expected(kWindowFeatureCount, 0.0f);
  expected[0] = 0.3f;
  EXPECT_EQ(WindowFeatures(flat, 10.0, 156.25), expected);
  // A sine with a period of 2 UI: anti-correlated at 1 UI, correlated at 2 UI, median 0.
  std::vector<float> sine;
  for (int t = 0; t < 10000; ++t)
    sine.push_back(static_cast<float>(0.2 * std::sin(2 * std::numbers::pi * t * 10.0 / 312.5)));
  const std::vector<float> f = WindowFeatures(sine, 10.0, 156.25);
  ASSERT_EQ(f.size(), kWindowFeatureCount);
  EXPECT_NEAR(f[0], 0.0, 1e-3);
  EXPECT_NEAR(f[1], 0.2 / std::sqrt(2.0), 1e-3);
  EXPECT_NEAR(f[2], -1.0, 0.02);
  EXPECT_NEAR(f[3], 1.0, 0.02);
  EXPECT_NEAR(f[16], 0.0, 0.02);  // the standardized median (p = 0.5 is the 6th of 11 levels)
  EXPECT_LT(f[11], -1.3);         // p = 0.05 of a sine: -sqrt(2) cos(0.05 π)
  EXPECT_TRUE(std::is_sorted(f.begin() + 11, f.end()));
}

TEST(Observe, LatentStateFirstWindowFeaturesOtherwise) {
  const std::vector<float> state{1, 2, 3, 4}, window(500, 0.1f);
  learning_test::SyntheticProblem problem(ProblemKind::kLatentState, 2);
  sdk::Rng rng(1);
  learning_test::SyntheticWindow w = problem.Draw(rng);
  learning_test::SyntheticObjective objective(problem, w, 1);
  sdk::Task task{.window_v = window,
                 .input_v = {},
                 .dt_ps = 10.0,
                 .ui_ps = 156.25,
                 .state = state,
                 .objective = objective,
                 .rng = rng};
  EXPECT_EQ(Observe(task, StateView::kFull).values, state);
  EXPECT_EQ(Observe(task, StateView::kMean).values, (std::vector<float>{1, 2}));
  EXPECT_EQ(Observe(task, StateView::kFull).source, StateSource::kLatent);
  task.state = {};
  const Observation features = Observe(task, StateView::kMean);
  EXPECT_EQ(features.source, StateSource::kWindowFeatures);
  EXPECT_EQ(features.values.size(), kWindowFeatureCount / 2);
  const std::vector<float> odd{1, 2, 3};
  task.state = odd;
  EXPECT_THROW(Observe(task, StateView::kMean), std::invalid_argument);
}

TEST(Calibrate, StandardizesStatesAndRewards) {
  const SyntheticProblem problem(ProblemKind::kLatentState, 4);
  SyntheticTrainingSet training(problem, 9);
  const Calibration c = Calibrate(training, 400, StateView::kFull, 0.0, false);
  EXPECT_EQ(c.dim, 4u);
  EXPECT_EQ(c.source, StateSource::kLatent);
  EXPECT_EQ(c.state.size(), 22u);
  ASSERT_EQ(c.episodes.size(), 400u);
  double mean = 0.0, squares = 0.0, state0 = 0.0;
  for (const CalibrationEpisode& e : c.episodes) {
    mean += e.reward / 400;
    state0 += e.state[0] / 400;
  }
  for (const CalibrationEpisode& e : c.episodes) squares += (e.reward - mean) * (e.reward - mean) / 400;
  EXPECT_NEAR(mean, 0.0, 1e-9);
  EXPECT_NEAR(squares, 1.0, 1e-9);
  EXPECT_NEAR(state0, 0.0, 1e-5);
  const RewardMap clipped{.mean = 0.0, .scale = 2.0, .clip = true};
  EXPECT_EQ(clipped(10.0), 1.0);
  EXPECT_EQ(clipped(-1.0), -0.5);
  EXPECT_EQ((RewardMap{.variance_penalty = 0.5}.Penalized(1.0, 2.0)), -1.0);
  EXPECT_EQ((RewardMap{.variance_penalty = 0.5}.Penalized(1.0, std::nan(""))), 1.0);
}

// A learner whose answer is a constant it moves each epoch along a scripted path.
class ScriptedLearner final : public Learner {
 public:
  explicit ScriptedLearner(std::vector<double> path) : path_(std::move(path)) {}
  std::vector<std::pair<std::string, double>> Epoch(int epoch) override {
    level_ = path_[static_cast<std::size_t>(epoch - 1)];
    return {{"level", level_}};
  }
  std::vector<double> Answer(std::span<const float>) override { return std::vector<double>(2, level_); }
  void SaveBest() override { best_ = level_; }
  void RestoreBest() override { level_ = best_; }
  double level() const { return level_; }

 private:
  std::vector<double> path_;
  double level_ = 0.5;
  double best_ = 0.5;
};

// The improvement of (l, l) over the centre (0.5, 0.5) on kFixedOptimum (best (0.25, 0.75)) is
// 1000 (0.125 - (l - 0.25)² - (l - 0.75)²) / 2: -2.5 at 0.45, -10 at 0.4, 0 at 0.5, -0.1 at 0.49.
const std::vector<double> kScriptedPath{0.45, 0.4, 0.5, 0.45, 0.49, 0.45, 0.5, 0.5, 0.5, 0.5};

struct ScriptedRun {
  LoopSummary summary;
  double kept_level = 0.0;
  RecordingProgress progress;
};

ScriptedRun RunScripted(int min_epochs, int epochs, std::vector<double> path = kScriptedPath) {
  const SyntheticProblem problem(ProblemKind::kFixedOptimum, 2);
  SyntheticTrainingSet training(problem, 3);
  const Calibration calibration = Calibrate(training, 50, StateView::kFull, 0.0, false);
  ScriptedLearner learner(std::move(path));
  LoopSettings settings;
  settings.epochs = epochs;
  settings.patience = 3;
  settings.min_epochs = min_epochs;
  settings.validation_tasks = 8;
  Validator validator(training, 8, training.rng());
  ScriptedRun run;
  run.summary = RunEpochs(training, run.progress, settings, validator, StateView::kFull, calibration, learner, "test");
  run.kept_level = learner.level();
  return run;
}

// Without a minimum every epoch is a candidate: epoch 3's 0.5 is the best, three more epochs
// without a better one end the loop at epoch 6, and epoch 3's answer comes back.
TEST(RunEpochs, ValidatesRecordsStopsEarlyAndRestoresTheBest) {
  const ScriptedRun run = RunScripted(0, 10);
  const std::vector<double> cvar = run.progress.Curve(sdk::metrics::kValidationCvarImprovement);
  ASSERT_EQ(cvar.size(), static_cast<std::size_t>(run.summary.epochs_run) + 1);
  EXPECT_NEAR(cvar[0], 0.0, 1e-9);  // step 0: the untrained answer, the centre itself
  EXPECT_NEAR(cvar[1], -2.5, 1e-6);
  EXPECT_NEAR(cvar[2], -10.0, 1e-6);
  EXPECT_TRUE(run.summary.stopped_early);
  EXPECT_EQ(run.summary.best_epoch, 3);
  EXPECT_EQ(run.summary.epochs_run, 6);
  EXPECT_EQ(run.kept_level, 0.5);  // restored
  EXPECT_EQ(run.progress.Curve("level").size(), 6u);
  EXPECT_EQ(run.progress.Curve(sdk::metrics::kElapsedSeconds).size(), 6u);
}

// The best-epoch rule with a minimum: epochs before min_epochs are never kept, however they
// validate (epoch 3's 0.5 here); the first candidate is kept first, a later one replaces it when
// better, and patience counts the candidates after the kept one.
TEST(RunEpochs, KeepsTheBestEpochFromTheMinimumOn) {
  const ScriptedRun run = RunScripted(4, 10, {0.45, 0.4, 0.5, 0.45, 0.49, 0.45, 0.45, 0.45, 0.45, 0.45});
  EXPECT_EQ(run.summary.best_epoch, 5);  // 0.49 (-0.1) beats epoch 4's 0.45 (-2.5)
  EXPECT_EQ(run.kept_level, 0.49);
  EXPECT_TRUE(run.summary.stopped_early);
  EXPECT_EQ(run.summary.epochs_run, 8);  // 6, 7 and 8 (-2.5 each) do not beat it
}

// A minimum beyond the last epoch keeps the last epoch's policy (and never stops early).
TEST(RunEpochs, AMinimumBeyondTheEpochsKeepsTheLastEpoch) {
  const ScriptedRun run = RunScripted(50, 5);
  EXPECT_EQ(run.summary.best_epoch, 5);
  EXPECT_EQ(run.kept_level, 0.49);
  EXPECT_FALSE(run.summary.stopped_early);
  EXPECT_EQ(run.summary.epochs_run, 5);
}

// The validation scores the training set's validation windows, never a sampled training window:
// all of them by default (0), at most `tasks` otherwise; a set without any is refused.
TEST(Validator, ScoresOnlyTheTrainingSetsValidationWindows) {
  const SyntheticProblem problem(ProblemKind::kFixedOptimum, 2);
  SyntheticTrainingSet training(problem, 3);
  const Calibration calibration = Calibrate(training, 50, StateView::kFull, 0.0, false);
  EXPECT_EQ(Validator(training, 0, training.rng()).size(), SyntheticTrainingSet::kValidationWindows);
  EXPECT_EQ(Validator(training, 1000, training.rng()).size(), SyntheticTrainingSet::kValidationWindows);
  Validator validator(training, 8, training.rng());
  EXPECT_EQ(validator.size(), 8u);
  const std::size_t sampled = training.tasks_sampled();
  const auto centre = [](std::span<const float>) { return std::vector<double>(2, 0.5); };
  const Validator::Result first = validator.Run(training, StateView::kFull, calibration, centre, 0.1);
  const Validator::Result again = validator.Run(training, StateView::kFull, calibration, centre, 0.1);
  EXPECT_EQ(training.tasks_sampled(), sampled);
  EXPECT_NEAR(first.mean_improvement, 0.0, 1e-9);  // the centre against itself, window by window
  EXPECT_EQ(first.mean_improvement, again.mean_improvement);

  class WithoutValidation final : public sdk::TrainingSet {
   public:
    std::size_t units() const override { return 1; }
    std::size_t windows() const override { return 1; }
    sdk::Rng& rng() override { return rng_; }
    sdk::Task& SampleTask(sdk::Rng&) override { throw std::logic_error("not sampled"); }
    std::size_t validation_windows() const override { return 0; }
    sdk::Task& ValidationTask(std::size_t, sdk::Rng&) override { throw std::logic_error("none"); }

   private:
    sdk::Rng rng_{1};
  } empty;
  EXPECT_THROW(Validator(empty, 0, empty.rng()), std::runtime_error);
}

// Two bins over [0, 1]: empirical {0, 0, 1} -> (2.5, 1.5) / 4, predicted {1, 1, 1} -> (0.5, 3.5) / 4.
TEST(HistogramKl, IsTheKlOfTheSmoothedHistograms) {
  const std::vector<double> empirical{0.0, 0.0, 1.0}, predicted{1.0, 1.0, 1.0};
  const double p0 = 2.5 / 4, p1 = 1.5 / 4, q0 = 0.5 / 4, q1 = 3.5 / 4;
  EXPECT_NEAR(HistogramKl(empirical, predicted, 2), p0 * std::log(p0 / q0) + p1 * std::log(p1 / q1), 1e-12);
  EXPECT_NEAR(HistogramKl(empirical, empirical, 2), 0.0, 1e-12);
  EXPECT_EQ(HistogramKl(std::vector<double>{2.0}, std::vector<double>{2.0, 2.0}), 0.0);  // one value: no spread
  EXPECT_TRUE(std::isnan(HistogramKl({}, predicted)));
  // A predicted distribution far from the rewards diverges more than one close to them.
  EXPECT_GT(HistogramKl(empirical, std::vector<double>{5.0, 6.0}),
            HistogramKl(empirical, std::vector<double>{0.0, 1.0}));
}

}  // namespace
}  // namespace eqbench::rl
