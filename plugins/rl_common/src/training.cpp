#include "eqbench/rl_common/training.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "eqbench/sdk/metrics.hpp"
#include "eqbench/sdk/text.hpp"

namespace eqbench::rl {

namespace {

constexpr std::size_t kAutocorrelationLags = 9;
constexpr std::size_t kQuantileLevels = 11;
constexpr double kConstantScale = 1e-8;  // a coordinate whose spread is below this is constant

// The fractional-tail lower CVaR of docs/statistics.md: the mean of exactly alpha n smallest values.
double LowerTailCvar(std::vector<double> x, double alpha) {
  if (x.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(x.begin(), x.end());
  const double tail = alpha * static_cast<double>(x.size());
  const std::size_t k = std::min(x.size(), static_cast<std::size_t>(std::ceil(tail - 1e-9)));
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < k; ++i) sum += x[i];
  sum += (tail - static_cast<double>(k - 1)) * x[k - 1];
  return sum / tail;
}

double Mean(const std::vector<double>& x) {
  double sum = 0.0;
  for (double v : x) sum += v;
  return x.empty() ? std::numeric_limits<double>::quiet_NaN() : sum / static_cast<double>(x.size());
}

}  // namespace

std::vector<float> WindowFeatures(std::span<const float> window_v, double dt_ps, double ui_ps) {
  std::vector<float> features(kWindowFeatureCount, 0.0f);
  const std::size_t n = window_v.size();
  if (n == 0) return features;
  double sum = 0.0;
  for (float v : window_v) sum += v;
  const double mean = sum / static_cast<double>(n);
  double squares = 0.0;
  for (float v : window_v) squares += (v - mean) * (v - mean);
  const double sd = std::sqrt(squares / static_cast<double>(n));
  features[0] = static_cast<float>(mean);
  features[1] = static_cast<float>(sd);
  if (!(sd > kConstantScale)) return features;

  for (std::size_t k = 1; k <= kAutocorrelationLags; ++k) {
    const auto lag = static_cast<std::size_t>(std::llround(static_cast<double>(k) * ui_ps / dt_ps));
    if (lag == 0 || lag >= n) continue;
    double product = 0.0;
    for (std::size_t t = 0; t + lag < n; ++t) product += (window_v[t] - mean) * (window_v[t + lag] - mean);
    features[1 + k] = static_cast<float>(product / (static_cast<double>(n - lag) * sd * sd));
  }

  std::vector<float> sorted(window_v.begin(), window_v.end());
  auto from = sorted.begin();
  for (std::size_t j = 0; j < kQuantileLevels; ++j) {
    const double p = 0.05 + 0.9 * static_cast<double>(j) / static_cast<double>(kQuantileLevels - 1);
    const auto nth = sorted.begin() + static_cast<std::ptrdiff_t>(std::llround(p * static_cast<double>(n - 1)));
    std::nth_element(from, nth, sorted.end());  // the levels ascend: each selection narrows the next
    from = nth;
    features[2 + kAutocorrelationLags + j] = static_cast<float>((*nth - mean) / sd);
  }
  return features;
}

std::string_view StateSourceName(StateSource source) {
  return source == StateSource::kLatent ? "latent state" : "window features";
}

Observation Observe(const sdk::Task& task, StateView view) {
  Observation observation;
  if (!task.state.empty()) {
    observation.values.assign(task.state.begin(), task.state.end());
    observation.source = StateSource::kLatent;
  } else {
    if (task.window_v.empty()) throw std::invalid_argument("the task has neither a state nor a window to observe");
    observation.values = WindowFeatures(task.window_v, task.dt_ps, task.ui_ps);
    observation.source = StateSource::kWindowFeatures;
  }
  if (view == StateView::kMean) {
    if (observation.values.size() % 2 != 0)
      throw std::invalid_argument("the state has " + std::to_string(observation.values.size()) +
                                  " values, not [mean, spread] halves of equal size");
    observation.values.resize(observation.values.size() / 2);
  }
  return observation;
}

Standardizer Standardizer::FromRows(const std::vector<std::vector<float>>& rows) {
  Standardizer standardizer;
  if (rows.empty()) return standardizer;
  const std::size_t width = rows.front().size();
  std::vector<double> sum(width, 0.0), squares(width, 0.0);
  for (const std::vector<float>& row : rows)
    for (std::size_t k = 0; k < width; ++k) sum[k] += row[k];
  const double n = static_cast<double>(rows.size());
  for (const std::vector<float>& row : rows)
    for (std::size_t k = 0; k < width; ++k) squares[k] += (row[k] - sum[k] / n) * (row[k] - sum[k] / n);
  for (std::size_t k = 0; k < width; ++k) {
    const double sd = std::sqrt(squares[k] / n);
    standardizer.mean_.push_back(static_cast<float>(sum[k] / n));
    standardizer.scale_.push_back(sd > kConstantScale ? static_cast<float>(sd) : 1.0f);
  }
  return standardizer;
}

void Standardizer::Apply(std::span<float> x) const {
  for (std::size_t k = 0; k < x.size() && k < mean_.size(); ++k) x[k] = (x[k] - mean_[k]) / scale_[k];
}

double RewardMap::Penalized(double value, double uncertainty) const {
  return std::isnan(uncertainty) ? value : value - variance_penalty * uncertainty * uncertainty;
}

double RewardMap::operator()(double penalized) const {
  const double standardized = (penalized - mean) / scale;
  return clip ? std::clamp(standardized, -1.0, 1.0) : standardized;
}

std::size_t EvaluatePenalized(sdk::Objective& objective, std::span<const double> points_row_major,
                              std::span<double> values, double variance_penalty) {
  std::vector<double> uncertainty(values.size());
  const std::size_t done = objective.Evaluate(points_row_major, values, uncertainty);
  const RewardMap penalty{.variance_penalty = variance_penalty};
  for (std::size_t i = 0; i < done; ++i) values[i] = penalty.Penalized(values[i], uncertainty[i]);
  return done;
}

Calibration Calibrate(sdk::TrainingSet& training, std::size_t episodes, StateView view, double variance_penalty,
                      bool clip_rewards) {
  Calibration calibration;
  std::vector<std::vector<float>> states;
  std::vector<std::vector<double>> actions;
  std::vector<double> values;
  sdk::Rng& rng = training.rng();
  std::size_t state_size = 0;
  for (std::size_t i = 0; i < episodes; ++i) {
    sdk::Task& task = training.SampleTask(rng);
    Observation observation = Observe(task, view);
    const std::size_t dim = task.objective.dim();
    if (i == 0) {
      calibration.dim = dim;
      calibration.source = observation.source;
      state_size = observation.values.size();
    } else if (dim != calibration.dim || observation.source != calibration.source ||
               observation.values.size() != state_size) {
      throw std::runtime_error("the training tasks differ: " + std::to_string(dim) + " parameters and a " +
                               std::to_string(observation.values.size()) + "-value " +
                               std::string(StateSourceName(observation.source)) + " after " +
                               std::to_string(calibration.dim) + " parameters and a " + std::to_string(state_size) +
                               "-value " + std::string(StateSourceName(calibration.source)));
    }
    std::vector<double> action(dim);
    for (double& a : action) a = rng.Uniform();
    double value = 0.0;
    if (EvaluatePenalized(task.objective, action, std::span(&value, 1), variance_penalty) == 0 || !std::isfinite(value))
      continue;
    states.push_back(std::move(observation.values));
    actions.push_back(std::move(action));
    values.push_back(value);
  }
  if (values.empty()) throw std::runtime_error("no calibration episode had a finite objective value");

  calibration.state = Standardizer::FromRows(states);
  const double mean = Mean(values);
  double squares = 0.0;
  for (double v : values) squares += (v - mean) * (v - mean);
  const double sd = std::sqrt(squares / static_cast<double>(values.size()));
  calibration.reward = RewardMap{.variance_penalty = variance_penalty,
                                 .mean = mean,
                                 .scale = sd > kConstantScale * std::max(1.0, std::abs(mean)) ? sd : 1.0,
                                 .clip = clip_rewards};
  for (std::size_t i = 0; i < values.size(); ++i) {
    calibration.state.Apply(states[i]);
    calibration.episodes.push_back({std::move(states[i]), std::move(actions[i]), calibration.reward(values[i])});
  }
  return calibration;
}

std::vector<float> StandardizedObservation(const sdk::Task& task, StateView view, const Calibration& calibration,
                                           std::string_view plugin) {
  if (task.objective.dim() != calibration.dim)
    throw std::invalid_argument(std::string(plugin) + " was fitted for " + std::to_string(calibration.dim) +
                                " parameters, the task has " + std::to_string(task.objective.dim()));
  Observation observation = Observe(task, view);
  if (observation.source != calibration.source || observation.values.size() != calibration.state.size())
    throw std::invalid_argument(std::string(plugin) + " was fitted on a " + std::to_string(calibration.state.size()) +
                                "-value " + std::string(StateSourceName(calibration.source)) + ", the task gives a " +
                                std::to_string(observation.values.size()) + "-value " +
                                std::string(StateSourceName(observation.source)));
  calibration.state.Apply(observation.values);
  return std::move(observation.values);
}

double HistogramKl(std::span<const double> empirical, std::span<const double> predicted, int bins) {
  if (empirical.empty() || predicted.empty() || bins < 1) return std::numeric_limits<double>::quiet_NaN();
  const auto [lo_e, hi_e] = std::minmax_element(empirical.begin(), empirical.end());
  const auto [lo_p, hi_p] = std::minmax_element(predicted.begin(), predicted.end());
  const double lo = std::min(*lo_e, *lo_p), hi = std::max(*hi_e, *hi_p);
  if (!(hi > lo)) return 0.0;
  const auto histogram = [&](std::span<const double> x) {
    std::vector<double> p(static_cast<std::size_t>(bins), 0.5);
    for (double v : x) {
      const auto bin = static_cast<std::size_t>(std::clamp((v - lo) / (hi - lo) * bins, 0.0, bins - 1.0));
      p[bin] += 1.0;
    }
    const double total = static_cast<double>(x.size()) + 0.5 * bins;
    for (double& v : p) v /= total;
    return p;
  };
  const std::vector<double> p = histogram(empirical), q = histogram(predicted);
  double kl = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) kl += p[i] * std::log(p[i] / q[i]);
  return kl;
}

