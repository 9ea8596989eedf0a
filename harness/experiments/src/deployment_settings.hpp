// [evaluators.deployment]: the deployment scoring's keys (docs/experiments.md).
#pragma once

#include <toml++/toml.h>

#include "eqbench/experiments/experiment.hpp"
#include "toml_reader.hpp"

namespace eqbench::experiments::internal {

// Reads the table at `path`; every problem is an InputError at its key's line.
DeploymentSettings ReadDeploymentSettings(const TomlReader& reader, const toml::table& table, const KeyPath& path);

}  // namespace eqbench::experiments::internal
