#include "eqbench/runner/trial.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <exception>
#include <optional>
#include <utility>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/runner/deployment.hpp"
#include "eqbench/runner/eye_objective.hpp"
#include "eqbench/runner/observed_window.hpp"
#include "eqbench/runner/training_set.hpp"
#include "eqbench/runner/window_model.hpp"
#include "eqbench/runner/window_objectives.hpp"
#include "eqbench/sdk/text.hpp"

namespace eqbench::runner {

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// SplitMix64's finalizer: a bijection that spreads every input bit over the output.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Fit progress goes to the worker's log (its stderr), at most once a second; training-curve
// points are kept for the store.
class LogProgress final : public sdk::Progress {
 public:
  void Report(double fraction, std::string_view message) override {
    const auto now = Clock::now();
    if (now - last_ < std::chrono::seconds(1)) return;
    last_ = now;
    fmt::print(stderr, "fit {:.0f}%: {}\n", 100.0 * fraction, sdk::OneLine(message));
  }

  void Record(std::string_view metric, std::int64_t step, double value) override {
    curve_.push_back({.step = step, .metric = std::string(metric), .value = value});
  }

  // The recorded curve, or a one-line reason naming the first invalid point.
  std::vector<store::CurvePoint>& curve() { return curve_; }
  std::string CurveProblem() const {
    std::string problem;
    for (const store::CurvePoint& point : curve_) {
      if (!point.IsValid(&problem))
        return fmt::format("training curve point {} at step {}: {}", point.metric, point.step, problem);
    }
    return {};
  }

 private:
  Clock::time_point last_{};
  std::vector<store::CurvePoint> curve_;
};

// The fit stream's offset in StreamSeed: no window of a unit starts there.
constexpr std::uint64_t kFitStreamOffset = ~std::uint64_t{0};

TrialOutcome Failed(TrialOutcome outcome, std::string error, Clock::time_point start) {
  outcome.ok = false;
  outcome.error = sdk::OneLine(error);
  outcome.windows.clear();
  outcome.curve.clear();
  outcome.deployment.clear();
  outcome.total_time_s = SecondsSince(start);
  return outcome;
}

// The optimizer's answer for one window, or the reason there is none.
struct WindowAnswer {
  std::optional<sdk::OptimizeResult> result;
  std::string problem;
};

WindowAnswer Optimize(sdk::Optimizer& optimizer, sdk::Task& task) {
  try {
    sdk::OptimizeResult result = optimizer.Optimize(task);
    if (result.status == sdk::Status::kFailed)
      return {std::nullopt, "the optimizer failed: " + (result.message.empty() ? "no message" : result.message)};
    std::string problem = AnswerProblem(result.params, task.objective.dim());
    if (!problem.empty()) return {std::nullopt, std::move(problem)};
    return {std::move(result), {}};
  } catch (const std::exception& e) {
    return {std::nullopt, fmt::format("Optimize threw: {}", e.what())};
  } catch (...) {
    return {std::nullopt, "Optimize threw a non-standard exception"};
  }
}

}  // namespace

std::uint64_t StreamSeed(std::uint64_t trial_seed, int unit, std::uint64_t offset) {
  return Mix(Mix(trial_seed ^ Mix(static_cast<std::uint64_t>(unit))) ^ offset);
}

std::string AnswerProblem(const std::vector<double>& params, std::size_t dim) {
  if (params.size() != dim) return fmt::format("the answer has {} values, the equalizer takes {}", params.size(), dim);
  for (std::size_t i = 0; i < params.size(); ++i) {
    if (!(params[i] >= sdk::Objective::kLowerBound && params[i] <= sdk::Objective::kUpperBound))
      return fmt::format("answer value {} is {}, not in [0, 1]", i, sdk::NumberText(params[i]));
  }
  return {};
}

