#include "eqbench/runner/training_set.hpp"

#include <fmt/format.h>

#include <utility>

#include "eqbench/datasets/input_error.hpp"

namespace eqbench::runner {

WindowTrainingSet::WindowTrainingSet(const Dataset& dataset, std::vector<int> units, std::size_t length,
                                     const TrialSegments& segments, const WindowObjectives& objectives,
                                     std::uint64_t fit_seed)
    : dataset_(dataset), units_(std::move(units)), length_(length), objectives_(objectives), fit_rng_(fit_seed) {
  if (units_.empty()) throw InputError("training set", "no training units");
  const auto place = [&](int unit, RecordSegments::Range range, std::size_t count, std::string_view what,
                         std::vector<Position>& into) {
    const std::vector<std::size_t> offsets = EvenlySpacedOffsets(range, length_, count);
    if (offsets.size() < count)
      throw InputError("training set", fmt::format("unit {}: the {} segment (samples {}..{}) holds {} distinct windows "
                                                   "of {} samples, fewer than the {} asked for",
                                                   unit, what, range.begin, range.end, offsets.size(), length_, count));
    for (std::size_t offset : offsets) into.push_back({unit, offset});
  };
  for (int unit : units_) {
    const std::size_t samples = dataset_.d_o(unit).size();
    place(unit, segments.record.Training(samples), segments.train_windows_per_unit, "training", training_);
    place(unit, segments.record.Validation(samples), segments.validation_windows_per_unit, "validation", validation_);
  }
}

sdk::Task& WindowTrainingSet::SampleTask(sdk::Rng& rng) {
  const std::size_t index = rng.UniformInt(training_.size());
  drawn_.insert(index);
  return TaskAt(training_[index], rng);
}

sdk::Task& WindowTrainingSet::ValidationTask(std::size_t index, sdk::Rng& rng) {
  // In range by the SDK's contract; clamped so that a plugin's bug cannot read outside the set.
  return TaskAt(validation_[std::min(index, validation_.size() - 1)], rng);
}

std::size_t WindowTrainingSet::objective_evaluations() const {
  return earlier_evaluations_ + (window_.objective ? window_.objective->evaluations() : 0);
}

sdk::Task& WindowTrainingSet::TaskAt(Position position, sdk::Rng& rng) {
  last_unit_ = position.unit;
  last_offset_ = position.offset;
  const std::span<const float> window = dataset_.d_o(position.unit).subspan(position.offset, length_);
  const std::span<const float> input = dataset_.InputWindow(position.unit, position.offset, length_);
  task_.reset();  // the old task refers to the old objective
  if (window_.objective) earlier_evaluations_ += window_.objective->evaluations();
  window_ = objectives_.Make(window, position.unit, position.offset);
  model_ = std::make_unique<WindowEqualizerModel>(window, objectives_.equalizer(), objectives_.eye_options());
  task_.emplace(sdk::Task{.window_v = window,
                          .input_v = input,
                          .dt_ps = objectives_.eye_options().dt_ps,
                          .ui_ps = objectives_.eye_options().ui_ps,
                          .state = window_.state,
                          .objective = *window_.objective,
                          .rng = rng,
                          .equalizer = model_.get()});
  return *task_;
}

}  // namespace eqbench::runner
