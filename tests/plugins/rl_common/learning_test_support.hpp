// What the learning plugins' tests share: a synthetic learning problem whose best action is known
// for every task, a training set of its tasks, and fitting and asking a plugin from the build tree.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "eqbench/plugin_host/plugin_host.hpp"
#include "eqbench/sdk/objective.hpp"
#include "eqbench/sdk/optimizer.hpp"
#include "eqbench/sdk/options.hpp"
#include "eqbench/sdk/rng.hpp"
#include "eqbench/sdk/task.hpp"

namespace eqbench::learning_test {

// The plugins of the build tree (build/plugins).
const plugin_host::PluginHost& Host();

// One synthetic window: a fake latent state, a raw window, and the best parameters for it.
struct SyntheticWindow {
  std::vector<float> state;   // 22 values ([mean, spread]), empty in kWindowOnly problems
  std::vector<float> window;  // 2,000 samples
  std::vector<double> best;   // argmax of the objective, in [0.15, 0.85]^d
  double rank = 0.0;          // kRiskBandit: the window's hidden rank u in [0, 1] (not in its state)
};

// kRiskBandit's two arms. On a window of hidden rank u ~ U(0, 1) an arm returns its quantile
// function at u (in units of the problem's scale), so the return distribution of an arm over the
// windows is known exactly: the τ-quantile of arm A is BanditReturn(A, τ).
//   safe  (a = 0.25): 0.9 + 0.2 u, uniform on [0.9, 1.1]: mean 1.0, CVaR_0.1 0.91, no tail;
//   risky (a = 0.75): -5 + 20 u below u = 0.1 (a heavy lower tail on [-5, -3]), else
//                     2.2 + 0.8 (u - 0.1) / 0.9 (on [2.2, 3.0]): mean 1.94, CVaR_0.1 -4.
enum class BanditArm { kSafe, kRisky };
inline constexpr double kSafeAction = 0.25;
inline constexpr double kRiskyAction = 0.75;
double BanditReturn(BanditArm arm, double u);
double BanditMean(BanditArm arm);
double BanditCvar(BanditArm arm, double alpha);  // lower-tail CVaR: the mean of the returns below the α-quantile

enum class ProblemKind {
  // best_k = 0.5 + 0.35 tanh(w_k · state) with a fixed random w: a state-dependent optimum the
  // policy must learn from the state; value = scale (1 - ||a - best||² / d).
  kLatentState,
  // best_k = 0.25 for even k, 0.75 for odd k, the state all zeros: a constant answer to find,
  // away from the centre; value = scale (1 - ||a - best||² / d).
  kFixedOptimum,
  // No state (the harness without a latent model): the window is a sine whose amplitude A sets
  // best_k = 0.15 + 0.7 (A - 0.05) / 0.4 for every k; learnable from the window features.
  kWindowOnly,
  // d = 1, no state information: value = scale (1 - (a - 0.8)²) with an uncertainty u = scale a
  // (so a mean-variance reward v - λ u² with λ = 1 / scale is best at a = 0.4, the value at 0.8).
  kUncertainOptimum,
  // A risk bandit: d = 1, the state is all zeros for every window, and each window has a hidden
  // rank u (SyntheticWindow::rank). Value = scale [K((a - 0.25) / 0.25) safe(u) + K((a - 0.75) / 0.25)
  // risky(u)] with K(x) = max(0, 1 - x²) (BanditReturn): around a = 0.25 the safe arm, around
  // a = 0.75 the risky one, 0 at a = 0.5 between them. The mean is maximized at a = 0.75 (1.94
  // against 1.0), the CVaR at 10 % at a = 0.25 (0.91 against -4, and every CVaR right of 0.5 is
  // below 0).
  kRiskBandit,
};

class SyntheticProblem {
 public:
  SyntheticProblem(ProblemKind kind, std::size_t dim, double scale = 1000.0);
  ProblemKind kind() const { return kind_; }
  std::size_t dim() const { return dim_; }
  SyntheticWindow Draw(sdk::Rng& rng) const;
  double Value(const SyntheticWindow& window, std::span<const double> params) const;
  double scale() const { return scale_; }

 private:
  ProblemKind kind_;
  std::size_t dim_;
  double scale_;
  std::vector<double> weights_;  // kLatentState: dim x 22
};

// The objective of one synthetic window (no uncertainty), with a budget.
class SyntheticObjective final : public sdk::Objective {
 public:
  SyntheticObjective(const SyntheticProblem& problem, const SyntheticWindow& window, std::size_t budget);
  bool has_uncertainty() const override;  // kUncertainOptimum only

 protected:
  void EvaluateBatch(std::span<const double> points, std::span<double> values, std::span<double> uncertainty) override;

