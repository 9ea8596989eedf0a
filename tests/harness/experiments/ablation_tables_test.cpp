// The ablation tables' experiment keys ([report] columns and relative_to, reference values of
// those columns, a split's observation_noise) and the shipped Tables IV-VIII: each loads against
// the built plugins' schemas in both profiles, builds its run matrix, and every bad value of the
// new keys is refused with the file, line and key.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "any_plugin.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/experiments/experiment.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "eqbench/plugin_host/plugin_host.hpp"

namespace eqbench::experiments {
namespace {

namespace fs = std::filesystem;

// Any plugin with any options, the eye the only objective evaluator unless a test adds the latent one.
LoadOptions AnyPlugin() { return testing::AnyPlugin({"eye"}); }

// Lines 1-24; tests append [report], [reference] or a second split.
const std::string kBase = R"(name = "t"
master_seed = 1
repetitions = 1
equalizers = ["dfe4"]
budget = 5
baseline = "M/a"
[dataset]
preset = "ddr5-6400"
seed = 1
units = 3
samples_per_unit = 40000
[windows]
length = 10000
stride = 10000
[[split]]
label = "clean"
train_units = [1, 2]
test_units = [3]
[[method]]
plugin = "p"
label = "M"
variants = [{ label = "a", options = {} }, { label = "b", options = { x = 1 } }]
[evaluators]
objective = "eye"
)";

// `text` with its first `from` replaced by `to`.
void Replace(std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseExperiment(text, "t.toml", AnyPlugin());
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return "";
}

TEST(AblationKeys, ReportColumnsAndTheirReferencesAreRead) {
  const Experiment e = ParseExperiment(kBase + R"([report]
columns = ["worst5", "mean@clean", "convergence_rate"]
relative_to = "M/b"
[reference]
source = "paper"
[reference.values."M/a"]
dfe4 = { mean = 1.5, worst5 = 2.5, "mean@clean" = 3.5 }
)",
                                       "t.toml", AnyPlugin());
  ASSERT_EQ(e.report.columns.size(), 3u);
  EXPECT_EQ(e.report.columns[1].kind, "mean");
  EXPECT_EQ(e.report.columns[1].split, "clean");
  EXPECT_EQ(e.report.relative_to, "M/b");
  const ReferenceValues& r = e.references.values.at("M/a").at("dfe4");
  EXPECT_EQ(r.mean_pct, 1.5);
  EXPECT_EQ(r.columns.at("worst5"), 2.5);
  EXPECT_EQ(r.columns.at("mean@clean"), 3.5);
  EXPECT_EQ(r.columns.count("mean"), 0u);  // a Table I key that is not one of the columns
}

TEST(AblationKeys, BadValuesNameFileLineAndKey) {
  struct Case {
    std::string appended;
    std::string start;
    std::string part;
  };
  const std::vector<Case> cases = {
      {"[report]\ncolumns = [\"mean\", \"worst7\"]\n", "t.toml:26: report.columns[2]", "unknown column kind 'worst7'"},
      {"[report]\ncolumns = [\"mean@noisy\"]\n", "t.toml:26: report.columns[1]", "no split is labelled 'noisy'"},
      {"[report]\ncolumns = [\"mean\", \"mean\"]\n", "t.toml:26: report.columns[2]", "listed twice"},
      {"[report]\ncolumns = []\n", "t.toml:26: report.columns", "must not be empty"},
      {"[report]\ncolumns = [\"mean\"]\nrelative_to = \"Q\"\n", "t.toml:27: report.relative_to",
       "'Q' is not the label"},
      {"[report]\ncolumns = [\"mean\"]\nrows = 1\n", "t.toml:27: report.rows", "unknown key"},
      {"[report]\ncolumns = [\"sharpe\"]\n[reference]\nsource = \"p\"\n[reference.values.\"M/a\"]\ndfe4 = { worst5 = 1 "
       "}\n",
       "t.toml:30: reference.values.\"M/a\".dfe4.worst5",
       "unknown key (known: mean, worst10, std, time_us, rel_time, sharpe)"},
      {"[[split]]\nlabel = \"noisy\"\ntrain_units = [1, 2]\ntest_units = [3]\nobservation_noise = -0.1\n",
       "t.toml:29: split[2].observation_noise", "must be a number in [0, 10]"},
      {"[[split]]\nlabel = \"again\"\ntrain_units = [1, 2]\ntest_units = [3]\n", "t.toml:25: split[2]",
       "has the same units as split 'clean'"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.appended);
    const std::string error = ErrorOf(kBase + c.appended);
    EXPECT_EQ(error.rfind(c.start, 0), 0u) << error;
    EXPECT_NE(error.find(c.part), std::string::npos) << error;
  }
}

