// The training units of a trial as the SDK's TrainingSet: tasks on windows drawn at random from
// the training units, each with its own eye objective.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "eqbench/datasets/dataset.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/runner/eye_objective.hpp"
#include "eqbench/runner/window_model.hpp"
#include "eqbench/runner/window_objectives.hpp"
#include "eqbench/sdk/task.hpp"

namespace eqbench::runner {

class WindowTrainingSet final : public sdk::TrainingSet {
 public:
  // Windows of `windows.length` samples starting on the `windows.stride` grid of each unit of
  // `units` (1-based, at least one, each long enough); every task's objective and state come from
  // `objectives` (the trial's: the same evaluator and budget as the test windows); the fit stream
  // rng() starts from `fit_seed`. `dataset` and `objectives` must outlive the set. Throws
  // InputError for an unknown unit or one shorter than a window.
  WindowTrainingSet(const Dataset& dataset, std::vector<int> units, const WindowSpec& windows,
                    const WindowObjectives& objectives, std::uint64_t fit_seed);

  std::size_t units() const override { return units_.size(); }
  sdk::Rng& rng() override { return fit_rng_; }
  // A unit uniformly, then an offset uniformly on its stride grid.
  sdk::Task& SampleTask(sdk::Rng& rng) override;

  // Where the last sampled task's window lies (for tests and logs).
  int last_unit() const { return last_unit_; }
  std::size_t last_offset() const { return last_offset_; }

 private:
  const Dataset& dataset_;
  std::vector<int> units_;
  WindowSpec windows_;
  const WindowObjectives& objectives_;
  sdk::Rng fit_rng_;
  WindowObjectives::Window window_;  // the last task's objective and state
  std::unique_ptr<WindowEqualizerModel> model_;
  std::optional<sdk::Task> task_;  // rebuilt by each SampleTask: a Task holds references
  int last_unit_ = 0;
  std::size_t last_offset_ = 0;
};

}  // namespace eqbench::runner
