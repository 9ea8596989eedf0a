// What a plugin author implements: an Optimizer that turns a task into parameters in [0,1]^d.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "eqbench/sdk/task.hpp"

namespace eqbench::sdk {

// How a method answers a window, so the host and the conformance suite know what to expect of it.
// An Optimizer class declares its kind as `static constexpr MethodKind kKind = ...;` (kSearch when
// it declares none).
enum class MethodKind {
  kSearch,    // searches each window through its objective (grid, PSO, Bayesian optimization, ...)
  kLearning,  // learns in Fit on the training units; Optimize answers from what it learned
  kModel,     // builds the answer from a model of the window (task.input_v, task.equalizer), no search
};

constexpr std::string_view MethodKindName(MethodKind kind) {
  switch (kind) {
    case MethodKind::kSearch: return "search";
    case MethodKind::kLearning: return "learning";
    case MethodKind::kModel: return "model";
  }
  return "?";
}

// Why Optimize stopped.
enum class Status {
  kConverged,      // the method's own stopping rule (tolerance, stall, a finished grid)
  kBudgetSpent,    // the objective's evaluation budget ran out
  kMaxIterations,  // the method's own iteration or evaluation cap
  kFailed,         // no usable answer; the message says why
};

constexpr std::string_view StatusName(Status status) {
  switch (status) {
    case Status::kConverged: return "converged";
    case Status::kBudgetSpent: return "budget_spent";
    case Status::kMaxIterations: return "max_iterations";
    case Status::kFailed: return "failed";
  }
  return "?";
}

struct OptimizeResult {
  std::vector<double> params;  // the answer: objective.dim() values in [0, 1]
  Status status = Status::kFailed;
  std::size_t evaluations = 0;  // objective evaluations used; the SDK sets it from the objective's counter
  std::string message;          // one line: what happened ("best of 400 random points")
};

// Progress of a long Fit, for the harness's logs. Must not throw.
class Progress {
 public:
  virtual ~Progress() = default;
  // `fraction` of the work done, in [0, 1], with a short note ("epoch 3/10, loss 0.12").
  virtual void Report(double fraction, std::string_view message) = 0;
  // One point of a training curve ("actor_loss" at epoch `step`); the harness stores every point
  // with the trial (a NaN is kept: a diverged loss is a result). `metric` must not be empty and
  // `step` must not be negative, or the trial fails naming the point.
  virtual void Record(std::string_view /*metric*/, std::int64_t /*step*/, double /*value*/) {}
};

// A plugin's optimizer. Its constructor takes the validated options (const Options&) and throws
// std::invalid_argument with a precise message for a combination the schema cannot express. Every
// method may throw: the SDK's adapter turns an exception into a failure with its message.
class Optimizer {
 public:
  virtual ~Optimizer() = default;

  // Learning methods train here, once per trial, before any Optimize. Search methods keep the no-op.
  virtual void Fit(TrainingSet& /*training*/, Progress& /*progress*/) {}

  // Parameters for one task, using only task.objective for scores and task.rng for randomness (the
  // same seed must give the same answer).
  virtual OptimizeResult Optimize(Task& task) = 0;
};

}  // namespace eqbench::sdk