 private:
  const SyntheticProblem& problem_;
  const SyntheticWindow& window_;
};

// Tasks of fresh synthetic windows, drawn with the given rng; the fit stream starts from `seed`.
class SyntheticTrainingSet final : public sdk::TrainingSet {
 public:
  SyntheticTrainingSet(const SyntheticProblem& problem, std::uint64_t seed, std::size_t budget = 64);
  std::size_t units() const override { return 6; }
  std::size_t windows() const override { return 0; }  // every task is a new draw of the problem
  sdk::Rng& rng() override { return rng_; }
  sdk::Task& SampleTask(sdk::Rng& rng) override;
  std::size_t validation_windows() const override { return kValidationWindows; }
  // A fixed draw of the problem per index, from a stream of its own.
  sdk::Task& ValidationTask(std::size_t index, sdk::Rng& rng) override;
  static constexpr std::size_t kValidationWindows = 32;
  std::size_t tasks_sampled() const { return sampled_; }

 private:
  const SyntheticProblem& problem_;
  std::size_t budget_;
  sdk::Rng rng_;
  SyntheticWindow window_;
  std::unique_ptr<SyntheticObjective> objective_;
  std::optional<sdk::Task> task_;
  std::size_t sampled_ = 0;
};

// Training-curve points as the harness would store them.
class RecordingProgress final : public sdk::Progress {
 public:
  struct Point {
    std::string metric;
    std::int64_t step;
    double value;
  };
  void Report(double, std::string_view) override {}
  void Record(std::string_view metric, std::int64_t step, double value) override {
    points.push_back({std::string(metric), step, value});
  }
  std::vector<double> Curve(std::string_view metric) const;  // values of `metric` in step order
  std::vector<Point> points;
};

// A plugin from the build tree fitted on a problem, then asked about test windows.
struct FittedRun {
  std::string fit_error;                     // empty when Fit succeeded
  std::vector<sdk::OptimizeResult> answers;  // one per test window
  std::vector<double> values;                // objective value of each answer (NaN for a failed one)
  double mean_value = 0.0;
  RecordingProgress progress;
};

// Fits `plugin` with `options` on `problem` (fit seed `fit_seed`), then answers `test_windows`
// fresh windows drawn with seed 777 (each task has a budget of `budget` evaluations).
FittedRun FitAndAnswer(const std::string& plugin, const sdk::OptionValues& options, const SyntheticProblem& problem,
                       std::uint64_t fit_seed, std::size_t test_windows = 200, std::size_t budget = 1);
// Fits on `fit` (seed 1) and answers 3 windows of another problem `test`.
FittedRun FitAndAnswerOther(const std::string& plugin, const sdk::OptionValues& options, const SyntheticProblem& fit,
                            const SyntheticProblem& test);

// The mean value of uniform random parameters on the same test windows (seed 777), and of the best
// parameters (the maximum).
double RandomPolicyValue(const SyntheticProblem& problem, std::size_t test_windows = 200);
double BestValue(const SyntheticProblem& problem, std::size_t test_windows = 200);
// The mean value of one constant answer (all parameters `level`).
double ConstantValue(const SyntheticProblem& problem, double level, std::size_t test_windows = 200);

// The one-line message with which creating `plugin` with `options` fails ("" when it succeeds).
std::string CreationError(const std::string& plugin, const sdk::OptionValues& options);

// Answers one window of `problem` without a Fit.
sdk::OptimizeResult AnswerUnfitted(const std::string& plugin, const SyntheticProblem& problem);

// Fits on `problem` (seed 1), then answers one window for each of `states` (in place of the drawn state).
std::vector<std::vector<double>> FitAndAnswerStates(const std::string& plugin, const sdk::OptionValues& options,
                                                    const SyntheticProblem& problem,
                                                    const std::vector<std::vector<float>>& states);

// gtest expectations shared by the plugins' tests.
// Fitted with `options` for 2 epochs on a kLatentState problem, `plugin` answers two states that
// differ only in their spread half differently (every learning plugin sees the whole state by
// default), and alike with state = "mean" added to the options.
void ExpectSeesTheSpreadHalfUnlessStateMean(const std::string& plugin, sdk::OptionValues options = {});
// The fit succeeded, beats a random policy, and closes at least half of the gap between the best
// constant answer (all 0.5, where an untrained policy starts) and the optimum.
void ExpectClosesHalfTheGap(const FittedRun& run, const SyntheticProblem& problem);
// The same fit seed gives the same answers and the same loss curves (`metrics`); another seed other answers.
void ExpectSameSeedSamePolicy(const std::string& plugin, const sdk::OptionValues& options,
                              const SyntheticProblem& problem, const std::vector<std::string_view>& metrics);
// Every metric has one finite value per epoch (`epochs` of them), the validation two more (step 0).
void ExpectCurves(const FittedRun& run, const std::vector<std::string_view>& metrics, std::size_t epochs);

}  // namespace eqbench::learning_test
