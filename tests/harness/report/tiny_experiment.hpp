// Test helper: the tiny experiment of eqbench report's and eqbench export's end-to-end tests (the
// random and grid plugins on the runner tests' tiny dataset).
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <fmt/format.h>

#include "../cli_run.hpp"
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

// A suite's shared folder holding TinyExperiment() run through the CLI into `run/` (SetUpTestSuite
// calls RunTinyExperiment; TearDownTestSuite calls RemoveFolder), and the CLI to run in it.
class TinyRunTest : public ::testing::Test {
 protected:
  static void RunTinyExperiment(const std::string& folder_prefix) {
    dir_ = new std::filesystem::path(runner::testing::FreshTempDir(folder_prefix));
    TinyExperiment().Write(*dir_ / "tiny.toml");
    const eqbench::testing::CliResult run = Cli("run " + Path("tiny.toml") + " --out " + Path("run") + " --jobs 2");
    ASSERT_EQ(run.status, 0) << run.err;
  }
  static void RemoveFolder() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    dir_ = nullptr;
  }
  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }
  static eqbench::testing::CliResult Cli(const std::string& args) {
    return eqbench::testing::RunCommand(fmt::format("{} {}", EQBENCH_CLI, args), *dir_);
  }

  static inline std::filesystem::path* dir_ = nullptr;
};

}  // namespace eqbench::report
