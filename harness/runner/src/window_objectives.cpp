#include "eqbench/runner/window_objectives.hpp"

#include <fmt/format.h>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/random.hpp"

namespace eqbench::runner {

namespace {

LatentObjectiveOptions ObjectiveOptions(const TrialLatent& latent) {
  LatentObjectiveOptions options;
  const std::optional<latent::Reward> reward = latent::RewardFromName(latent.reward);
  const std::optional<latent::Distance> distance = latent::DistanceFromName(latent.distance);
  if (!reward) throw InputError("trial spec", fmt::format("latent.reward: unknown reward '{}'", latent.reward));
  if (!distance) throw InputError("trial spec", fmt::format("latent.distance: unknown distance '{}'", latent.distance));
  options.reward = *reward;
  options.distance = *distance;
  options.mc_samples = latent.mc_samples;
  options.lambda_unc = latent.lambda_unc;
  return options;
}

}  // namespace

eye::EyeOptions EyeOptionsOf(const Dataset& dataset) {
  eye::EyeOptions options;
  options.dt_ps = dataset.manifest().dt_ps;
  options.ui_ps = dataset.manifest().ui_ps;
  return options;
}

WindowObjectives::WindowObjectives(const TrialSpec& spec, const Dataset& dataset)
    : equalizer_(spec.equalizer),
      eye_options_(EyeOptionsOf(dataset)),
      budget_(spec.budget),
      seed_(spec.seed),
      latent_objective_(spec.objective == "latent") {
  if (!spec.latent) return;
  latent::ModelExpectations expected;
  expected.input_length = spec.windows.length;
  expected.dataset_checksum = dataset.manifest().Checksum();
  latent_.emplace(latent::LatentModel::Load(spec.latent->model, expected), ObjectiveOptions(*spec.latent));
}

WindowObjectives::WindowObjectives(std::string equalizer, const eye::EyeOptions& eye_options, std::size_t budget)
    : equalizer_(std::move(equalizer)),
      eye_options_(eye_options),
      budget_(budget),
      seed_(0),
      latent_objective_(false) {}

std::uint64_t WindowObjectives::MaskSeed(int unit, std::size_t offset) const {
  // The masks' stream: apart from the plugin's stream of the same window (StreamSeed of the trial).
  return eqbench::StreamSeed(StreamSeed(seed_, unit, offset), 0, "latent-mc-dropout");
}

WindowObjectives::Window WindowObjectives::Make(std::span<const float> window_v, int unit, std::size_t offset) const {
  Window w;
  const std::uint64_t masks = MaskSeed(unit, offset);
  if (latent_objective_) {
    auto objective = std::make_unique<LatentObjective>(window_v, equalizer_, eye_options_, *latent_, masks, budget_);
    w.state = objective->raw_state().values;
    w.objective = std::move(objective);
    return w;
  }
  auto objective = std::make_unique<EyeObjective>(window_v, equalizer_, eye_options_, budget_);
  w.eye = objective.get();
  w.objective = std::move(objective);
  if (latent_) w.state = ComputeLatentState(*latent_, window_v, masks).values;
  return w;
}

}  // namespace eqbench::runner