TrialOutcome RunTrial(const TrialSpec& spec, const Dataset& dataset, sdk::Optimizer& optimizer) {
  const Clock::time_point start = Clock::now();
  std::string invalid;
  if (!spec.IsValid(&invalid)) throw InputError("trial spec", invalid);
  const eye::EyeOptions eye_options = EyeOptionsOf(dataset);
  const WindowObjectives objectives(spec, dataset);
  TrialOutcome outcome;

  if (!spec.train_units.empty()) {
    WindowTrainingSet training(dataset, spec.train_units, spec.windows.length, spec.segments, objectives,
                               StreamSeed(spec.seed, 0, kFitStreamOffset));
    LogProgress progress;
    const Clock::time_point fit_start = Clock::now();
    try {
      optimizer.Fit(training, progress);
    } catch (const std::exception& e) {
      return Failed(std::move(outcome), fmt::format("Fit threw: {}", e.what()), start);
    } catch (...) {
      return Failed(std::move(outcome), "Fit threw a non-standard exception", start);
    }
    outcome.fit_time_s = SecondsSince(fit_start);
    outcome.training_windows = static_cast<std::int64_t>(training.distinct_windows_drawn());
    outcome.evaluations += static_cast<std::int64_t>(training.objective_evaluations());
    if (const std::string problem = progress.CurveProblem(); !problem.empty())
      return Failed(std::move(outcome), problem, start);
    outcome.curve = std::move(progress.curve());
  }

  eye::EyeAnalyzer truth(eye_options);
  std::optional<DeploymentScorer> deployment;
  if (spec.deployment) deployment.emplace(*spec.deployment, dataset, *objectives.latent(), spec.equalizer, eye_options);
  BestSoFarCurve best_so_far;
  for (int unit : spec.test_units) {
    const std::span<const float> record = dataset.d_o(unit);
    for (std::size_t offset : OffsetsIn(spec.windows, spec.segments.record.Scored(record.size()))) {
      const std::span<const float> window = record.subspan(offset, spec.windows.length);
      const std::span<const float> input = dataset.InputWindow(unit, offset, spec.windows.length);
      // The optimizer sees `observed` (the window, or a noisy copy); scoring below uses `window`.
      const ObservedWindow observed(window, spec.observation_noise, StreamSeed(spec.seed, unit, offset));
      const WindowObjectives::Window objective_and_state = objectives.Make(observed.view(), unit, offset);
      sdk::Objective& objective = *objective_and_state.objective;
      WindowEqualizerModel model(observed.view(), spec.equalizer, eye_options);
      sdk::Rng rng(StreamSeed(spec.seed, unit, offset));
      sdk::Task task{.window_v = observed.view(),
                     .input_v = input,
                     .dt_ps = eye_options.dt_ps,
                     .ui_ps = eye_options.ui_ps,
                     .state = objective_and_state.state,
                     .objective = objective,
                     .rng = rng,
                     .equalizer = &model};
      const Clock::time_point window_start = Clock::now();
      WindowAnswer answer = Optimize(optimizer, task);
      const double time_us = 1e6 * SecondsSince(window_start);
      outcome.evaluations += static_cast<std::int64_t>(objective.evaluations());
      if (!answer.result)
        return Failed(std::move(outcome), fmt::format("unit {} window at {}: {}", unit, offset, answer.problem), start);

      // Scored afresh on the raw window, whatever the optimizer maximized.
      equalizers::WindowEqualizer equalizer(window, spec.equalizer, eye_options);
      const eye::EyeResult raw = truth.Analyze(window);
      const eye::EyeResult equalized = truth.Analyze(equalizer.Apply(answer.result->params));
      outcome.windows.push_back(
          {.unit = unit,
           .offset = static_cast<std::int64_t>(offset),
           .raw_area_mv_ps = raw.window_area_mv_ps,
           .equalized_area_mv_ps = equalized.window_area_mv_ps,
           .improvement_percent = eye::ImprovementPercent(raw.window_area_mv_ps, equalized.window_area_mv_ps),
           .raw_mask_pass = raw.mask_pass,
           .equalized_mask_pass = equalized.mask_pass,
           .params = std::move(answer.result->params),
           .evaluations = static_cast<std::int64_t>(objective.evaluations()),
           .time_us = time_us});
      if (deployment) {
        try {
          outcome.deployment.push_back(
              deployment->Score(window, unit, static_cast<std::int64_t>(offset), outcome.windows.back().params,
                                objectives.MaskSeed(unit, offset), StreamSeed(spec.seed, unit, offset)));
        } catch (const std::exception& e) {
          return Failed(std::move(outcome),
                        fmt::format("unit {} window at {}: deployment scoring: {}", unit, offset, e.what()), start);
        }
      }
      // The trace is of true eye areas: a latent objective's values are not (scored afresh above).
      if (objective_and_state.eye != nullptr) {
        best_so_far.AddWindow(raw.window_area_mv_ps, objective_and_state.eye->best_so_far());
        outcome.windows.back().best_so_far = TraceSteps(objective_and_state.eye->best_so_far());
      }
    }
  }
  const std::vector<store::CurvePoint> trace = best_so_far.Points();
  outcome.curve.insert(outcome.curve.end(), trace.begin(), trace.end());
  outcome.ok = true;
  outcome.total_time_s = SecondsSince(start);
  return outcome;
}

}  // namespace eqbench::runner
