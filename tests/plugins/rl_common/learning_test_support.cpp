#include "learning_test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <numbers>

#include "eqbench/plugin_host/plugin_host.hpp"
#include "eqbench/sdk/metrics.hpp"

namespace eqbench::learning_test {

namespace {

constexpr std::size_t kStateSize = 22;
constexpr std::size_t kWindowSamples = 2000;
constexpr std::uint64_t kTestSeed = 777;
constexpr double kDtPs = 10.0;
constexpr double kUiPs = 156.25;

sdk::Task MakeTask(SyntheticWindow& window, sdk::Objective& objective, sdk::Rng& rng) {
  return sdk::Task{.window_v = window.window,
                   .input_v = {},
                   .dt_ps = kDtPs,
                   .ui_ps = kUiPs,
                   .state = window.state,
                   .objective = objective,
                   .rng = rng};
}

template <typename Answer>
double MeanOverTestWindows(const SyntheticProblem& problem, std::size_t count, Answer answer) {
  sdk::Rng rng(kTestSeed);
  double sum = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const SyntheticWindow window = problem.Draw(rng);
    sum += problem.Value(window, answer(window, rng));
  }
  return sum / static_cast<double>(count);
}

}  // namespace

const plugin_host::PluginHost& Host() {
  static const plugin_host::PluginHost host({EQBENCH_PLUGIN_DIR});
  return host;
}

double BanditReturn(BanditArm arm, double u) {
  if (arm == BanditArm::kSafe) return 0.9 + 0.2 * u;
  return u < 0.1 ? -5.0 + 20.0 * u : 2.2 + 0.8 * (u - 0.1) / 0.9;
}

double BanditMean(BanditArm arm) { return arm == BanditArm::kSafe ? 1.0 : 0.1 * -4.0 + 0.9 * 2.6; }

double BanditCvar(BanditArm arm, double alpha) {
  // The mean of the quantile function over [0, α]: both arms are piecewise linear in u.
  if (arm == BanditArm::kSafe) return 0.9 + 0.1 * alpha;
  if (alpha <= 0.1) return -5.0 + 10.0 * alpha;
  return (0.1 * -4.0 + (alpha - 0.1) * (2.2 + 0.4 * (alpha - 0.1) / 0.9)) / alpha;
}

SyntheticProblem::SyntheticProblem(ProblemKind kind, std::size_t dim, double scale)
    : kind_(kind),
      dim_(kind == ProblemKind::kUncertainOptimum || kind == ProblemKind::kRiskBandit ? 1 : dim),
      scale_(scale) {
  sdk::Rng rng(4242);
  weights_.assign(dim_ * kStateSize, 0.0);
  for (std::size_t k = 0; k < dim_; ++k)
    for (std::size_t j = 0; j < kStateSize / 2; ++j)  // the mean half only: a2c sees no more
      weights_[k * kStateSize + j] = rng.Normal() / std::sqrt(static_cast<double>(kStateSize / 2));
}