Validator::Validator(const sdk::TrainingSet& training, std::size_t tasks, sdk::Rng& rng) : seed_(rng.engine()()) {
  const std::size_t windows = training.validation_windows();
  if (windows == 0)
    throw std::runtime_error("the training set has no validation windows (the epochs are validated on them)");
  const std::size_t count = tasks == 0 ? windows : std::min(tasks, windows);
  for (std::size_t k = 0; k < count; ++k) indices_.push_back((2 * k + 1) * windows / (2 * count));
}

Validator::Result Validator::Run(sdk::TrainingSet& training, StateView view, const Calibration& calibration,
                                 const Answer& answer, double alpha) {
  const bool first = centre_values_.empty();
  std::vector<double> improvements;
  for (std::size_t i = 0; i < indices_.size(); ++i) {
    sdk::Rng rng(seed_ + i);
    sdk::Task& task = training.ValidationTask(indices_[i], rng);
    const std::vector<float> state = StandardizedObservation(task, view, calibration, "the validation");
    std::vector<double> points = answer(state);
    if (first) points.insert(points.end(), calibration.dim, 0.5);
    std::vector<double> values(first ? 2 : 1, std::numeric_limits<double>::quiet_NaN());
    task.objective.Evaluate(points, values);
    if (first) centre_values_.push_back(values[1]);
    const double improvement = values[0] - centre_values_[i];
    if (std::isfinite(improvement)) improvements.push_back(improvement);
  }
  return {.mean_improvement = Mean(improvements), .cvar_improvement = LowerTailCvar(improvements, alpha)};
}