// Table VI's keys: a distance per latent model, and the objectives as the rows of one table.
TEST(AblationKeys, DistancesPerModelAndObjectivesAsRows) {
  std::string text = kBase;
  Replace(text, "baseline = \"M/a\"", "baseline = \"M/a [latent:x]\"");
  Replace(text, "objective = \"eye\"", "objective = [\"latent:x\", \"latent:y\"]");
  text +=
      "[evaluators.latent]\ntrain = { x = \"ib\", y = \"ib\" }\ndistances = { y = \"mmd\" }\n"
      "[report]\nobjectives_as_rows = true\ncolumns = [\"mean\"]\nrelative_to = \"M/b [latent:y]\"\n";
  LoadOptions options = AnyPlugin();
  options.objective_evaluators = {"eye", "latent"};
  const Experiment e = ParseExperiment(text, "t.toml", options);
  EXPECT_EQ(e.latent.DistanceOf(*e.latent.Find("latent:x")), "sw2");
  EXPECT_EQ(e.latent.DistanceOf(*e.latent.Find("latent:y")), "mmd");
  EXPECT_TRUE(e.report.objectives_as_rows);
  EXPECT_EQ(e.report.relative_to, "M/b [latent:y]");
  // The per-model distance enters the run_id: the same cell with y's default distance differs.
  std::string shared = text;
  Replace(shared, "distances = { y = \"mmd\" }", "distances = { y = \"sw2\" }");
  const std::vector<RunCell> own = BuildRunMatrix(e), same = BuildRunMatrix(ParseExperiment(shared, "t.toml", options));
  EXPECT_EQ(own.front().run_id, same.front().run_id);  // latent:x
  EXPECT_NE(own.back().run_id, same.back().run_id);    // latent:y
  for (const auto& [edit, part] : std::vector<std::pair<std::string, std::string>>{
           {"distances = { z = \"mmd\" }", "evaluators.latent.distances.z: no model"},
           {"distances = { y = \"manhattan\" }", "evaluators.latent.distances.y: 'manhattan' is not one of"}}) {
    std::string bad = text;
    Replace(bad, "distances = { y = \"mmd\" }", edit);
    try {
      ParseExperiment(bad, "t.toml", options);
      ADD_FAILURE() << bad;
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find(part), std::string::npos) << error.what();
      EXPECT_EQ(std::string(error.what()).rfind("t.toml:", 0), 0u) << error.what();
    }
  }
  std::string plain_baseline = text;
  Replace(plain_baseline, "baseline = \"M/a [latent:x]\"", "baseline = \"M/a\"");
  try {
    ParseExperiment(plain_baseline, "t.toml", options);
    ADD_FAILURE() << "a method row is not a row label with objectives_as_rows";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("t.toml:6: baseline"), std::string::npos) << error.what();
  }
}

