// What the windows of a trial are optimized against and what a learning method sees of them:
// the eye objective or the latent objective of the trial's model, and each window's state
// [latent mean, latent spread] whenever the trial has a latent model (docs/latent.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "eqbench/datasets/dataset.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/runner/eye_objective.hpp"
#include "eqbench/runner/latent_objective.hpp"
#include "eqbench/runner/trial.hpp"
#include "eqbench/sdk/objective.hpp"

namespace eqbench::runner {

class WindowObjectives {
 public:
  // Loads the trial's latent model, checked against the windows' length and the dataset's
  // checksum. Throws InputError naming the model file for a model that does not fit.
  WindowObjectives(const TrialSpec& spec, const Dataset& dataset);
  // Eye objectives of `budget` evaluations and no state.
  WindowObjectives(std::string equalizer, const eye::EyeOptions& eye_options, std::size_t budget);

  struct Window {
    std::unique_ptr<sdk::Objective> objective;
    const EyeObjective* eye = nullptr;  // the objective when it is the true eye (its best-so-far trace)
    std::vector<float> state;           // 2l values; empty when the trial has no latent model
  };

  // The objective and state of the window of `unit` at `offset` (the dropout masks of its MC
  // passes derive from that position and the trial's seed). Throws what the objectives throw.
  Window Make(std::span<const float> window_v, int unit, std::size_t offset) const;

  // The seed of the MC-dropout masks of the window of `unit` at `offset`.
  std::uint64_t MaskSeed(int unit, std::size_t offset) const;
  // The trial's latent model, or nullptr when it has none.
  const LatentEvaluator* latent() const { return latent_ ? &*latent_ : nullptr; }

  const std::string& equalizer() const { return equalizer_; }
  const eye::EyeOptions& eye_options() const { return eye_options_; }

 private:
  std::string equalizer_;
  eye::EyeOptions eye_options_;
  std::size_t budget_;
  std::uint64_t seed_;
  bool latent_objective_;
  std::optional<LatentEvaluator> latent_;
};

// The eye options of a dataset's time base.
eye::EyeOptions EyeOptionsOf(const Dataset& dataset);

}  // namespace eqbench::runner
