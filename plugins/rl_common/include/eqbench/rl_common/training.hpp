// What every learning plugin shares that needs no LibTorch: the state it observes for a task (the
// harness's latent state, or a documented summary of the raw window when there is none), the
// affine maps fixed at the start of a Fit (state and reward standardization), the calibration
// episodes with uniform random actions, the fixed validation tasks, the epoch loop with early
// stopping and training curves, and the options every learning plugin declares.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "eqbench/sdk/fields.hpp"
#include "eqbench/sdk/optimizer.hpp"
#include "eqbench/sdk/options.hpp"
#include "eqbench/sdk/rng.hpp"
#include "eqbench/sdk/task.hpp"

namespace eqbench::rl {

// ---------------------------------------------------------------------------------------------
// The observed state.

// How many numbers WindowFeatures returns: 2l with l = 11, the size of the latent state.
inline constexpr std::size_t kWindowFeatureCount = 22;

// A cheap deterministic summary of a raw window (volts), the state a learning plugin observes when
// the harness gives none (Task::state empty: no latent model in the experiment). Arranged like the
// latent state, a "level" half then a "spread" half:
//   [0]       mean of the window (V)
//   [1]       standard deviation s (V)
//   [2..10]   autocorrelation of the window at lags of k = 1..9 unit intervals (lag rounded to
//             whole samples): the inter-symbol interference that the DFE taps cancel
//   [11..21]  standardized amplitude quantiles (q_p - mean) / s at p = 0.05, 0.14, ..., 0.95
//             (11 levels): the shape of the amplitude distribution (how open the eye is)
// A constant window (s = 0) gives [mean, 0, 0, ..., 0]. O(n) apart from the quantiles' selection.
std::vector<float> WindowFeatures(std::span<const float> window_v, double dt_ps, double ui_ps);

// Which part of the state a plugin feeds its networks.
enum class StateView {
  kFull,  // all of it: [latent mean, latent spread] (or all 22 window features)
  kMean,  // the first half: the latent mean alone (the "level" half of the window features)
};

enum class StateSource { kLatent, kWindowFeatures };
std::string_view StateSourceName(StateSource source);  // "latent state" | "window features"

struct Observation {
  std::vector<float> values;
  StateSource source = StateSource::kLatent;
};

// task.state when the harness provides one, else WindowFeatures(task.window_v, ...); then the
// part `view` selects. Throws std::invalid_argument for a state of odd size with view kMean, or an
// empty state with an empty window.
Observation Observe(const sdk::Task& task, StateView view);

// A per-coordinate affine map fixed at the start of a Fit: x -> (x - mean) / scale, with scale
// the standard deviation over the calibration rows (1 where it is below 1e-8: a constant input).
class Standardizer {
 public:
  Standardizer() = default;
  static Standardizer FromRows(const std::vector<std::vector<float>>& rows);
  std::size_t size() const { return mean_.size(); }
  void Apply(std::span<float> x) const;
  const std::vector<float>& mean() const { return mean_; }
  const std::vector<float>& scale() const { return scale_; }

 private:
  std::vector<float> mean_;
  std::vector<float> scale_;
};

// The reward a plugin learns from: the objective's value v, minus variance_penalty x u^2 when the
// objective reports an uncertainty u (a mean-variance reward; no penalty where u is NaN), mapped
// by the affine standardization (v - mean) / scale fixed at the start of the Fit, and clipped to
// [-1, 1] when `clip` (the bounded rewards the paper's CVaR gradient theorem assumes). The
// standardization changes neither the ranking of actions nor that of any risk measure used here
// (all are translation-equivariant and positively homogeneous, except mean-variance, whose lambda
// is then read in standardized units), and keeps the learning rates meaningful whatever the
// objective's unit (mV·ps for the true eye, a latent distance for the proxy).
struct RewardMap {
  double variance_penalty = 0.0;
  double mean = 0.0;
  double scale = 1.0;
  bool clip = false;

