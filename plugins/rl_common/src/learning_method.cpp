#include "eqbench/rl_common/learning_method.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "eqbench/rl_common/blocks.hpp"
#include "eqbench/sdk/text.hpp"

namespace eqbench::rl {

namespace {

// LibTorch's errors carry a backtrace of dozens of frames: the message alone is the one line.
template <typename Body>
auto WithoutBacktrace(Body&& body) {
  try {
    return body();
  } catch (const c10::Error& e) {
    throw std::runtime_error(std::string("LibTorch: ") + e.what_without_backtrace());
  }
}

}  // namespace

LearningMethod::LearningMethod(std::string plugin, const LoopSettings& loop, double variance_penalty,
                               std::string answer)
    : plugin_(std::move(plugin)),
      loop_(loop),
      view_(loop.state),
      variance_penalty_(variance_penalty),
      answer_(std::move(answer)) {}

void LearningMethod::Fit(sdk::TrainingSet& training, sdk::Progress& progress) {
  WithoutBacktrace([&] { FitWithTorch(training, progress); });
}

void LearningMethod::FitWithTorch(sdk::TrainingSet& training, sdk::Progress& progress) {
  UseThreads(loop_.threads);
  training_ = &training;
  rng_ = &training.rng();
  generator_ = SeedTorch(*rng_);
  Validator validator(training, static_cast<std::size_t>(loop_.validation_tasks),
                      *rng_);  // refuses a set without validation windows
  calibration_ = Calibrate(training, static_cast<std::size_t>(loop_.calibration_episodes), view_, variance_penalty_,
                           loop_.reward_clip);
  Build();
  summary_ = RunEpochs(training, progress, loop_, validator, view_, calibration_, *this, plugin_);
  AfterFit(validator, progress, summary_.epochs_run);
  progress.Report(1.0, plugin_ + ": " + summary_.Text());
  training_ = nullptr;
  rng_ = nullptr;
  fitted_ = true;
}

sdk::OptimizeResult LearningMethod::Optimize(sdk::Task& task) {
  if (!fitted_)
    throw std::logic_error(plugin_ +
                           " answers with what it learned in Fit, and Fit has not run: give the method "
                           "training units (train_units in the experiment's split)");
  UseThreads(loop_.threads);
  return WithoutBacktrace([&] {
    return AnswerResult(task, Answer(StandardizedObservation(task, view_, calibration_, plugin_)), calibration_.source,
                        answer_);
  });
}

double LearningMethod::Checked(const torch::Tensor& loss, std::string_view what) const {
  const double value = loss.item<double>();
  if (!std::isfinite(value))
    throw std::runtime_error(plugin_ + " diverged: the " + std::string(what) + " is " + sdk::NumberText(value) +
                             " (lower the learning rates)");
  return value;
}

}  // namespace eqbench::rl