SyntheticWindow SyntheticProblem::Draw(sdk::Rng& rng) const {
  SyntheticWindow w;
  w.best.assign(dim_, 0.5);
  if (kind_ == ProblemKind::kWindowOnly) {
    const double amplitude = rng.Uniform(0.05, 0.45);
    const double phase = rng.Uniform(0.0, 2.0 * std::numbers::pi);
    for (std::size_t t = 0; t < kWindowSamples; ++t)
      w.window.push_back(
          static_cast<float>(amplitude * std::sin(2.0 * std::numbers::pi * t * kDtPs / (7.0 * kUiPs) + phase)));
    std::fill(w.best.begin(), w.best.end(), 0.15 + 0.7 * (amplitude - 0.05) / 0.4);
    return w;
  }
  w.window.assign(kWindowSamples, 0.0f);
  if (kind_ == ProblemKind::kFixedOptimum) {  // the state says nothing: the same for every window
    w.state.assign(kStateSize, 0.0f);
    for (std::size_t k = 0; k < dim_; ++k) w.best[k] = k % 2 == 0 ? 0.25 : 0.75;
    return w;
  }
  if (kind_ == ProblemKind::kUncertainOptimum) {
    w.state.assign(kStateSize, 0.0f);
    w.best[0] = 0.8;
    return w;
  }
  if (kind_ == ProblemKind::kRiskBandit) {  // the state says nothing: the same for every window
    w.state.assign(kStateSize, 0.0f);
    w.rank = rng.Uniform();
    w.best[0] =
        BanditReturn(BanditArm::kSafe, w.rank) > BanditReturn(BanditArm::kRisky, w.rank) ? kSafeAction : kRiskyAction;
    return w;
  }
  for (std::size_t j = 0; j < kStateSize; ++j)
    w.state.push_back(static_cast<float>(j < kStateSize / 2 ? rng.Normal() : 0.02 * std::abs(rng.Normal())));
  for (std::size_t k = 0; k < dim_; ++k) {
    double projection = 0.0;
    for (std::size_t j = 0; j < kStateSize; ++j) projection += weights_[k * kStateSize + j] * w.state[j];
    w.best[k] = 0.5 + 0.35 * std::tanh(projection);
  }
  return w;
}

double SyntheticProblem::Value(const SyntheticWindow& window, std::span<const double> params) const {
  if (params.size() != dim_) return std::numeric_limits<double>::quiet_NaN();
  if (kind_ == ProblemKind::kUncertainOptimum) return scale_ * (1.0 - (params[0] - 0.8) * (params[0] - 0.8));
  if (kind_ == ProblemKind::kRiskBandit) {
    const auto bump = [](double x) { return std::max(0.0, 1.0 - x * x); };
    return scale_ * (bump((params[0] - kSafeAction) / 0.25) * BanditReturn(BanditArm::kSafe, window.rank) +
                     bump((params[0] - kRiskyAction) / 0.25) * BanditReturn(BanditArm::kRisky, window.rank));
  }
  double squared = 0.0;
  for (std::size_t k = 0; k < dim_; ++k) squared += (params[k] - window.best[k]) * (params[k] - window.best[k]);
  return scale_ * (1.0 - squared / static_cast<double>(dim_));
}

SyntheticObjective::SyntheticObjective(const SyntheticProblem& problem, const SyntheticWindow& window,
                                       std::size_t budget)
    : sdk::Objective(problem.dim(), budget), problem_(problem), window_(window) {}

bool SyntheticObjective::has_uncertainty() const { return problem_.kind() == ProblemKind::kUncertainOptimum; }

void SyntheticObjective::EvaluateBatch(std::span<const double> points, std::span<double> values,
                                       std::span<double> uncertainty) {
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = problem_.Value(window_, points.subspan(i * dim(), dim()));
  for (std::size_t i = 0; i < uncertainty.size(); ++i) uncertainty[i] = problem_.scale() * points[i * dim()];
}

SyntheticTrainingSet::SyntheticTrainingSet(const SyntheticProblem& problem, std::uint64_t seed, std::size_t budget)
    : problem_(problem), budget_(budget), rng_(seed) {}

sdk::Task& SyntheticTrainingSet::SampleTask(sdk::Rng& rng) {
  task_.reset();
  window_ = problem_.Draw(rng);
  objective_ = std::make_unique<SyntheticObjective>(problem_, window_, budget_);
  task_.emplace(MakeTask(window_, *objective_, rng));
  ++sampled_;
  return *task_;
}

sdk::Task& SyntheticTrainingSet::ValidationTask(std::size_t index, sdk::Rng& rng) {
  task_.reset();
  sdk::Rng draw(0x5eed0000 + index);
  window_ = problem_.Draw(draw);
  objective_ = std::make_unique<SyntheticObjective>(problem_, window_, budget_);
  task_.emplace(MakeTask(window_, *objective_, rng));
  return *task_;
}

