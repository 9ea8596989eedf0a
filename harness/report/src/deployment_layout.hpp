// The deployment tables as grids (Markdown and LaTeX) and as JSON.
#pragma once

#include <vector>

#include <nlohmann/json.hpp>

#include "eqbench/report/deployment.hpp"
#include "layout.hpp"

namespace eqbench::report::internal {

// Table IX (one block of quartiles per method row), the classification per method row, and the
// paper's values as a labelled reference.
std::vector<Grid> DeploymentLayout(const DeploymentTable& table);

nlohmann::json DeploymentJson(const std::vector<DeploymentTable>& tables);

}  // namespace eqbench::report::internal
