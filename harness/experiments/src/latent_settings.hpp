// [evaluators.latent]: the latent proxy's models and reward settings (docs/experiments.md), and the
// names of the latent objectives.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "eqbench/experiments/experiment.hpp"
#include "toml_reader.hpp"

namespace eqbench::experiments::internal {

// The latent proxy's objectives: "latent" (the model of `model = FILE`) and "latent:<model name>".
inline constexpr std::string_view kLatent = "latent";
inline constexpr std::string_view kLatentPrefix = "latent:";

// A model name: letters, digits, '_' and '-', not empty.
bool IsModelName(std::string_view name);
// The objective "latent:<name>" of a model name, and the model name of such an objective ("" for
// another objective).
std::string LatentObjectiveOf(std::string_view model_name);
std::string_view ModelNameOf(std::string_view objective);

// Reads [evaluators.latent] of the [evaluators] table `evaluators` for `experiment`, whose
// objectives, windows, dataset and splits are read already; `file` is the experiment file (model
// paths are relative to its folder). Every problem is an InputError at its key's line, also a
// latent objective without a model (absent table: no models).
LatentSettings ReadLatentSettings(const TomlReader& reader, const toml::table& evaluators,
                                  const KeyPath& evaluators_path, const Experiment& experiment,
                                  const std::filesystem::path& file);

}  // namespace eqbench::experiments::internal
