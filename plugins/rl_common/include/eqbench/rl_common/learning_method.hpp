// The frame every learning plugin's algorithm fills in: Fit sets the thread count, seeds LibTorch
// and the plugin's generator from the fit stream, calibrates (state and reward standardization),
// lets the algorithm build its networks, runs the epoch loop with validation and early stopping;
// Optimize answers a window with the learned policy and one objective evaluation of the answer.
#pragma once

#include <torch/torch.h>

#include <string>
#include <string_view>

#include "eqbench/rl_common/training.hpp"
#include "eqbench/sdk/optimizer.hpp"
#include "eqbench/sdk/task.hpp"

namespace eqbench::rl {

class LearningMethod : public Learner {
 public:
  void Fit(sdk::TrainingSet& training, sdk::Progress& progress);
  // Throws std::logic_error before Fit, std::invalid_argument for a task unlike the training tasks.
  sdk::OptimizeResult Optimize(sdk::Task& task);

 protected:
  // `answer` names the answer in Optimize's message ("policy mean", "greedy levels").
  // The state the networks see is loop.state.
  LearningMethod(std::string plugin, const LoopSettings& loop, double variance_penalty, std::string answer);

  // Builds the networks, optimizers and replay buffer once the calibration has fixed the state size
  // and the dimension (calibration_, generator_, training_ and rng_ are set).
  virtual void Build() = 0;

  // After the epoch loop (the best networks restored, training_ and rng_ still set): figures of the
  // fitted model a plugin records at step `last_epoch` (dr-ib-a2c: robustness, Table VIII).
  virtual void AfterFit(Validator& /*validator*/, sdk::Progress& /*progress*/, int /*last_epoch*/) {}

  // loss.item(), or std::runtime_error naming the plugin and `what` when it is not finite.
  double Checked(const torch::Tensor& loss, std::string_view what) const;

  void FitWithTorch(sdk::TrainingSet& training, sdk::Progress& progress);

  std::string plugin_;
  LoopSettings loop_;
  StateView view_;  // loop_.state
  double variance_penalty_;
  std::string answer_;

  sdk::TrainingSet* training_ = nullptr;  // during Fit
  sdk::Rng* rng_ = nullptr;               // the fit stream, during Fit
  at::Generator generator_;               // LibTorch draws (exploration noise, IQN levels)
  Calibration calibration_;
  LoopSummary summary_;
  bool fitted_ = false;
};

// The sdk::Optimizer of a plugin whose algorithm is the LearningMethod `Method`.
template <class Method>
class LearningPlugin : public sdk::Optimizer {
 public:
  static constexpr sdk::MethodKind kKind = sdk::MethodKind::kLearning;
  template <class Config>
  explicit LearningPlugin(const Config& config) : method_(config) {}
  void Fit(sdk::TrainingSet& training, sdk::Progress& progress) override { method_.Fit(training, progress); }
  sdk::OptimizeResult Optimize(sdk::Task& task) override { return method_.Optimize(task); }

 private:
  Method method_;
};

}  // namespace eqbench::rl
