// Test helper: the tiny experiment of eqbench report's and eqbench export's end-to-end tests (the
// random and grid plugins on the runner tests' tiny dataset).
#pragma once

#include <string>

#include <fmt/format.h>

#include "../runner/tiny_dataset.hpp"

namespace eqbench::report {

// Unit 1 trains, units 2 (held-out) and 1 (in-sample) are scored: 2 windows each, 2 seeds.
inline std::string TinyExperiment(const std::string& profiles = "") {
  return fmt::format(R"(name = "tiny"
master_seed = 3
repetitions = 2
equalizers = ["dfe4"]
budget = 16
baseline = "Random"

[dataset]
path = "{}"

[windows]
length = 10000
stride = 10000
count = 2
{}
[[split]]
label = "held-out"
train_units = [1]
test_units = [2]

[[split]]
label = "in-sample"
train_units = [1]
test_units = [1]

[[method]]
plugin = "random"
label = "Random"

[[method]]
plugin = "grid"
label = "Grid"
options = {{ levels = 2 }}

[reference]
source = "made up for the test"

[reference.values.Grid]
dfe4 = {{ mean = 12.5 }}
)",
                     runner::testing::TinyDataset().dir().string(), profiles);
}

}  // namespace eqbench::report