std::vector<double> RecordingProgress::Curve(std::string_view metric) const {
  std::vector<std::pair<std::int64_t, double>> steps;
  for (const Point& p : points)
    if (p.metric == metric) steps.emplace_back(p.step, p.value);
  std::sort(steps.begin(), steps.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<double> values;
  for (const auto& [step, value] : steps) values.push_back(value);
  return values;
}

namespace {

FittedRun FitOnOneAnswerOnOther(const std::string& plugin, const sdk::OptionValues& options,
                                const SyntheticProblem& fit, const SyntheticProblem& problem, std::uint64_t fit_seed,
                                std::size_t test_windows, std::size_t budget) {
  FittedRun run;
  plugin_host::HostedOptimizer optimizer = Host().Create(plugin, options);
  SyntheticTrainingSet training(fit, fit_seed);
  if (!optimizer.Fit(training, run.progress, &run.fit_error) && run.fit_error.empty()) run.fit_error = "Fit failed";
  if (!run.fit_error.empty()) return run;
  double sum = 0.0;
  sdk::Rng windows(kTestSeed);
  for (std::size_t i = 0; i < test_windows; ++i) {
    SyntheticWindow window = problem.Draw(windows);
    SyntheticObjective objective(problem, window, budget);
    sdk::Rng rng(i);
    sdk::Task task = MakeTask(window, objective, rng);
    run.answers.push_back(optimizer.Optimize(task));
    run.values.push_back(problem.Value(window, run.answers.back().params));
    sum += run.values.back();
  }
  run.mean_value = sum / static_cast<double>(test_windows);
  return run;
}

}  // namespace

FittedRun FitAndAnswer(const std::string& plugin, const sdk::OptionValues& options, const SyntheticProblem& problem,
                       std::uint64_t fit_seed, std::size_t test_windows, std::size_t budget) {
  return FitOnOneAnswerOnOther(plugin, options, problem, problem, fit_seed, test_windows, budget);
}

FittedRun FitAndAnswerOther(const std::string& plugin, const sdk::OptionValues& options, const SyntheticProblem& fit,
                            const SyntheticProblem& test) {
  return FitOnOneAnswerOnOther(plugin, options, fit, test, 1, 3, 1);
}

double RandomPolicyValue(const SyntheticProblem& problem, std::size_t test_windows) {
  return MeanOverTestWindows(problem, test_windows, [&](const SyntheticWindow&, sdk::Rng& rng) {
    std::vector<double> params(problem.dim());
    for (double& p : params) p = rng.Uniform();
    return params;
  });
}

double BestValue(const SyntheticProblem& problem, std::size_t test_windows) {
  return MeanOverTestWindows(problem, test_windows, [](const SyntheticWindow& w, sdk::Rng&) { return w.best; });
}

double ConstantValue(const SyntheticProblem& problem, double level, std::size_t test_windows) {
  return MeanOverTestWindows(problem, test_windows, [&](const SyntheticWindow&, sdk::Rng&) {
    return std::vector<double>(problem.dim(), level);
  });
}

std::string CreationError(const std::string& plugin, const sdk::OptionValues& options) {
  try {
    Host().Create(plugin, options);
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

std::vector<std::vector<double>> FitAndAnswerStates(const std::string& plugin, const sdk::OptionValues& options,
                                                    const SyntheticProblem& problem,
                                                    const std::vector<std::vector<float>>& states) {
  plugin_host::HostedOptimizer optimizer = Host().Create(plugin, options);
  SyntheticTrainingSet training(problem, 1);
  RecordingProgress progress;
  std::string error;
  EXPECT_TRUE(optimizer.Fit(training, progress, &error)) << error;
  std::vector<std::vector<double>> answers;
  sdk::Rng rng(kTestSeed);
  for (const std::vector<float>& state : states) {
    SyntheticWindow window = problem.Draw(rng);
    window.state = state;
    SyntheticObjective objective(problem, window, 1);
    sdk::Task task = MakeTask(window, objective, rng);
    answers.push_back(optimizer.Optimize(task).params);
  }
  return answers;
}

void ExpectSeesTheSpreadHalfUnlessStateMean(const std::string& plugin, sdk::OptionValues options) {
  const SyntheticProblem problem(ProblemKind::kLatentState, 4);
  // The problem's spread half is 0.02 |N(0, 1)|: 0.02 is typical, the other spread 0 or 0.06 (-1.3
  // and +3.7 standard deviations) in turn, so that the two states point in different directions
  // (a greedy argmax does not change with a state's scale).
  std::vector<float> state(kStateSize, 0.5f), other_spread = state;
  for (std::size_t j = kStateSize / 2; j < kStateSize; ++j) {
    state[j] = 0.02f;
    other_spread[j] = j % 2 == 0 ? 0.0f : 0.06f;
  }
  options["epochs"] = std::int64_t{2};
  const auto full = FitAndAnswerStates(plugin, options, problem, {state, other_spread});
  EXPECT_NE(full[0], full[1]) << plugin << " ignores the spread half by default";
  options["state"] = std::string("mean");
  const auto mean = FitAndAnswerStates(plugin, options, problem, {state, other_spread});
  EXPECT_EQ(mean[0], mean[1]) << plugin << " sees the spread half with state = mean";
}

void ExpectClosesHalfTheGap(const FittedRun& run, const SyntheticProblem& problem) {
  ASSERT_EQ(run.fit_error, "");
  const double best = BestValue(problem), constant = ConstantValue(problem, 0.5);
  EXPECT_GT(run.mean_value, RandomPolicyValue(problem));
  EXPECT_LT(best - run.mean_value, 0.5 * (best - constant))
      << "mean " << run.mean_value << ", constant " << constant << ", best " << best;
}

void ExpectSameSeedSamePolicy(const std::string& plugin, const sdk::OptionValues& options,
                              const SyntheticProblem& problem, const std::vector<std::string_view>& metrics) {
  const FittedRun first = FitAndAnswer(plugin, options, problem, 5, 20);
  const FittedRun second = FitAndAnswer(plugin, options, problem, 5, 20);
  const FittedRun other = FitAndAnswer(plugin, options, problem, 6, 20);
  ASSERT_EQ(first.fit_error, "");
  ASSERT_EQ(first.answers.size(), second.answers.size());
  for (std::size_t i = 0; i < first.answers.size(); ++i) EXPECT_EQ(first.answers[i].params, second.answers[i].params);
  bool differs = false;
  for (std::size_t i = 0; i < first.answers.size(); ++i)
    differs = differs || first.answers[i].params != other.answers[i].params;
  EXPECT_TRUE(differs) << "another fit seed gave the same answers";
  for (const std::string_view metric : metrics)
    EXPECT_EQ(first.progress.Curve(metric), second.progress.Curve(metric)) << metric;
}

void ExpectCurves(const FittedRun& run, const std::vector<std::string_view>& metrics, std::size_t epochs) {
  ASSERT_EQ(run.fit_error, "");
  for (const std::string_view metric : metrics) {
    const std::vector<double> curve = run.progress.Curve(metric);
    EXPECT_EQ(curve.size(), epochs) << metric;
    for (double v : curve) EXPECT_TRUE(std::isfinite(v)) << metric;
  }
  for (const std::string_view metric :
       {sdk::metrics::kValidationMeanImprovement, sdk::metrics::kValidationCvarImprovement})
    EXPECT_EQ(run.progress.Curve(metric).size(), epochs + 1) << metric;
  const std::vector<double> elapsed = run.progress.Curve(sdk::metrics::kElapsedSeconds);
  EXPECT_EQ(elapsed.size(), epochs);
  EXPECT_TRUE(std::is_sorted(elapsed.begin(), elapsed.end()));
}

sdk::OptimizeResult AnswerUnfitted(const std::string& plugin, const SyntheticProblem& problem) {
  plugin_host::HostedOptimizer optimizer = Host().Create(plugin, {});
  sdk::Rng rng(1);
  SyntheticWindow window = problem.Draw(rng);
  SyntheticObjective objective(problem, window, 1);
  sdk::Task task = MakeTask(window, objective, rng);
  return optimizer.Optimize(task);
}

}  // namespace eqbench::learning_test