  double Penalized(double value, double uncertainty) const;  // v - variance_penalty u^2
  double operator()(double penalized) const;                 // standardized, clipped
};

// Evaluates `count` = values.size() points of `task.objective` as one batch and writes their
// penalized values (RewardMap::Penalized). Returns how many points were evaluated (the budget).
std::size_t EvaluatePenalized(sdk::Objective& objective, std::span<const double> points_row_major,
                              std::span<double> values, double variance_penalty);

// ---------------------------------------------------------------------------------------------
// Calibration: the first episodes of every Fit, with actions drawn uniformly from [0,1]^d.

struct CalibrationEpisode {
  std::vector<float> state;    // standardized
  std::vector<double> action;  // uniform in [0,1]^d
  double reward = 0.0;         // mapped by the calibration's RewardMap
};

struct Calibration {
  std::size_t dim = 0;  // the objective's dimension (the same for every training task)
  StateSource source = StateSource::kLatent;
  Standardizer state;
  RewardMap reward;
  std::vector<CalibrationEpisode> episodes;  // those with a finite value
};

// `episodes` training tasks with one uniform random action each: fixes the state standardizer,
// the reward map (mean and standard deviation of the penalized values) and the dimension, and
// returns the episodes for the replay buffer. Throws std::runtime_error when the tasks disagree on
// the dimension or the state source, or when no value is finite.
Calibration Calibrate(sdk::TrainingSet& training, std::size_t episodes, StateView view, double variance_penalty,
                      bool clip_rewards);

// The observation of a task checked against the Fit's calibration (same source and size) and
// standardized. Throws std::invalid_argument naming the mismatch.
std::vector<float> StandardizedObservation(const sdk::Task& task, StateView view, const Calibration& calibration,
                                           std::string_view plugin);

// KL(P_empirical || P_predicted) of two samples of returns on `bins` equal bins over the range of
// both (Table IV's "KL divergence between predicted and empirical return distributions"): each
// histogram gets half a count per bin added (so an empty bin stays finite) before normalizing.
// `predicted` pools the critic's quantiles (equally weighted) at the states and actions whose
// observed rewards are `empirical`. NaN when either sample is empty; 0 when every value is equal.
double HistogramKl(std::span<const double> empirical, std::span<const double> predicted, int bins = 20);

// ---------------------------------------------------------------------------------------------
// Validation and the epoch loop.

// The fixed tasks on which the deterministic answer is scored after every epoch (early stopping
// and the kept policy): the training set's validation windows, which lie in segments of the
// training units' records apart from every training window and every scored window. All of them
// when `tasks` is 0 or at least their number, else `tasks` of them evenly spaced (indices
// floor((k + 1/2) n / tasks), k < tasks, of the n windows). The improvement of a task is
// value(answer) - value(centre of the box), in the objective's unit (all parameters 0.5 is no
// equalization for DFE taps); the centre's value is computed once per task.
class Validator {
 public:
  // `rng` (the fit stream) seeds the tasks' streams. Throws std::runtime_error when the training
  // set has no validation window.
  Validator(const sdk::TrainingSet& training, std::size_t tasks, sdk::Rng& rng);
  std::size_t size() const { return indices_.size(); }

  struct Result {
    double mean_improvement = 0.0;
    double cvar_improvement = 0.0;  // lower-tail CVaR at `alpha`, the tables' fractional-tail convention
  };
  using Answer = std::function<std::vector<double>(std::span<const float> standardized_state)>;
  Result Run(sdk::TrainingSet& training, StateView view, const Calibration& calibration, const Answer& answer,
             double alpha);

