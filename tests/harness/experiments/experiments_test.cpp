#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <fmt/format.h>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/experiments/experiment.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "eqbench/plugin_host/plugin_host.hpp"
#include "eqbench/sdk/options.hpp"

namespace eqbench::experiments {
namespace {

namespace fs = std::filesystem;

// The search plugins with schemas like the real ones; the learning methods are not installed.
const std::map<std::string, sdk::OptionsSchema>& TestSchemas() {
  static const std::map<std::string, sdk::OptionsSchema> schemas = {
      {"random", {}},
      {"grid", {sdk::IntOption("levels", 5, 1, 64, "grid points per dimension")}},
      {"pso",
       {sdk::IntOption("particles", 20, 1, 100000, "swarm size"),
        sdk::DoubleOption("inertia_start", 0.9, 0.0, 2.0, "first inertia"),
        sdk::DoubleOption("inertia_end", 0.4, 0.0, 2.0, "last inertia"),
        sdk::DoubleOption("c1", 2.0, 0.0, 10.0, "cognitive coefficient"),
        sdk::DoubleOption("c2", 2.0, 0.0, 10.0, "social coefficient"),
        sdk::DoubleOption("max_velocity", 0.2, 0.0, 1.0, "velocity bound"),
        sdk::DoubleOption("tolerance", 0.001, 0.0, {}, "stall threshold"),
        sdk::IntOption("patience", 15, 1, {}, "stalled iterations"),
        sdk::IntOption("max_iterations", 200, 1, {}, "iterations at most")}},
      {"ga",
       {sdk::IntOption("population", 25, 2, {}, "population size"),
        sdk::DoubleOption("mutation_range", 0.1, 0.0, 1.0, "mutation half-range"),
        sdk::DoubleOption("tolerance_percent", 0.0025, 0.0, {}, "stall threshold"),
        sdk::IntOption("patience", 10, 1, {}, "stalled generations")}},
      {"nlopt", {sdk::StringOption("algorithm", "GN_DIRECT_L", {"GN_DIRECT_L", "LN_BOBYQA"}, "NLopt algorithm")}},
      {"pagmo", {sdk::StringOption("algorithm", "cmaes", {"cmaes", "de"}, "pagmo algorithm")}},
      {"bayesopt", {sdk::IntOption("max_evaluations", 200, 0, {}, "evaluations at most")}},
      {"python",
       {sdk::FileOption("script", "the Python file"), sdk::RequiredStringOption("class", "its class"),
        sdk::StringOption("args", "{}", {}, "its constructor's keyword arguments")}},
  };
  return schemas;
}

LoadOptions TestLoadOptions() {
  LoadOptions options;
  options.find_plugin = [](std::string_view name) -> std::optional<InstalledPlugin> {
    const auto it = TestSchemas().find(std::string(name));
    if (it == TestSchemas().end()) return std::nullopt;
    return PluginWithSchema(it->second);
  };
  options.read_dataset_shape = [](const fs::path&) { return DatasetShape{8, 310000, "f00dfeed"}; };
  return options;
}

// The shipped table files: their learning rows optimize the latent proxy of a model the run trains.
LoadOptions ShippedLoadOptions(const std::string& profile) {
  LoadOptions options = TestLoadOptions();
  options.objective_evaluators = {"eye", "latent"};
  options.profile = profile;
  return options;
}

// A small valid experiment; tests edit it line by line (the line numbers are in the messages).
const std::vector<std::string> kBaseLines = {
    R"(name = "t")",                                                        // 1
    R"(master_seed = 7)",                                                   // 2
    R"(repetitions = 2)",                                                   // 3
    R"(equalizers = ["dfe4", "ctle-dfe4"])",                                // 4
    R"(budget = 50)",                                                       // 5
    R"(baseline = "PSO")",                                                  // 6
    R"([dataset])",                                                         // 7
    R"(preset = "ddr5-6400")",                                              // 8
    R"(seed = 3)",                                                          // 9
    R"(units = 4)",                                                         // 10
    R"(samples_per_unit = 40000)",                                          // 11
    R"([windows])",                                                         // 12
    R"(length = 10000)",                                                    // 13
    R"(stride = 10000)",                                                    // 14
    R"(count = 2)",                                                         // 15
    R"([[split]])",                                                         // 16
    R"(label = "s")",                                                       // 17
    R"(train_units = [1, 2])",                                              // 18
    R"(test_units = [3, 4])",                                               // 19
    R"([[method]])",                                                        // 20
    R"(plugin = "pso")",                                                    // 21
    R"(label = "PSO")",                                                     // 22
    R"(options = { particles = 10 })",                                      // 23
    R"([[method]])",                                                        // 24
    R"(plugin = "nlopt")",                                                  // 25
    R"(label = "NLopt")",                                                   // 26
    R"(variants = [)",                                                      // 27
    R"(  { label = "DIRECT", options = { algorithm = "GN_DIRECT_L" } },)",  // 28
    R"(  { label = "BOBYQA", options = { algorithm = "LN_BOBYQA" } },)",    // 29
    R"(])",                                                                 // 30
};

// The base text with lines replaced (1-based line -> replacement; "" removes the line, text
// with newlines adds lines) and `appended` at the end.
std::string EditedLines(const std::map<std::size_t, std::string>& replacements, const std::string& appended = "") {
  std::string text;
  for (std::size_t i = 0; i < kBaseLines.size(); ++i) {
    const auto replaced = replacements.find(i + 1);
    if (replaced == replacements.end()) {
      text += kBaseLines[i] + "\n";
    } else if (!replaced->second.empty()) {
      text += replaced->second + "\n";
    }
  }
  return text + appended;
}

std::string Edited(std::size_t line = 0, const std::string& replacement = "", const std::string& appended = "") {
  return EditedLines({{line, replacement}}, appended);
}

Experiment Parse(const std::string& text, const LoadOptions& options = TestLoadOptions()) {
  return ParseExperiment(text, "t.toml", options);
}

std::string ErrorOf(const std::string& text, const LoadOptions& options = TestLoadOptions()) {
  try {
    Parse(text, options);
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return "";
}

fs::path ShippedExperiment(const std::string& name) {
  return fs::path(EQBENCH_SOURCE_DIR) / "harness" / "experiments" / name;
}

TEST(ExperimentTest, BaseParses) {
  const Experiment e = Parse(Edited());
  EXPECT_EQ(e.name, "t");
  EXPECT_EQ(e.master_seed, 7u);
  EXPECT_EQ(e.repetitions, (std::vector<std::uint64_t>{1, 2}));
  EXPECT_EQ(e.equalizers, (std::vector<std::string>{"dfe4", "ctle-dfe4"}));
  EXPECT_EQ(e.budget, 50);
  EXPECT_TRUE(e.dataset.generated());
  EXPECT_EQ(e.dataset.units, 4);
  EXPECT_EQ(e.dataset.samples_per_unit, 40000u);
  EXPECT_EQ(e.windows.length, 10000u);
  EXPECT_EQ(e.windows.stride, 10000u);
  EXPECT_EQ(e.windows.count, 2u);
  ASSERT_EQ(e.splits.size(), 1u);
  EXPECT_EQ(e.splits[0].train_units, (std::vector<int>{1, 2}));
  EXPECT_EQ(e.splits[0].test_units, (std::vector<int>{3, 4}));
  EXPECT_EQ(e.objectives, (std::vector<std::string>{"eye"}));
  EXPECT_EQ(e.scoring, "eye");
  EXPECT_TRUE(e.missing.empty());
  const std::vector<MethodRow> rows = e.Rows();
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].label, "PSO");
  EXPECT_EQ(rows[1].label, "NLopt/DIRECT");
  EXPECT_EQ(rows[2].label, "NLopt/BOBYQA");
  EXPECT_EQ(rows[2].variant_label, "BOBYQA");
  EXPECT_EQ(rows[2].options, nlohmann::json({{"algorithm", "LN_BOBYQA"}}));
}

TEST(ExperimentTest, VariantOverridesMethodOptionsKeyByKey) {
  const Experiment e =
      Parse(EditedLines({{6, R"(baseline = "PSO/wide")"}, {23, R"(options = { particles = 10, c1 = 1.5 }
variants = [{ label = "wide", options = { c1 = 3.0 } }, { label = "default" }])"}}));
  const std::vector<MethodRow> rows = e.Rows();
  EXPECT_EQ(rows[0].options, nlohmann::json({{"particles", 10}, {"c1", 3.0}}));
  EXPECT_EQ(rows[1].options, nlohmann::json({{"particles", 10}, {"c1", 1.5}}));
}

// Every refusal names the file, the line and the key path.
struct BadCase {
  std::string name;
  std::string text;
  std::string expected_start;  // "t.toml:<line>: <key>"
  std::string expected_part;   // a piece of the problem
};

std::vector<BadCase> BadCases() {
  const std::string reference = "[reference]\nsource = \"paper\"\n";  // lines 31-32
  return {
      {"unknown top-level key", Edited(1, "name = \"t\"\ncolour = 1"), "t.toml:2: colour", "unknown key"},
      {"unknown dataset key", Edited(9, "sede = 3"), "t.toml:9: dataset.sede", "unknown key"},
      {"unknown window key", Edited(15, "cuont = 2"), "t.toml:15: windows.cuont", "unknown key"},
      {"unknown method key", Edited(23, "option = {}"), "t.toml:23: method[1].option", "unknown key"},
      {"unknown variant key", Edited(29, R"(  { label = "BOBYQA", opts = {} },)"),
       "t.toml:29: method[2].variants[2].opts", "unknown key"},
      {"budget of the wrong type", Edited(5, "budget = \"50\""), "t.toml:5: budget", "must be an integer"},
      {"budget missing", Edited(5, ""), "t.toml:1: budget", "missing"},
      {"budget below one", Edited(5, "budget = 0"), "t.toml:5: budget", "must be at least 1, got 0"},
      {"name missing", Edited(1, ""), "t.toml:1: name", "missing"},
      {"name empty", Edited(1, "name = \"\""), "t.toml:1: name", "must not be empty"},
      {"stride below one", Edited(14, "stride = 0"), "t.toml:14: windows.stride", "must be at least 1, got 0"},
      {"length below two", Edited(13, "length = 1"), "t.toml:13: windows.length", "must be at least 2, got 1"},
      {"length longer than a unit", Edited(13, "length = 50000"), "t.toml:13: windows.length",
       "does not fit a unit of 40000 samples"},
      {"segment fraction outside [0, 1)", Edited(0, "", "[segments]\ntrain = 1.5\nvalidation = 0.1\n"),
       "t.toml:32: segments.train", "1.5 is not a fraction in [0, 1)"},
      {"segments without validation", Edited(0, "", "[segments]\ntrain = 0.5\n"), "t.toml:31: segments.validation",
       "must be above 0 when train is set"},
      {"segments leaving nothing to score", Edited(0, "", "[segments]\ntrain = 0.6\nvalidation = 0.4\n"),
       "t.toml:32: segments.train", "leaves no samples for the scored windows"},
      {"more scored windows than the scored segment holds",
       Edited(0, "",
              "[segments]\ntrain = 0.25\nvalidation = 0.5\ntrain_windows_per_unit = 1\n"
              "validation_windows_per_unit = 1\n"),
       "t.toml:15: windows.count", "only 1 windows of 10000 samples at stride 10000 fit in the scored segment"},
      {"more training windows than the training segment holds",
       EditedLines({{15, "count = 1"}}, "[segments]\ntrain = 0.5\nvalidation = 0.25\ntrain_windows_per_unit = 20000\n"),
       "t.toml:34: segments.train_windows_per_unit", "the training segment (20000 of 40000 samples) holds 10001"},
      {"empty block", Edited(19, "test_units = [3, 4]\nblock = \"\""), "t.toml:20: split[1].block",
       "must not be empty"},
      {"block unit not scored", Edited(19, "test_units = [3, 4]\nblock_units = { corner = [2] }"),
       "t.toml:20: split[1].block_units.corner", "unit 2 is not one of the split's test_units"},
      {"block unit trained on", Edited(19, "test_units = [1, 3, 4]\nblock_units = { corner = [1] }"),
       "t.toml:20: split[1].block_units.corner", "unit 1 is a training unit"},
      {"block unit in two blocks", Edited(19, "test_units = [3, 4]\nblock_units = { a = [3], b = [3] }"),
       "t.toml:20: split[1].block_units.b", "unit 3 is in two blocks"},
      {"block units not a table", Edited(19, "test_units = [3, 4]\nblock_units = [3]"),
       "t.toml:20: split[1].block_units", "must be a table of block title = [units]"},
      {"negative shifted units", Edited(10, "units = 4\nshifted_units = -1"), "t.toml:11: dataset.shifted_units",
       "must be between 0 and"},
      {"more windows than fit", Edited(15, "count = 5"), "t.toml:15: windows.count", "only 4 windows of 10000"},
      {"negative count", Edited(15, "count = -1"), "t.toml:15: windows.count", "must be at least 0, got -1"},
      {"test unit outside the dataset", Edited(19, "test_units = [3, 5]"), "t.toml:19: split[1].test_units[2]",
       "unit 5 is not in the dataset (units 1..4)"},
      {"unit zero", Edited(18, "train_units = [0]"), "t.toml:18: split[1].train_units[1]", "unit 0 is not"},
      {"unit listed twice", Edited(18, "train_units = [1, 1]"), "t.toml:18: split[1].train_units[2]",
       "1 is listed twice"},
      {"no test units", Edited(19, "test_units = []"), "t.toml:19: split[1].test_units", "must not be empty"},
      {"unit of the wrong type", Edited(19, "test_units = [\"3\"]"), "t.toml:19: split[1].test_units[1]",
       "must be an integer"},
      {"split as a plain table", Edited(16, "[split]"), "t.toml:16: split", "must be one or more [[split]] tables"},
      {"split missing", EditedLines({{16, ""}, {17, ""}, {18, ""}, {19, ""}}), "t.toml:1: split",
       "missing: at least one [[split]]"},
      {"two splits with the same units",
       Edited(19, "test_units = [3, 4]\n[[split]]\nlabel = \"again\"\ntrain_units = [1, 2]\ntest_units = [3, 4]"),
       "t.toml:20: split[2]", "has the same units as split 's'"},
      {"unknown equalizer", Edited(4, R"(equalizers = ["dfe4", "dfe5"])"), "t.toml:4: equalizers[2]",
       "unknown equalizer 'dfe5' (known: dfe4, ctle-dfe4)"},
      {"equalizer listed twice", Edited(4, R"(equalizers = ["dfe4", "dfe4"])"), "t.toml:4: equalizers[2]",
       "'dfe4' is listed twice"},
      {"no equalizers", Edited(4, "equalizers = []"), "t.toml:4: equalizers", "must not be empty"},
      {"repetitions and seeds", Edited(3, "repetitions = 2\nseeds = [1, 2]"), "t.toml:4: seeds",
       "give 'repetitions' or 'seeds', not both"},
      {"neither repetitions nor seeds", Edited(3, ""), "t.toml:1: repetitions", "missing"},
      {"zero repetitions", Edited(3, "repetitions = 0"), "t.toml:3: repetitions", "must be between 1 and 1000"},
      {"negative seed", Edited(3, "seeds = [1, -2]"), "t.toml:3: seeds[2]", "must not be negative"},
      {"seed listed twice", Edited(3, "seeds = [4, 4]"), "t.toml:3: seeds[2]", "4 is listed twice"},
      {"negative master seed", Edited(2, "master_seed = -1"), "t.toml:2: master_seed", "must be at least 0, got -1"},
      {"master seed missing", Edited(2, ""), "t.toml:1: master_seed", "missing"},
      {"path and preset", Edited(8, "preset = \"ddr5-6400\"\npath = \"data\""), "t.toml:8: dataset.preset",
       "give 'path' or 'preset', not both"},
      {"neither path nor preset", Edited(8, ""), "t.toml:7: dataset", "needs 'path'"},
      {"unknown preset", Edited(8, "preset = \"ddr4\""), "t.toml:8: dataset.preset", "unknown preset 'ddr4'"},
      {"too many generated units", Edited(10, "units = 65"), "t.toml:10: dataset.units",
       "must be between 1 and 64, got 65"},
      {"generated seed missing", Edited(9, ""), "t.toml:7: dataset.seed", "missing"},
      {"seed beside a path", Edited(8, "path = \"data\""), "t.toml:9: dataset.seed", "only with 'preset'"},
      {"dataset missing", EditedLines({{7, ""}, {8, ""}, {9, ""}, {10, ""}, {11, ""}}), "t.toml:1: dataset",
       "missing (a table with 'path', or 'preset' and 'seed')"},
      {"method label missing", Edited(22, ""), "t.toml:20: method[1].label", "missing"},
      {"empty label", Edited(22, "label = \"\""), "t.toml:22: method[1].label", "must not be empty"},
      {"label with a slash", Edited(22, "label = \"P/SO\""), "t.toml:22: method[1].label", "must not contain '/'"},
      {"label with a newline", Edited(22, "label = \"P\\nSO\""), "t.toml:22: method[1].label",
       "must not contain control characters"},
      {"duplicate method label", Edited(26, "label = \"PSO\""), "t.toml:26: method[2].label",
       "'PSO' is already the label of another method"},
      {"duplicate variant label", Edited(29, R"(  { label = "DIRECT", options = { algorithm = "LN_BOBYQA" } },)"),
       "t.toml:29: method[2].variants[2].label", "'DIRECT' is already a variant of method 'NLopt'"},
      {"empty variants", EditedLines({{27, "variants = []"}, {28, ""}, {29, ""}, {30, ""}}),
       "t.toml:27: method[2].variants", "must not be empty"},
      {"plugin of the wrong type", Edited(21, "plugin = 5"), "t.toml:21: method[1].plugin", "must be a string"},
      {"option out of range", Edited(23, "options = { particles = 0 }"), "t.toml:23: method[1].options.particles",
       "0 is outside [1, 100000]"},
      {"unknown option", Edited(23, "options = { particlez = 10 }"), "t.toml:23: method[1].options.particlez",
       "unknown option 'particlez'"},
      {"option of the wrong type", Edited(23, "options = { particles = 1.5 }"),
       "t.toml:23: method[1].options.particles", "1.5 is a double, not an int"},
      {"option that is an array", Edited(23, "options = { particles = [10] }"),
       "t.toml:23: method[1].options.particles", "must be a string, an integer, a number or a boolean"},
      {"option that is not finite", Edited(23, "options = { c1 = nan }"), "t.toml:23: method[1].options.c1",
       "must be finite"},
      {"variant option not a choice", Edited(28, R"(  { label = "DIRECT", options = { algorithm = "GN_FOO" } },)"),
       "t.toml:28: method[2].variants[1].options.algorithm", "\"GN_FOO\" is not one of \"GN_DIRECT_L\", \"LN_BOBYQA\""},
      {"method option refused in a variant's set", Edited(26, "label = \"NLopt\"\noptions = { levels = 3 }"),
       "t.toml:27: method[2].options.levels", "unknown option 'levels'"},
      {"baseline not a label", Edited(6, "baseline = \"GA\""), "t.toml:6: baseline",
       "'GA' is not the label of a method or variant (labels: PSO, NLopt/DIRECT, NLopt/BOBYQA)"},
      {"baseline names a method with variants", Edited(6, "baseline = \"NLopt\""), "t.toml:6: baseline",
       "'NLopt' is not the label"},
      {"scoring other than the eye", Edited(0, "", "[evaluators]\nscoring = \"latent\"\n"),
       "t.toml:32: evaluators.scoring", "must be \"eye\", got 'latent': every answer is scored with the true eye"},
      {"objective not known", Edited(0, "", "[evaluators]\nobjective = \"latent\"\n"),
       "t.toml:32: evaluators.objective", "unknown evaluator 'latent' (known: eye)"},
      {"objective listed twice", Edited(0, "", "[evaluators]\nobjective = [\"eye\", \"eye\"]\n"),
       "t.toml:32: evaluators.objective[2]", "'eye' is listed twice"},
      {"reference for an unknown label", Edited(0, "", reference + "[reference.values.GA]\ndfe4 = { mean = 1.0 }\n"),
       "t.toml:33: reference.values.GA", "no method or variant has this label"},
      {"reference for an unknown equalizer",
       Edited(0, "", reference + "[reference.values.PSO]\ndfe5 = { mean = 1.0 }\n"),
       "t.toml:34: reference.values.PSO.dfe5", "not one of this experiment's equalizers (dfe4, ctle-dfe4)"},
      {"reference with an unknown metric",
       Edited(0, "", reference + "[reference.values.PSO]\ndfe4 = { median = 1.0 }\n"),
       "t.toml:34: reference.values.PSO.dfe4.median", "unknown key"},
      {"reference value not a number",
       Edited(0, "", reference + "[reference.values.\"NLopt/DIRECT\"]\ndfe4 = { mean = \"37\" }\n"),
       "t.toml:34: reference.values.\"NLopt/DIRECT\".dfe4.mean", "must be a number"},
      {"reference without a source", Edited(0, "", "[reference.values.PSO]\ndfe4 = { mean = 1.0 }\n"),
       "t.toml:31: reference.source", "missing"},
      {"require_plugins of the wrong type", Edited(1, "name = \"t\"\nrequire_plugins = \"yes\""),
       "t.toml:2: require_plugins", "must be true or false"},
      {"a required plugin that is missing",
       Edited(1, "name = \"t\"\nrequire_plugins = true", "[[method]]\nplugin = \"drib_a2c\"\nlabel = \"DR-IB-A2C\"\n"),
       "t.toml:33: method[3].plugin", "plugin 'drib_a2c' is not installed (require_plugins = true)"},
      {"TOML syntax error", Edited(5, "budget = = 5"), "t.toml:5:", ""},
  };
}

TEST(ExperimentTest, EveryRefusalNamesFileLineAndKey) {
  for (const BadCase& c : BadCases()) {
    SCOPED_TRACE(c.name);
    const std::string error = ErrorOf(c.text);
    EXPECT_EQ(error.rfind(c.expected_start, 0), 0u) << error;
    EXPECT_NE(error.find(c.expected_part), std::string::npos) << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }
}

// Two profiles appended to the base (lines 31-37).
const std::string kProfiles = R"([profile.quick]
repetitions = 1
budget = 10
windows = { count = 1 }
split = [{ label = "q", train_units = [1], test_units = [2] }]
[profile.full]
seeds = [1, 2, 3]
)";

Experiment ParseProfile(const std::string& text, const std::string& profile) {
  LoadOptions options = TestLoadOptions();
  options.profile = profile;
  return Parse(text, options);
}

std::string ProfileErrorOf(const std::string& text, const std::string& profile) {
  LoadOptions options = TestLoadOptions();
  options.profile = profile;
  return ErrorOf(text, options);
}

TEST(ExperimentTest, ProfilesReplaceDataAndRepetitionKeys) {
  const Experiment quick = ParseProfile(Edited(0, "", kProfiles), "quick");
  EXPECT_EQ(quick.profile, "quick");
  EXPECT_EQ(quick.profiles, (std::vector<std::string>{"full", "quick"}));
  EXPECT_EQ(quick.repetitions, (std::vector<std::uint64_t>{1}));
  EXPECT_EQ(quick.budget, 10);
  EXPECT_EQ(quick.windows.count, 1u);
  EXPECT_EQ(quick.windows.stride, 10000u);  // merged key by key: the file's stride stays
  ASSERT_EQ(quick.splits.size(), 1u);
  EXPECT_EQ(quick.splits[0].label, "q");
  EXPECT_EQ(quick.Rows().size(), 3u);  // methods are never a profile's business

  const Experiment full = ParseProfile(Edited(0, "", kProfiles), "full");
  EXPECT_EQ(full.repetitions, (std::vector<std::uint64_t>{1, 2, 3}));  // seeds replace repetitions
  EXPECT_EQ(full.budget, 50);
  EXPECT_EQ(full.windows.count, 2u);
  EXPECT_EQ(full.splits[0].label, "s");
  EXPECT_NE(RenderRunMatrix(full, BuildRunMatrix(full)).find("profile full"), std::string::npos);
}

TEST(ExperimentTest, ProfileRefusalsNameFileLineAndKey) {
  const std::string text = Edited(0, "", kProfiles);
  EXPECT_EQ(ProfileErrorOf(text, ""),
            "t.toml:31: profile: the file defines profiles full, quick: choose one (eqbench run --profile NAME)");
  EXPECT_EQ(ProfileErrorOf(text, "medium"), "t.toml:31: profile: no profile 'medium' (profiles: full, quick)");
  EXPECT_EQ(ProfileErrorOf(Edited(), "quick"), "t.toml: --profile quick: the file defines no [profile.<name>] tables");
  const std::string method_key =
      ProfileErrorOf(Edited(0, "", "[profile.quick]\nbaseline = \"NLopt/DIRECT\"\n"), "quick");
  EXPECT_EQ(method_key.rfind("t.toml:32: profile.quick.baseline: unknown key", 0), 0u) << method_key;
  EXPECT_EQ(ProfileErrorOf(Edited(0, "", "[profile.quick]\nwindows = 3\n"), "quick"),
            "t.toml:32: profile.quick.windows: must be a table (its keys replace the file's one by one)");
  // A bad value a profile sets is reported at the profile's line; any profile's unknown key is refused.
  EXPECT_EQ(ProfileErrorOf(Edited(0, "", "[profile.quick]\nwindows = { stride = 0 }\n"), "quick"),
            "t.toml:32: windows.stride: must be at least 1, got 0");
  EXPECT_EQ(ProfileErrorOf(Edited(0, "", "[profile.quick]\n[profile.full]\nname = \"x\"\n"), "quick")
                .rfind("t.toml:33: profile.full.name: unknown key", 0),
            0u);
}

TEST(RunMatrixTest, AProfilesRunIdsAreItsOwnItsSeedsAreNot) {
  // An empty profile changes no value, yet its cells are not those of the file without profiles.
  const std::vector<RunCell> plain = BuildRunMatrix(Parse(Edited()));
  const std::vector<RunCell> same = BuildRunMatrix(ParseProfile(Edited(0, "", "[profile.same]\n"), "same"));
  ASSERT_EQ(plain.size(), same.size());
  for (std::size_t i = 0; i < plain.size(); ++i) {
    EXPECT_NE(plain[i].run_id, same[i].run_id);
    EXPECT_EQ(plain[i].seed, same[i].seed);
  }
}

TEST(ExperimentTest, ObjectiveAcceptedOnceTheCallerKnowsIt) {
  LoadOptions options = TestLoadOptions();
  // A name the caller knows (latent itself needs its model: tests/harness/experiments/latent_experiment_test.cpp).
  options.objective_evaluators = {"eye", "proxy"};
  const Experiment e = Parse(Edited(0, "", "[evaluators]\nobjective = [\"eye\", \"proxy\"]\n"), options);
  EXPECT_EQ(e.objectives, (std::vector<std::string>{"eye", "proxy"}));
  EXPECT_EQ(BuildRunMatrix(e).size(), 2u * 2u * 3u * 2u);  // objectives x equalizers x rows x repetitions
}

TEST(ExperimentTest, MethodsThatChooseTheirObjectivesRunOnThemAlone) {
  LoadOptions options = TestLoadOptions();
  options.objective_evaluators = {"eye", "proxy"};
  // PSO on the proxy, both NLopt rows on the eye and reported in a block of their own.
  const Experiment e = Parse(EditedLines({{23, "options = { particles = 10 }\nobjective = \"proxy\""},
                                          {26, "label = \"NLopt\"\nobjective = \"eye\"\nblock = \"On the eye\""}},
                                         "[evaluators]\nobjective = [\"eye\", \"proxy\"]\n"),
                             options);
  EXPECT_TRUE(e.RowObjectives());
  const std::vector<MethodRow> rows = e.Rows();
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].objective, "proxy");
  EXPECT_EQ(rows[1].objective, "eye");  // variants inherit the method's objective and block
  EXPECT_EQ(rows[2].block, "On the eye");
  const std::vector<RunCell> cells = BuildRunMatrix(e);
  EXPECT_EQ(cells.size(), 3u * 2u * 2u);  // each row once per equalizer and repetition
  for (const RunCell& cell : cells) EXPECT_EQ(cell.objective, cell.row.objective) << cell.row.label;
  // Every method or none.
  EXPECT_NE(ErrorOf(EditedLines({{23, "options = { particles = 10 }\nobjective = \"proxy\""}},
                                "[evaluators]\nobjective = [\"eye\", \"proxy\"]\n"),
                    options)
                .find("method[2].objective: missing: when one method sets its objective, every method must"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Edited(23, "options = { particles = 10 }\nobjective = \"proxy\""), options)
                .find("t.toml:24: method[1].objective: 'proxy' is not an objective of [evaluators] objective (eye)"),
            std::string::npos);
}

TEST(ExperimentTest, MissingPluginsAreListedAndTheirCellsKept) {
  const Experiment e = Parse(Edited(0, "",
                                    "[[method]]\nplugin = \"drib_a2c\"\nlabel = \"DR-IB-A2C\"\n"
                                    "options = { anything = 1 }\n"));
  ASSERT_EQ(e.missing.size(), 1u);
  EXPECT_EQ(e.missing[0].plugin, "drib_a2c");
  EXPECT_EQ(e.missing[0].method_label, "DR-IB-A2C");
  EXPECT_EQ(e.missing[0].line, 31u);
  const std::vector<RunCell> cells = BuildRunMatrix(e);
  const auto missing = std::count_if(cells.begin(), cells.end(), [](const RunCell& c) { return c.plugin_missing; });
  EXPECT_EQ(missing, 2 * 2);  // equalizers x repetitions
  for (const RunCell& cell : cells) EXPECT_EQ(cell.plugin_missing, cell.row.plugin == "drib_a2c");
}

TEST(ExperimentTest, ShippedExperimentsParse) {
  const Experiment smoke = LoadExperiment(ShippedExperiment("smoke.toml"), TestLoadOptions());
  EXPECT_TRUE(smoke.require_plugins);
  EXPECT_TRUE(smoke.missing.empty());
  std::set<std::string> plugins;
  for (const Method& m : smoke.methods) plugins.insert(m.plugin);
  EXPECT_EQ(plugins, (std::set<std::string>{"grid", "random", "pso", "ga", "nlopt", "pagmo", "bayesopt"}));
  EXPECT_EQ(smoke.dataset.units, 2);
  EXPECT_EQ(smoke.dataset.samples_per_unit, 40000u);
  EXPECT_EQ(smoke.windows.count, 2u);

  // The plugins this test's host does not know (it knows the smoke experiment's search plugins).
  const std::vector<std::string> learning = {"dr-ib-a2c", "bayesian-a2c", "a2c", "qlearning", "ddpg", "model-based"};
  const std::vector<std::string> paper_rows = {
      "DR-IB-A2C", "Std. Bayesian A2C", "Deterministic A2C", "Q-learning", "DDPG",
      "PSO",       "Bayesian Opt.",     "Genetic Alg.",      "Grid Search"};
  for (const auto& [file, equalizer, mean] :
       {std::tuple{"table1_dfe.toml", "dfe4", 37.1}, std::tuple{"table2_ctle_dfe.toml", "ctle-dfe4", 41.5}}) {
    SCOPED_TRACE(file);
    const LoadOptions quick_options = ShippedLoadOptions("quick");
    const Experiment quick = LoadExperiment(ShippedExperiment(file), quick_options);
    EXPECT_EQ(quick.profiles, (std::vector<std::string>{"full", "quick", "standard"}));
    EXPECT_EQ(quick.repetitions.size(), 1u);
    const auto scored = [](const Experiment& e) {
      return OffsetsIn(e.windows, e.segments.record.Scored(e.dataset.samples_per_unit));
    };
    EXPECT_EQ(scored(quick).size(), 4u);
    EXPECT_EQ(quick.segments.train_windows_per_unit, 64);
    const LoadOptions standard_options = ShippedLoadOptions("standard");
    const Experiment standard = LoadExperiment(ShippedExperiment(file), standard_options);
    EXPECT_EQ(standard.repetitions.size(), 5u);
    EXPECT_EQ(scored(standard).size(), 16u);
    // The learning methods fit on at least 2,000 distinct windows of units 1-6.
    EXPECT_GE(standard.segments.train_windows_per_unit * 6, 2000);
    const LoadOptions full_options = ShippedLoadOptions("full");
    const Experiment table = LoadExperiment(ShippedExperiment(file), full_options);
    EXPECT_EQ(table.profile, "full");
    EXPECT_EQ(table.equalizers, (std::vector<std::string>{equalizer}));
    EXPECT_EQ(table.repetitions.size(), 5u);  // the paper's scale: 8 units x 300,000 windows, 5 seeds
    EXPECT_EQ(table.dataset.units, 8);
    EXPECT_EQ(table.dataset.shifted_units, 2);
    EXPECT_EQ(scored(table).size(), 300000u);
    // Scored windows never share a sample with the training and validation segments.
    const std::size_t samples = table.dataset.samples_per_unit;
    EXPECT_GE(scored(table).front(), table.segments.record.Validation(samples).end);
    // One split: fit on 1-6, score 1-10: 7-8 held out, 1-6 on unseen windows, and the shifted
    // corner's units 9-10 with the same fit, reported in a block of their own.
    ASSERT_EQ(table.splits.size(), 1u);
    EXPECT_EQ(table.splits[0].train_units, (std::vector<int>{1, 2, 3, 4, 5, 6}));
    EXPECT_EQ(table.splits[0].test_units, (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
    EXPECT_EQ(table.splits[0].block, "");
    for (int unit = 1; unit <= 8; ++unit) EXPECT_EQ(table.splits[0].BlockOf(unit), "") << unit;
    EXPECT_EQ(table.splits[0].BlockOf(9), "Robustness to a shifted corner");
    EXPECT_EQ(table.splits[0].BlockOf(10), "Robustness to a shifted corner");
    // Quick and full run the same methods but never share a trial.
    ASSERT_EQ(quick.Rows().size(), table.Rows().size());
    EXPECT_NE(BuildRunMatrix(quick)[0].run_id, BuildRunMatrix(table)[0].run_id);
    std::vector<std::string> missing;
    for (const MissingPlugin& m : table.missing) missing.push_back(m.plugin);
    std::sort(missing.begin(), missing.end());
    missing.erase(std::unique(missing.begin(), missing.end()), missing.end());  // a learning plugin has two rows
    // The learning rows on the latent proxy as in the paper, and again on the true eye in a block of
    // their own; every search row on the true eye.
    std::size_t latent_rows = 0, eye_learning_rows = 0;
    for (const MethodRow& row : table.Rows()) {
      const bool learns =
          std::find(learning.begin(), learning.end(), row.plugin) != learning.end() && row.plugin != "model-based";
      if (!learns) {
        EXPECT_EQ(row.objective, "eye") << row.label;
      }
      if (learns && row.block.empty()) {
        EXPECT_EQ(row.objective, "latent:ib") << row.label;
      }
      latent_rows += row.objective == "latent:ib";
      eye_learning_rows += learns && row.objective == "eye" && row.block == "Learning methods on the true eye";
    }
    EXPECT_EQ(latent_rows, 5u);
    EXPECT_EQ(eye_learning_rows, 5u);
    std::vector<std::string> expected = learning;
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(missing, expected);
    ASSERT_EQ(table.references.values.size(), paper_rows.size());
    for (const std::string& row : paper_rows) EXPECT_TRUE(table.references.values.count(row)) << row;
    EXPECT_EQ(table.references.values.at("DR-IB-A2C").at(equalizer).mean_pct, mean);
    EXPECT_NE(table.references.source.find("paper"), std::string::npos);
  }
}

// table1_python.toml is Table I's setting with two Python rows: in every profile the same dataset,
// segments, scored windows, splits, budget and repetitions, and a PSO row with Table I's seeds (so
// Table I's PSO answers), beside the two shipped example scripts.
TEST(ExperimentTest, TheTableIPythonVariantHasTableIsSettingAndPsoRow) {
  for (const char* profile : {"quick", "standard", "full"}) {
    SCOPED_TRACE(profile);
    LoadOptions options = TestLoadOptions();
    options.objective_evaluators = {"eye", "latent"};  // Table I's learning rows run on the latent proxy
    options.profile = profile;
    const Experiment table1 = LoadExperiment(ShippedExperiment("table1_dfe.toml"), options);
    const Experiment python = LoadExperiment(ShippedExperiment("table1_python.toml"), options);
    const auto setting = [](const Experiment& e) {
      nlohmann::json splits = nlohmann::json::array();
      for (const DataSplit& s : e.splits) {
        nlohmann::json unit_blocks = nlohmann::json::object();
        for (const auto& [unit, block] : s.unit_blocks) unit_blocks[std::to_string(unit)] = block;
        splits.push_back({s.label, s.train_units, s.test_units, s.block, unit_blocks});
      }
      return nlohmann::json{
          {"dataset",
           {e.dataset.preset, e.dataset.seed, e.dataset.units, e.dataset.shifted_units, e.dataset.samples_per_unit}},
          {"segments", e.segments.ToJson()},
          {"windows", {e.windows.length, e.windows.stride, e.windows.count}},
          {"splits", splits},
          {"budget", e.budget},
          {"master_seed", e.master_seed},
          {"repetitions", e.repetitions.size()},
          {"equalizers", e.equalizers}};
    };
    EXPECT_EQ(setting(python), setting(table1));
    const auto pso_seeds = [](const Experiment& e) {
      std::map<std::pair<std::size_t, std::uint64_t>, std::uint64_t> seeds;
      for (const RunCell& cell : BuildRunMatrix(e))
        if (cell.row.label == "PSO") seeds[{cell.split, cell.repetition}] = cell.seed;
      return seeds;
    };
    EXPECT_EQ(pso_seeds(python).size(), python.splits.size() * python.repetitions.size());
    EXPECT_EQ(pso_seeds(python), pso_seeds(table1));
    std::map<std::string, fs::path> scripts;
    for (const MethodRow& row : python.Rows())
      if (row.plugin == "python") scripts[row.label] = row.option_files.at("script");
    const fs::path examples = (fs::path(EQBENCH_SOURCE_DIR) / "docs" / "examples" / "python").lexically_normal();
    EXPECT_EQ(scripts, (std::map<std::string, fs::path>{{"Optuna TPE", examples / "optuna_tpe.py"},
                                                        {"Random (numpy)", examples / "random_search.py"}}));
  }
}

// [dataset] channels: Touchstone files relative to the experiment file, units_per_channel each.
TEST(ExperimentTest, ChannelsGiveTheUnitsAndEnterTheRunIds) {
  const fs::path dir = fs::temp_directory_path() / ("eqbench-channels-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "a.s2p") << "# GHz S MA R 50\n1 0.1 0 0.9 -30 0.9 -30 0.1 0\n2 0.1 0 0.8 -60 0.8 -60 0.1 0\n";
  std::ofstream(dir / "b.s2p") << "# GHz S MA R 50\n1 0.1 0 0.7 -30 0.7 -30 0.1 0\n2 0.1 0 0.6 -60 0.6 -60 0.1 0\n";
  const auto with = [&](const std::string& lines) {
    return ParseExperiment(EditedLines({{10, lines}}), dir / "t.toml", TestLoadOptions());
  };
  const Experiment e = with(R"(channels = ["a.s2p", "b.s2p"]
units_per_channel = 2)");
  EXPECT_EQ(e.dataset.units, 4);
  ASSERT_EQ(e.dataset.channel_files.size(), 2u);
  EXPECT_EQ(e.dataset.channel_files[1], dir / "b.s2p");
  EXPECT_EQ(e.dataset.channel_sha256[0], Sha256OfFile(dir / "a.s2p"));
  EXPECT_EQ(e.dataset.through, "auto");
  const GeneratorConfig config = GeneratorConfigOf(e.dataset);
  EXPECT_EQ(config.channel_files, e.dataset.channel_files);
  EXPECT_EQ(config.units_per_channel, 2);
  EXPECT_FALSE(config.through.has_value());

  // Another through, another channel file's content or another order: other run_ids.
  const std::string run_id = BuildRunMatrix(e)[0].run_id;
  EXPECT_NE(BuildRunMatrix(with(R"(channels = ["a.s2p", "b.s2p"]
units_per_channel = 2
through = "single-ended")"))[0]
                .run_id,
            run_id);
  EXPECT_NE(BuildRunMatrix(with(R"(channels = ["b.s2p", "a.s2p"]
units_per_channel = 2)"))[0]
                .run_id,
            run_id);
  EXPECT_EQ(BuildRunMatrix(with(R"(channels = ["a.s2p", "b.s2p"]
units_per_channel = 2)"))[0]
                .run_id,
            run_id);

  const std::pair<std::string, std::string> refusals[] = {
      {R"(channels = ["missing.s4p", "a.s2p"])",
       "t.toml:10: dataset.channels[1]: " + (dir / "missing.s4p").string() + ": no such file"},
      {R"(channels = [])", "t.toml:10: dataset.channels: must name at least one Touchstone file"},
      {R"(units_per_channel = 2)", "t.toml:10: dataset.units_per_channel: only with 'channels'"},
      {"channels = [\"a.s2p\"]\nthrough = \"sideways\"",
       "t.toml:11: dataset.through: 'sideways' is not a through path"},
      {"channels = [\"a.s2p\"]\nunits = 2", "t.toml:11: dataset.units: not with 'channels'"},
      {"channels = [\"a.s2p\"]\nshifted_units = 1",
       "dataset.shifted_units: the shifted corner is of the synthetic line"},
  };
  for (const auto& [lines, expected] : refusals) {
    try {
      with(lines);
      ADD_FAILURE() << "accepted " << lines;
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find(expected), std::string::npos)
          << error.what() << "\nexpected " << expected;
    }
  }
  fs::remove_all(dir);
}

// The real-channel tables on the five shared channels (skipped when ../shared/channels is absent):
// training and held-out units on different channels, quick and standard profiles.
TEST(ExperimentTest, RealChannelTablesTrainAndTestOnDifferentChannels) {
  // The files name ../shared/channels beside the checkout (a git worktree elsewhere has none).
  const fs::path channels = fs::weakly_canonical(ShippedExperiment("") / ".." / ".." / ".." / "shared" / "channels");
  if (!fs::exists(channels)) GTEST_SKIP() << channels << " is absent";
  for (const auto& [file, equalizer] :
       {std::pair{"table1_real.toml", "dfe4"}, std::pair{"table2_real.toml", "ctle-dfe4"}}) {
    SCOPED_TRACE(file);
    for (const char* profile : {"quick", "standard"}) {
      const Experiment e = LoadExperiment(ShippedExperiment(file), ShippedLoadOptions(profile));
      EXPECT_EQ(e.equalizers, (std::vector<std::string>{equalizer}));
      ASSERT_EQ(e.dataset.channel_files.size(), 5u);
      EXPECT_EQ(e.dataset.units_per_channel, 2);
      EXPECT_EQ(e.dataset.units, 10);
      for (const fs::path& channel : e.dataset.channel_files)
        EXPECT_TRUE(fs::equivalent(channel.parent_path(), channels)) << channel;
      const std::size_t per_channel = 2;
      for (const DataSplit& split : e.splits) {
        std::set<std::size_t> train_channels;
        for (int unit : split.train_units) train_channels.insert(static_cast<std::size_t>(unit - 1) / per_channel);
        std::set<std::size_t> held_out_channels;
        for (int unit : split.test_units) {
          const std::size_t channel = static_cast<std::size_t>(unit - 1) / per_channel;
          const bool trained =
              std::find(split.train_units.begin(), split.train_units.end(), unit) != split.train_units.end();
          if (!trained) held_out_channels.insert(channel);
        }
        EXPECT_FALSE(held_out_channels.empty()) << "some channel is held out";
        for (std::size_t channel : held_out_channels)
          EXPECT_EQ(train_channels.count(channel), 0u) << "held-out channel " << channel + 1 << " is also trained on";
      }
      const auto scored = OffsetsIn(e.windows, e.segments.record.Scored(e.dataset.samples_per_unit));
      EXPECT_EQ(scored.size(), std::string(profile) == "quick" ? 4u : 16u);
    }
  }
}

// The shipped files against the schemas the built plugins declare (build/plugins): an option
// a plugin does not have, or a search plugin smoke.toml needs and the build lacks, fails here.
TEST(ExperimentTest, ShippedExperimentsMatchTheBuiltPlugins) {
  const plugin_host::PluginHost host(plugin_host::PluginHost::DefaultFolders());
  LoadOptions options = TestLoadOptions();
  options.find_plugin = [&host](std::string_view name) -> std::optional<InstalledPlugin> {
    const std::vector<std::string> names = host.names();
    if (std::find(names.begin(), names.end(), name) == names.end()) return std::nullopt;
    return PluginWithSchema(host.Load(name).options);
  };
  options.objective_evaluators = {"eye", "latent"};
  for (const auto& [file, profile] :
       {std::pair{"smoke.toml", ""}, std::pair{"table1_dfe.toml", "quick"}, std::pair{"table2_ctle_dfe.toml", "quick"},
        std::pair{"table1_python.toml", "quick"}}) {
    try {
      options.profile = profile;
      const Experiment e = LoadExperiment(ShippedExperiment(file), options);
      for (const MissingPlugin& m : e.missing) EXPECT_TRUE(TestSchemas().count(m.plugin) == 0) << m.plugin;
    } catch (const InputError& error) {
      ADD_FAILURE() << error.what();
    }
  }
}

TEST(ExperimentTest, FileAndOptionsProblems) {
  const std::string error = [] {
    try {
      LoadExperiment("/nonexistent/e.toml", TestLoadOptions());
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_EQ(error, "/nonexistent/e.toml: cannot open the experiment file for reading");
  LoadOptions no_plugins = TestLoadOptions();
  no_plugins.find_plugin = nullptr;
  EXPECT_THROW(Parse(Edited(), no_plugins), std::invalid_argument);
}

TEST(ExperimentTest, DatasetFolderIsReadRelativeToTheExperiment) {
  const std::string text = EditedLines({{8, "path = \"../data/ddr5\""}, {9, ""}, {10, ""}, {11, ""}});
  LoadOptions options = TestLoadOptions();
  fs::path asked;
  options.read_dataset_shape = [&](const fs::path& dir) {
    asked = dir;
    return DatasetShape{4, 40000, "c0ffee"};
  };
  const Experiment e = ParseExperiment(text, "experiments/t.toml", options);
  EXPECT_EQ(asked, fs::path("experiments/../data/ddr5"));
  EXPECT_FALSE(e.dataset.generated());
  EXPECT_EQ(e.dataset.units, 4);
  EXPECT_EQ(e.dataset.samples_per_unit, 40000u);
  EXPECT_EQ(e.dataset.checksum, "c0ffee");

  // Another dataset content gives other run_ids, the same seeds.
  options.read_dataset_shape = [](const fs::path&) { return DatasetShape{4, 40000, "c0ffee2"}; };
  const std::vector<RunCell> before = BuildRunMatrix(e);
  const std::vector<RunCell> after = BuildRunMatrix(ParseExperiment(text, "experiments/t.toml", options));
  EXPECT_NE(before[0].run_id, after[0].run_id);
  EXPECT_EQ(before[0].seed, after[0].seed);

  // The default reader loads the folder; its refusal is reported at the experiment's key.
  LoadOptions defaults = TestLoadOptions();
  defaults.read_dataset_shape = nullptr;
  const std::string error = ErrorOf(text, defaults);
  EXPECT_EQ(error.rfind("t.toml:8: dataset.path: ../data/ddr5: is not a dataset folder", 0), 0u) << error;
}

TEST(ExperimentTest, FileOptionsAreReadRelativeToTheExperimentAndMustBeReadable) {
  const fs::path root = fs::temp_directory_path() / ("eqbench-file-options-" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "a" / "scripts");
  fs::create_directories(root / "b" / "scripts");
  for (const char* copy : {"a", "b"}) {
    std::ofstream(root / copy / "opt.py") << "class Opt: pass\n";
    std::ofstream(root / copy / "scripts" / "other.py") << "class Opt: pass\n";
  }
  const std::string method = R"([[method]]
plugin = "python"
label = "Py"
options = { script = "opt.py", class = "Opt" }
variants = [{ label = "one" }, { label = "other", options = { script = "scripts/other.py" } }]
)";  // lines 31-35
  const Experiment e = ParseExperiment(Edited(0, "", method), root / "a" / "t.toml", TestLoadOptions());
  std::map<std::string, fs::path> files;
  for (const MethodRow& row : e.Rows())
    if (row.plugin == "python") files[row.label] = row.option_files.at("script");
  EXPECT_EQ(files, (std::map<std::string, fs::path>{{"Py/one", root / "a" / "opt.py"},
                                                    {"Py/other", root / "a" / "scripts" / "other.py"}}));
  for (const MethodRow& row : e.Rows())
    if (row.plugin != "python") {
      EXPECT_TRUE(row.option_files.empty()) << row.label;
    }
  // The run_ids hash the options as written: the same experiment in another folder names the same cells.
  const Experiment moved = ParseExperiment(Edited(0, "", method), root / "b" / "t.toml", TestLoadOptions());
  std::vector<std::string> ids, moved_ids;
  for (const RunCell& cell : BuildRunMatrix(e)) ids.push_back(cell.run_id);
  for (const RunCell& cell : BuildRunMatrix(moved)) moved_ids.push_back(cell.run_id);
  EXPECT_EQ(ids, moved_ids);

  const auto error_of = [&](const std::string& text) {
    try {
      ParseExperiment(text, root / "a" / "t.toml", TestLoadOptions());
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  const std::string t = (root / "a" / "t.toml").string();
  std::string missing = method;
  missing.replace(missing.find("scripts/other.py"), 16, "scripts/gone.py");
  EXPECT_EQ(error_of(Edited(0, "", missing))
                .rfind(fmt::format("{}:35: method[3].variants[2].options.script: cannot read the "
                                   "file {}",
                                   t, (root / "a" / "scripts" / "gone.py").string()),
                       0),
            0u)
      << error_of(Edited(0, "", missing));
  std::string folder = method;
  folder.replace(folder.find("\"opt.py\""), 8, "\"scripts\"");
  EXPECT_EQ(error_of(Edited(0, "", folder)),
            fmt::format("{}:34: method[3].options.script: cannot read the file {}: not a regular file", t,
                        (root / "a" / "scripts").string()));
  std::string no_class = method;
  const std::string class_option = ", class = \"Opt\"";
  no_class.replace(no_class.find(class_option), class_option.size(), "");
  EXPECT_EQ(error_of(Edited(0, "", no_class)), fmt::format("{}:35: method[3].variants[1].options: option 'class' is "
                                                           "required (a string)",
                                                           t));
  fs::remove_all(root);
}

// The seed and run_id of each cell, by (row, equalizer, repetition).
std::map<std::tuple<std::string, std::string, std::uint64_t>, std::pair<std::uint64_t, std::string>> CellIds(
    const Experiment& e) {
  std::map<std::tuple<std::string, std::string, std::uint64_t>, std::pair<std::uint64_t, std::string>> ids;
  for (const RunCell& cell : BuildRunMatrix(e))
    ids[{cell.row.label, cell.equalizer, cell.repetition}] = {cell.seed, cell.run_id};
  return ids;
}

TEST(RunMatrixTest, CanonicalOrderAndDistinctIdentities) {
  const Experiment e = Parse(Edited());
  const std::vector<RunCell> cells = BuildRunMatrix(e);
  ASSERT_EQ(cells.size(), 2u * 3u * 2u);
  std::set<std::uint64_t> seeds;
  std::set<std::string> run_ids;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    EXPECT_EQ(cells[i].index, i);
    EXPECT_EQ(cells[i].run_id.size(), 16u);
    EXPECT_LT(cells[i].seed, std::uint64_t{1} << 63);
    seeds.insert(cells[i].seed);
    run_ids.insert(cells[i].run_id);
  }
  EXPECT_EQ(seeds.size(), cells.size());
  EXPECT_EQ(run_ids.size(), cells.size());
  // Equalizer outside row outside repetition.
  EXPECT_EQ(cells[0].equalizer, "dfe4");
  EXPECT_EQ(cells[0].row.label, "PSO");
  EXPECT_EQ(cells[1].repetition, 2u);
  EXPECT_EQ(cells[2].row.label, "NLopt/DIRECT");
  EXPECT_EQ(cells[6].equalizer, "ctle-dfe4");
}

TEST(RunMatrixTest, SeedsDoNotDependOnTheOrderOfMethodsOrOptions) {
  const Experiment original = Parse(Edited());
  // The same methods in the other order, PSO's options written in another key order.
  std::string permuted;
  for (std::size_t i = 0; i < 19; ++i) permuted += kBaseLines[i] + "\n";
  for (std::size_t i = 23; i < 30; ++i) permuted += kBaseLines[i] + "\n";
  permuted += "[[method]]\nplugin = \"pso\"\nlabel = \"PSO\"\noptions = { particles = 10 }\n";
  const Experiment reordered = Parse(permuted);
  ASSERT_NE(BuildRunMatrix(reordered)[0].row.label, BuildRunMatrix(original)[0].row.label);
  EXPECT_EQ(CellIds(reordered), CellIds(original));

  const Experiment a = Parse(Edited(23, "options = { particles = 10, c1 = 1.5 }"));
  const Experiment b = Parse(Edited(23, "options = { c1 = 1.5, particles = 10 }"));
  EXPECT_EQ(CellIds(a), CellIds(b));
  EXPECT_NE(CellIds(a), CellIds(original));  // other options, other seeds
}

TEST(RunMatrixTest, ExplicitSeedsNameTheSameRepetitions) {
  const auto counted = CellIds(Parse(Edited()));
  const auto listed = CellIds(Parse(Edited(3, "seeds = [2, 1, 9]")));
  for (const auto& [key, ids] : counted) EXPECT_EQ(listed.at(key), ids);
  EXPECT_EQ(listed.size(), counted.size() / 2 * 3);
}

TEST(RunMatrixTest, RunIdsFollowEverySettingSeedsOnlyTheCellIdentity) {
  const auto base = CellIds(Parse(Edited()));
  for (const auto& [name, text] :
       std::vector<std::pair<std::string, std::string>>{{"budget", Edited(5, "budget = 51")},
                                                        {"windows", Edited(15, "count = 1")},
                                                        {"dataset seed", Edited(9, "seed = 4")},
                                                        {"master seed", Edited(2, "master_seed = 8")}}) {
    SCOPED_TRACE(name);
    const auto changed = CellIds(Parse(text));
    for (const auto& [key, ids] : base) {
      EXPECT_NE(changed.at(key).second, ids.second);
      EXPECT_EQ(changed.at(key).first == ids.first, name != "master seed");
    }
  }
}

TEST(ExperimentTest, SegmentsShiftedUnitsAndBlocksParse) {
  const Experiment e = Parse(EditedLines(
      {{15, "count = 1"},
       {10, "units = 4\nshifted_units = 2"},
       {19,
        "test_units = [3, 4]\n[[split]]\nlabel = \"corner\"\n"
        "block = \"Robustness to a shifted corner\"\ntrain_units = [1, 2]\n"
        "test_units = [5, 6]"}},
      "[segments]\ntrain = 0.3\nvalidation = 0.3\ntrain_windows_per_unit = 3\nvalidation_windows_per_unit = 2\n"));
  EXPECT_EQ(e.dataset.units, 4);
  EXPECT_EQ(e.dataset.shifted_units, 2);
  EXPECT_EQ(e.dataset.total_units(), 6);
  ASSERT_EQ(e.splits.size(), 2u);
  EXPECT_EQ(e.splits[0].block, "");
  EXPECT_EQ(e.splits[1].block, "Robustness to a shifted corner");
  EXPECT_EQ(e.splits[1].test_units, (std::vector<int>{5, 6}));
  EXPECT_DOUBLE_EQ(e.segments.record.train, 0.3);
  EXPECT_DOUBLE_EQ(e.segments.record.validation, 0.3);
  EXPECT_EQ(e.segments.train_windows_per_unit, 3);
  EXPECT_EQ(e.segments.validation_windows_per_unit, 2);
  // The scored segment of a 40,000-sample record starts at sample 24,000.
  EXPECT_EQ(e.segments.record.Scored(40000).begin, 24000u);
  // Without [segments] the record is not cut and the learning methods get the defaults.
  const Experiment plain = Parse(Edited());
  EXPECT_FALSE(plain.segments.record.segmented());
  EXPECT_EQ(plain.segments.train_windows_per_unit, 256);
  // A unit past the nominal ones is refused without shifted_units.
  EXPECT_NE(ErrorOf(Edited(19, "test_units = [5]")).find("unit 5 is not in the dataset (units 1..4)"),
            std::string::npos);
}

TEST(RunMatrixTest, RunIdsFollowTheSegmentsAndTheShiftedUnits) {
  const std::string segments = "[segments]\ntrain = 0.3\nvalidation = 0.3\ntrain_windows_per_unit = 3\n";
  const std::string one_window = "count = 1";  // the scored segment holds one window at stride 10,000
  const auto base = CellIds(Parse(Edited(15, one_window, segments)));
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"no segments", Edited(15, one_window)},
           {"validation windows", Edited(15, one_window, segments + "validation_windows_per_unit = 2\n")},
           {"fractions",
            Edited(15, one_window, "[segments]\ntrain = 0.33\nvalidation = 0.3\ntrain_windows_per_unit = 3\n")},
           {"shifted units", EditedLines({{15, one_window}, {10, "units = 4\nshifted_units = 1"}}, segments)}}) {
    SCOPED_TRACE(name);
    const auto changed = CellIds(Parse(text));
    for (const auto& [key, ids] : base) {
      EXPECT_NE(changed.at(key).second, ids.second);
      EXPECT_EQ(changed.at(key).first, ids.first);  // the seed is the cell's, not the layout's
    }
  }
}

// Pinned: a change here means every stored result's run_id (and seed) changed. Only change
// them on purpose, with a new identity tag in run_matrix.cpp. Cell 0's values were computed
// independently with Python's hashlib and json from the recipe in docs/experiments.md.
TEST(RunMatrixTest, PinnedRunIdsAndSeeds) {
  const std::vector<RunCell> cells = BuildRunMatrix(Parse(Edited()));
  ASSERT_EQ(cells[0].row.label, "PSO");
  EXPECT_EQ(cells[0].seed, 2244351071645390146u);
  EXPECT_EQ(cells[0].run_id, "fe9ef1fe8fbcc72a");
  ASSERT_EQ(cells[11].row.label, "NLopt/BOBYQA");
  ASSERT_EQ(cells[11].equalizer, "ctle-dfe4");
  EXPECT_EQ(cells[11].seed, 3390149635184607191u);
  EXPECT_EQ(cells[11].run_id, "2c1cd5489abf25ab");
}

TEST(RunMatrixTest, ShardsPartitionTheMatrix) {
  const std::vector<RunCell> cells = BuildRunMatrix(Parse(Edited()));
  for (int n = 1; n <= 13; ++n) {
    std::vector<int> taken(cells.size(), 0);
    for (int k = 1; k <= n; ++k) {
      for (const RunCell& cell : CellsOfShard(cells, ShardSpec::Parse(std::to_string(k) + "/" + std::to_string(n)))) {
        EXPECT_EQ(static_cast<int>(cell.index % n), k - 1);
        ++taken[cell.index];
      }
    }
    EXPECT_EQ(std::count(taken.begin(), taken.end(), 1), static_cast<long>(cells.size())) << "n = " << n;
  }
}

TEST(RunMatrixTest, ShardSpecsAreRefusedClearly) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"3/2", "--shard: 3/2: k must be between 1 and n = 2"},
      {"0/2", "--shard: 0/2: k must be between 1 and n = 2"},
      {"1/0", "--shard: 1/0: n must be at least 1"},
      {"a/b", "--shard: 'a/b' is not k/n (two whole numbers with 1 <= k <= n, e.g. 2/4)"},
      {"2", "--shard: '2' is not k/n (two whole numbers with 1 <= k <= n, e.g. 2/4)"},
      {"-1/2", "--shard: '-1/2' is not k/n (two whole numbers with 1 <= k <= n, e.g. 2/4)"},
      {"1/2/3", "--shard: '1/2/3' is not k/n (two whole numbers with 1 <= k <= n, e.g. 2/4)"},
      {"1/", "--shard: '1/' is not k/n (two whole numbers with 1 <= k <= n, e.g. 2/4)"},
      {"99999999999/2", "--shard: '99999999999/2' is not k/n (two whole numbers with 1 <= k <= n, e.g. 2/4)"},
  };
  for (const auto& [text, message] : cases) {
    try {
      ShardSpec::Parse(text);
      ADD_FAILURE() << text << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
  }
  const ShardSpec shard = ShardSpec::Parse("2/4");
  EXPECT_EQ(shard.index, 2);
  EXPECT_EQ(shard.count, 4);
  EXPECT_EQ(shard.ToString(), "2/4");
}

TEST(RunMatrixTest, RenderedMatrixShowsEveryCell) {
  const Experiment e = Parse(Edited(0, "", "[[method]]\nplugin = \"drib_a2c\"\nlabel = \"DR-IB-A2C\"\n"));
  const std::vector<RunCell> cells = BuildRunMatrix(e);
  const std::string table = RenderRunMatrix(e, cells, ShardSpec::Parse("1/2"));
  std::istringstream lines(table);
  std::vector<std::string> all;
  for (std::string line; std::getline(lines, line);) all.push_back(line);
  const auto header =
      std::find_if(all.begin(), all.end(), [](const std::string& l) { return l.rfind("cell  run_id", 0) == 0; });
  ASSERT_NE(header, all.end()) << table;
  for (const char* column : {"run_id", "method", "variant", "equalizer", "rep", "seed", "shard", "status"})
    EXPECT_NE(header->find(column), std::string::npos) << column;
  ASSERT_EQ(static_cast<std::size_t>(all.end() - header - 1), cells.size()) << table;
  for (const RunCell& cell : cells) {
    const std::string& line = *(header + 1 + static_cast<long>(cell.index));
    EXPECT_NE(line.find(cell.run_id), std::string::npos);
    EXPECT_NE(line.find(std::to_string(cell.seed)), std::string::npos);
    const char* status = cell.plugin_missing   ? "missing plugin 'drib_a2c'"
                         : cell.index % 2 == 0 ? "run"
                                               : "other shard";
    EXPECT_NE(line.find(status), std::string::npos) << line;
  }
  EXPECT_NE(table.find("cells: 16; shard 1/2 runs 6"), std::string::npos) << table;
  EXPECT_NE(table.find("missing plugin: 'drib_a2c' (method 'DR-IB-A2C', line 31)"), std::string::npos) << table;
}

}  // namespace
}  // namespace eqbench::experiments
