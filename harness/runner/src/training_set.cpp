#include "eqbench/runner/training_set.hpp"

#include <fmt/format.h>

#include <utility>

#include "eqbench/datasets/input_error.hpp"

namespace eqbench::runner {

WindowTrainingSet::WindowTrainingSet(const Dataset& dataset, std::vector<int> units, const WindowSpec& windows,
                                     const WindowObjectives& objectives, std::uint64_t fit_seed)
    : dataset_(dataset), units_(std::move(units)), windows_(windows), objectives_(objectives), fit_rng_(fit_seed) {
  if (units_.empty()) throw InputError("training set", "no training units");
  for (int unit : units_) {
    if (dataset_.d_o(unit).size() < windows_.length)
      throw InputError("training set", fmt::format("unit {} has {} samples, fewer than a window of {}", unit,
                                                   dataset_.d_o(unit).size(), windows_.length));
  }
}

sdk::Task& WindowTrainingSet::SampleTask(sdk::Rng& rng) {
  last_unit_ = units_[rng.UniformInt(units_.size())];
  const std::span<const float> record = dataset_.d_o(last_unit_);
  const std::size_t starts = (record.size() - windows_.length) / windows_.stride + 1;
  last_offset_ = windows_.stride * rng.UniformInt(starts);
  const std::span<const float> window = record.subspan(last_offset_, windows_.length);
  const std::span<const float> input = dataset_.d_i(last_unit_).subspan(last_offset_, windows_.length);
  task_.reset();  // the old task refers to the old objective
  window_ = objectives_.Make(window, last_unit_, last_offset_);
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
