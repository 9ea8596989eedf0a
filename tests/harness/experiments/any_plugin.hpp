// Test helper: loader options for experiments that name plugins nobody built (hand-written stores,
// the shipped files' structure); the plugins' own schemas are checked by experiments_test.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "eqbench/experiments/experiment.hpp"

namespace eqbench::experiments::testing {

// Every plugin name is installed and takes any options; `objective_evaluators` as the build has them.
inline LoadOptions AnyPlugin(std::vector<std::string> objective_evaluators = {"eye", "latent"}) {
  LoadOptions options;
  options.find_plugin = [](std::string_view) -> std::optional<InstalledPlugin> {
    return InstalledPlugin{[](const nlohmann::json&) { return std::optional<OptionsProblem>(); }};
  };
  options.objective_evaluators = std::move(objective_evaluators);
  return options;
}

}  // namespace eqbench::experiments::testing