 private:
  std::vector<std::size_t> indices_;  // of the training set's validation windows
  std::uint64_t seed_;                // task k's stream is Rng(seed_ + k)
  std::vector<double> centre_values_;
};

// What a learning plugin does in the loop.
class Learner {
 public:
  virtual ~Learner() = default;
  // One epoch (episodes, then updates); returns the epoch's curve points (metric name, value).
  virtual std::vector<std::pair<std::string, double>> Epoch(int epoch) = 0;
  // The deterministic answer for a standardized state (the policy's mean, the greedy choice).
  virtual std::vector<double> Answer(std::span<const float> standardized_state) = 0;
  // Keep the current networks as the best so far / put the best back at the end.
  virtual void SaveBest() = 0;
  virtual void RestoreBest() = 0;
};

// The validation statistic early stopping watches.
enum class EarlyStopping {
  kCvar,  // the lower-tail CVaR at validation_alpha of the improvements (the paper's DR-IB-A2C)
  kMean,  // their mean (for methods and variants that maximize the mean)
};

// The options every learning plugin declares (a plugin picks the defaults; docs/learning_plugins.md
// says why each default is what it is).
struct LoopSettings {
  StateView state = StateView::kFull;  // every plugin observes the whole state unless told otherwise
  int epochs = 300;                    // at most
  EarlyStopping early_stopping = EarlyStopping::kCvar;
  int patience = 20;        // stop after this many epochs without a better validation statistic
  int min_epochs = 20;      // the first epoch whose policy may be kept (so the earliest stop is min_epochs + patience)
  double min_delta = 1e-3;  // an improvement counts when above min_delta x the reward scale
  int episodes_per_epoch = 64;  // K of Algorithm 1
  int updates_per_epoch = 16;   // minibatch updates after the episodes
  int batch = 64;
  int replay_capacity = 50'000;
  int calibration_episodes = 2048;  // random episodes: the standardization and the critics' warm-up data
  int validation_tasks = 0;         // 0: every validation window of the training set
  double validation_alpha = 0.1;
  bool reward_clip = false;
  double gamma = 0.98;
  int threads = 1;
};

// The loop's options (every learning plugin's), each default the member's value in the plugin's
// defaults. `papers`: the origin of the values the paper gives DR-IB-A2C (the state, epochs, early
// stopping on the validation CVaR at alpha 0.1, patience, batch, gamma): kPaper for DR-IB-A2C,
// kOurs for a plugin that borrows them (the paper gives the baselines no such values).
sdk::FieldTable<LoopSettings> LoopFields(sdk::OptionOrigin papers);

struct LoopSummary {
  int epochs_run = 0;
  int best_epoch = 0;
  double best_statistic = 0.0;
  EarlyStopping statistic = EarlyStopping::kCvar;
  bool stopped_early = false;
  double seconds = 0.0;
  std::string Text() const;  // "12 epochs (early stop), best validation CVaR improvement 3.2 at epoch 4, 1.5 s"
};

// Runs up to settings.epochs epochs of `learner`. It validates the untrained answer (step 0) and
// the answer after each epoch, records the epoch's points plus validation_mean_improvement,
// validation_cvar_improvement and elapsed_s with progress.Record (step = epoch). The best-epoch
// rule: the candidates are the epochs from m = min(max(min_epochs, 1), epochs) on; epoch m is kept
// first, and a later epoch replaces the kept one when its validation statistic is above the kept
// one's by more than min_delta x the reward scale; the loop stops after `patience` candidates in a
// row without such an improvement, and the kept epoch's networks are restored at the end.
LoopSummary RunEpochs(sdk::TrainingSet& training, sdk::Progress& progress, const LoopSettings& settings,
                      Validator& validator, StateView view, const Calibration& calibration, Learner& learner,
                      std::string_view plugin);

// The answer's one objective evaluation (value and uncertainty, for the message) and the
// OptimizeResult of a learning plugin: kConverged with "policy answer for the latent state;
// objective 1234.5 (uncertainty 0.01)".
sdk::OptimizeResult AnswerResult(sdk::Task& task, std::vector<double> params, StateSource source,
                                 std::string_view what);

}  // namespace eqbench::rl