// A noisy split with the units of a clean one fits the same model (same seed) under its own run_id.
TEST(AblationKeys, ObservationNoiseChangesTheRunIdNotTheSeed) {
  const Experiment e = ParseExperiment(
      kBase + "[[split]]\nlabel = \"noisy\"\ntrain_units = [1, 2]\ntest_units = [3]\nobservation_noise = 0.05\n",
      "t.toml", AnyPlugin());
  ASSERT_EQ(e.splits.size(), 2u);
  EXPECT_EQ(e.splits[1].observation_noise, 0.05);
  const std::vector<RunCell> cells = BuildRunMatrix(e);
  const auto find = [&](std::size_t split, const std::string& row) {
    return *std::find_if(cells.begin(), cells.end(),
                         [&](const RunCell& c) { return c.split == split && c.row.label == row; });
  };
  EXPECT_EQ(find(0, "M/a").seed, find(1, "M/a").seed);
  EXPECT_NE(find(0, "M/a").run_id, find(1, "M/a").run_id);
  // Without noise nothing changes: the clean split's run_id is that of a file without the noisy split.
  const std::vector<RunCell> alone = BuildRunMatrix(ParseExperiment(kBase, "t.toml", AnyPlugin()));
  EXPECT_EQ(alone.front().run_id, cells.front().run_id);
}

// The shipped Tables IV-VIII against the built plugins (build/plugins): both profiles load, every
// row is a dr-ib-a2c variant the plugin accepts, every reference names a row, the quick profile is
// smaller than the full one, and every [report] column has a definition.
TEST(AblationTables, ShippedFilesLoadAndBuildTheirRunMatrix) {
  const plugin_host::PluginHost host(plugin_host::PluginHost::DefaultFolders());
  LoadOptions options;
  options.find_plugin = [&host](std::string_view name) -> std::optional<InstalledPlugin> {
    const std::vector<std::string> names = host.names();
    if (std::find(names.begin(), names.end(), name) == names.end()) return std::nullopt;
    return PluginWithSchema(host.Load(name).options);
  };
  options.objective_evaluators = {"eye", "latent"};
  struct Shipped {
    std::string file;
    std::size_t rows;
    std::size_t splits;
  };
  for (const Shipped& s : {Shipped{"table4_distributional.toml", 4, 1}, Shipped{"table5_risk.toml", 6, 1},
                           Shipped{"table6_distance.toml", 1, 1}, Shipped{"table7_generalization.toml", 4, 1},
                           Shipped{"table8_robustness.toml", 4, 3}}) {
    SCOPED_TRACE(s.file);
    const fs::path file = fs::path(EQBENCH_SOURCE_DIR) / "harness" / "experiments" / s.file;
    std::vector<std::size_t> cells;
    for (const std::string profile : {"quick", "full"}) {
      options.profile = profile;
      try {
        const Experiment e = LoadExperiment(file, options);
        EXPECT_TRUE(e.missing.empty());
        EXPECT_EQ(e.Rows().size(), s.rows);
        EXPECT_EQ(e.splits.size(), s.splits);
        EXPECT_EQ(e.equalizers, (std::vector<std::string>{"ctle-dfe4"}));
        EXPECT_FALSE(e.report.columns.empty());
        // The paper's rows (Table V's risk-neutral "Mean" row is ours and has none).
        EXPECT_GE(e.references.values.size(), 4u);
        EXPECT_LE(e.references.values.size(), s.rows * e.objectives.size());
        EXPECT_NE(e.references.source.find("paper"), std::string::npos);
        // The paper's state and objective: the latent of an ib encoder the run trains.
        for (const std::string& objective : e.objectives) {
          ASSERT_NE(e.latent.Find(objective), nullptr) << objective;
          EXPECT_EQ(e.latent.Find(objective)->train_kind, "ib");
        }
        const std::vector<RunCell> matrix = BuildRunMatrix(e);
        EXPECT_EQ(matrix.size(), s.rows * s.splits * e.objectives.size() * e.repetitions.size());
        cells.push_back(matrix.size() * e.windows.Offsets(e.dataset.samples_per_unit).size());
      } catch (const InputError& error) {
        ADD_FAILURE() << error.what();
      }
    }
    if (cells.size() == 2) {
      EXPECT_LT(cells[0], cells[1]);
    }
  }
}

}  // namespace
}  // namespace eqbench::experiments