sdk::FieldTable<LoopSettings> LoopFields(sdk::OptionOrigin papers) {
  using L = LoopSettings;
  constexpr sdk::OptionOrigin kOurs = sdk::OptionOrigin::kOurs;
  return sdk::FieldTable<LoopSettings>()
      .Choice(
          &L::state, "state", {{StateView::kFull, "full"}, {StateView::kMean, "mean"}}, papers,
          "state fed to the networks: full [mean, spread] (latent state or the 22 window features) or the mean half")
      .Int(&L::epochs, "epochs", 1, 100'000, papers, "training epochs at most (early stopping may end sooner)")
      .Choice(&L::early_stopping, "early_stopping", {{EarlyStopping::kCvar, "cvar"}, {EarlyStopping::kMean, "mean"}},
              papers, "validation statistic early stopping watches: CVaR at validation_alpha or mean")
      .Int(&L::patience, "patience", 1, 100'000, papers,
           "stop after this many epochs without a better validation statistic")
      .Int(&L::min_epochs, "min_epochs", 0, 100'000, kOurs,
           "the first epoch whose policy may be kept (none earlier, however it validates); the earliest stop is "
           "min_epochs + patience")
      .Double(&L::min_delta, "min_delta", 0.0, {}, kOurs,
              "a validation statistic counts as better when above the best by this x the reward scale")
      .Int(&L::episodes_per_epoch, "episodes_per_epoch", 1, 1'000'000, kOurs,
           "episodes (training windows) per epoch: K of Algorithm 1")
      .Int(&L::updates_per_epoch, "updates_per_epoch", 1, 1'000'000, kOurs,
           "minibatch updates after each epoch's episodes")
      .Int(&L::batch, "batch", 1, 65'536, papers, "minibatch size")
      .Int(&L::replay_capacity, "replay_capacity", 1, 10'000'000, kOurs, "replay buffer size (oldest overwritten)")
      .Int(&L::calibration_episodes, "calibration_episodes", 2, 1'000'000, kOurs,
           "uniform random episodes that fix the state and reward standardization")
      .Int(&L::validation_tasks, "validation_tasks", 0, 100'000, kOurs,
           "validation windows the answer is scored on after each epoch: 0 every one of the training set's, else at "
           "most this many, evenly spaced")
      .Double(&L::validation_alpha, "validation_alpha", 0.001, 1.0, papers, "tail level of the validation CVaR")
      .Bool(&L::reward_clip, "reward_clip", kOurs,
            "clip standardized rewards to [-1, 1] (the paper's bounded-reward assumption)")
      .Double(&L::gamma, "gamma", 0.0, 1.0, papers, "discount factor of the Bellman targets")
      .Int(&L::threads, "threads", 1, 256, kOurs, "LibTorch intra-op threads (torch::set_num_threads, process-wide)");
}

std::string LoopSummary::Text() const {
  return std::to_string(epochs_run) + " epochs" + (stopped_early ? " (early stop)" : "") + ", best validation " +
         (statistic == EarlyStopping::kCvar ? "CVaR" : "mean") + " improvement " + sdk::NumberText(best_statistic) +
         " at epoch " + std::to_string(best_epoch) + ", " + sdk::NumberText(std::round(seconds * 10.0) / 10.0) + " s";
}

LoopSummary RunEpochs(sdk::TrainingSet& training, sdk::Progress& progress, const LoopSettings& settings,
                      Validator& validator, StateView view, const Calibration& calibration, Learner& learner,
                      std::string_view plugin) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  const auto answer = [&](std::span<const float> state) { return learner.Answer(state); };
  const auto record_validation = [&](int epoch, const Validator::Result& result) {
    progress.Record(sdk::metrics::kValidationMeanImprovement, epoch, result.mean_improvement);
    progress.Record(sdk::metrics::kValidationCvarImprovement, epoch, result.cvar_improvement);
  };

  LoopSummary summary;
  summary.statistic = settings.early_stopping;
  record_validation(0, validator.Run(training, view, calibration, answer, settings.validation_alpha));
  // Only epochs from `first_candidate` on can be kept (a min_epochs beyond the last epoch keeps the last).
  const int first_candidate = std::clamp(settings.min_epochs, 1, settings.epochs);
  double best = -std::numeric_limits<double>::infinity();
  int stalled = 0;
  for (int epoch = 1; epoch <= settings.epochs; ++epoch) {
    for (const auto& [metric, value] : learner.Epoch(epoch)) progress.Record(metric, epoch, value);
    const Validator::Result result = validator.Run(training, view, calibration, answer, settings.validation_alpha);
    record_validation(epoch, result);
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    progress.Record(sdk::metrics::kElapsedSeconds, epoch, elapsed);
    summary.epochs_run = epoch;
    const double statistic =
        settings.early_stopping == EarlyStopping::kCvar ? result.cvar_improvement : result.mean_improvement;
    if (epoch < first_candidate) {
      // the policy of an epoch before min_epochs is never kept, however it validates
    } else if (epoch == first_candidate || statistic > best + settings.min_delta * calibration.reward.scale) {
      best = std::isnan(statistic) ? -std::numeric_limits<double>::infinity() : statistic;
      summary.best_epoch = epoch;
      summary.best_statistic = statistic;
      stalled = 0;
      learner.SaveBest();
    } else if (++stalled >= settings.patience) {
      summary.stopped_early = true;
    }
    progress.Report(static_cast<double>(epoch) / settings.epochs,
                    std::string(plugin) + " epoch " + std::to_string(epoch) + "/" + std::to_string(settings.epochs) +
                        ", validation improvement mean " + sdk::NumberText(result.mean_improvement) + ", CVaR " +
                        sdk::NumberText(result.cvar_improvement));
    if (summary.stopped_early) break;
  }
  learner.RestoreBest();
  summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

sdk::OptimizeResult AnswerResult(sdk::Task& task, std::vector<double> params, StateSource source,
                                 std::string_view what) {
  std::string message = std::string(what) + " for the " + std::string(StateSourceName(source));
  double value = std::numeric_limits<double>::quiet_NaN();
  double uncertainty = std::numeric_limits<double>::quiet_NaN();
  if (task.objective.Evaluate(params, std::span(&value, 1), std::span(&uncertainty, 1)) == 1) {
    message += "; objective " + sdk::NumberText(value);
    if (!std::isnan(uncertainty)) message += " (uncertainty " + sdk::NumberText(uncertainty) + ")";
  }
  return {
      .params = std::move(params), .status = sdk::Status::kConverged, .evaluations = 0, .message = std::move(message)};
}

}  // namespace eqbench::rl
