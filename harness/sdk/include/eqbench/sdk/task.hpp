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
  std::span<const float> window_v;  // the raw (unequalized) received window d_o, volts
  std::span<const float> input_v;   // the transmitted window d_i at the same samples, volts (model-based methods)
  double dt_ps = 0.0;               // sample spacing
  double ui_ps = 0.0;               // unit interval (not a multiple of dt_ps in general)
  std::span<const float> state;     // for learning methods: the window's latent mean then spread; may be empty
  Objective& objective;             // the score to maximize over [0,1]^d, with its budget
  Rng& rng;                         // this task's random stream: the only source of randomness
  EqualizerModel* equalizer = nullptr;  // the equalizer as a model of this window (model-based methods); the
                                        // harness always sets it, a plugin test may leave it null
};

// The training units of a trial, for methods that learn before they optimize (implemented by the
// harness; search methods never see one).
class TrainingSet {
 public:
  virtual ~TrainingSet() = default;

  // How many training units the tasks are drawn from.
  virtual std::size_t units() const = 0;

  // The trial's fit stream: the only source of randomness in Fit (network initialization, replay
  // sampling, exploration). Seeded from the trial's seed, so a Fit is reproducible.
  virtual Rng& rng() = 0;

  // A training task: a window of a training unit chosen with `rng`, its state, and an objective on
  // it; the task's rng is `rng`. The task belongs to the set and stays valid until the next
  // SampleTask call. Must not throw (it runs inside the plugin's code).
  virtual Task& SampleTask(Rng& rng) = 0;
};

}  // namespace eqbench::sdk
