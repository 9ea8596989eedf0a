// Test helper: the tiny experiment of eqbench report's and eqbench export's end-to-end tests (the
// random and grid plugins on the runner tests' tiny dataset).
#pragma once

#include <string>

#include "../experiment_file.hpp"
#include "../runner/tiny_dataset.hpp"

namespace eqbench::report {

// Unit 1 trains, units 2 (held-out) and 1 (in-sample) are scored: 2 windows each, 2 seeds.
inline eqbench::testing::ExperimentFile TinyExperiment(const std::string& name = "tiny") {
  return eqbench::testing::ExperimentFile(name)
      .Seed(3)
      .Repetitions(2)
      .Budget(16)
      .DatasetPath(runner::testing::TinyDataset().dir())
      .Windows(2)
      .Split("held-out", {1}, {2})
      .Split("in-sample", {1}, {1})
      .Table("[reference]\nsource = \"made up for the test\"\n[reference.values.Grid]\ndfe4 = { mean = 12.5 }")
      .Method("random", "Random")
      .Method("grid", "Grid", "levels = 2");
}

}  // namespace eqbench::report
