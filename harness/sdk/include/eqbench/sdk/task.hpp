// What an optimizer works on: one task (a raw window and its objective) and, for learning
// methods, the training set that tasks are drawn from.
#pragma once

#include <cstddef>
#include <span>

#include "eqbench/sdk/equalizer_model.hpp"
#include "eqbench/sdk/objective.hpp"
#include "eqbench/sdk/rng.hpp"

namespace eqbench::sdk {

// One evaluation window. The views stay valid for the whole Optimize call.
struct Task {
  std::span<const float> window_v;      // the raw (unequalized) received window d_o, volts
  std::span<const float> input_v;       // the transmitted window d_i at the same samples, volts (model-based methods)
  double dt_ps = 0.0;                   // sample spacing
  double ui_ps = 0.0;                   // unit interval (not a multiple of dt_ps in general)
  std::span<const float> state;         // for learning methods: the window's latent mean then spread; may be empty
  Objective& objective;                 // the score to maximize over [0,1]^d, with its budget
  Rng& rng;                             // this task's random stream: the only source of randomness
  EqualizerModel* equalizer = nullptr;  // the equalizer as a model of this window (model-based methods); the
                                        // harness always sets it, a plugin test may leave it null
};

// The training units of a trial, for methods that learn before they optimize (implemented by the
// harness; search methods never see one). Each training unit's record is cut into disjoint
// segments (docs/experiments.md, "Segments"): the training windows lie in one, the validation
// windows in another, and neither shares a sample with the windows the trial is scored on.
class TrainingSet {
 public:
  virtual ~TrainingSet() = default;

  // How many training units the tasks are drawn from.
  virtual std::size_t units() const = 0;

  // How many distinct training windows SampleTask draws from (over every training unit).
  virtual std::size_t windows() const = 0;

  // The trial's fit stream: the only source of randomness in Fit (network initialization, replay
  // sampling, exploration). Seeded from the trial's seed, so a Fit is reproducible.
  virtual Rng& rng() = 0;

  // A training task: one of the training windows chosen with `rng`, its state, and an objective on
  // it; the task's rng is `rng`. The task belongs to the set and stays valid until the next
  // SampleTask or ValidationTask call. Must not throw (it runs inside the plugin's code).
  virtual Task& SampleTask(Rng& rng) = 0;

  // How many validation windows the set holds (for early stopping and model selection): fixed
  // windows of the training units, disjoint from every training window and every scored window.
  virtual std::size_t validation_windows() const = 0;

  // Validation window `index` (0 <= index < validation_windows()) as a task whose rng is `rng`;
  // the same index always gives the same window. Valid until the next SampleTask or ValidationTask
  // call. Must not throw for an index in range.
  virtual Task& ValidationTask(std::size_t index, Rng& rng) = 0;
};

}  // namespace eqbench::sdk
