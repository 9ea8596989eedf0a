// The training units of a trial as the SDK's TrainingSet: a fixed pool of training windows and a
// fixed set of validation windows per training unit, each in its own segment of the record
// (docs/experiments.md, "Segments"), each task with the trial's objective and state.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "eqbench/datasets/dataset.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/runner/eye_objective.hpp"
#include "eqbench/runner/trial.hpp"
#include "eqbench/runner/window_model.hpp"
#include "eqbench/runner/window_objectives.hpp"
#include "eqbench/sdk/task.hpp"

namespace eqbench::runner {

class WindowTrainingSet final : public sdk::TrainingSet {
 public:
  // Windows of `length` samples of each unit of `units` (1-based, at least one): the training pool
  // is `segments.train_windows_per_unit` windows spread evenly over each unit's training segment,
  // the validation set `segments.validation_windows_per_unit` windows spread evenly over its
  // validation segment. Every task's objective and state come from `objectives` (the trial's: the
  // same evaluator and budget as the scored windows); the fit stream rng() starts from `fit_seed`.
  // `dataset` and `objectives` must outlive the set. Throws InputError for an unknown unit or a
  // segment that holds fewer windows than asked for.
  WindowTrainingSet(const Dataset& dataset, std::vector<int> units, std::size_t length, const TrialSegments& segments,
                    const WindowObjectives& objectives, std::uint64_t fit_seed);

  std::size_t units() const override { return units_.size(); }
  std::size_t windows() const override { return training_.size(); }
  sdk::Rng& rng() override { return fit_rng_; }
  // One of the training pool's windows, uniformly.
  sdk::Task& SampleTask(sdk::Rng& rng) override;
  std::size_t validation_windows() const override { return validation_.size(); }
  sdk::Task& ValidationTask(std::size_t index, sdk::Rng& rng) override;

  // How many distinct training windows SampleTask has handed out so far (the report's count).
  std::size_t distinct_windows_drawn() const { return drawn_.size(); }
  // Objective evaluations of every task handed out so far (training and validation): Fit's cost.
  std::size_t objective_evaluations() const;
  // Where the last task's window lies (for tests and logs).
  int last_unit() const { return last_unit_; }
  std::size_t last_offset() const { return last_offset_; }

 private:
  struct Position {
    int unit;
    std::size_t offset;
  };
  sdk::Task& TaskAt(Position position, sdk::Rng& rng);

  const Dataset& dataset_;
  std::vector<int> units_;
  std::size_t length_;
  const WindowObjectives& objectives_;
  std::vector<Position> training_;
  std::vector<Position> validation_;
  std::set<std::size_t> drawn_;  // indices into training_
  sdk::Rng fit_rng_;
  WindowObjectives::Window window_;      // the last task's objective and state
  std::size_t earlier_evaluations_ = 0;  // of the tasks before it
  std::unique_ptr<WindowEqualizerModel> model_;
  std::optional<sdk::Task> task_;  // rebuilt by each call: a Task holds references
  int last_unit_ = 0;
  std::size_t last_offset_ = 0;
};

}  // namespace eqbench::runner
