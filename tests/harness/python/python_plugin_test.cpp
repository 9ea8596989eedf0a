// The plugin `python` through `eqbench run`: both protocols and fit, the guarantees of a C++
// plugin (the budget, seeds from the cell identity, a Python exception or crash a failed trial
// with the traceback's last line, the timeout and the memory limit, the script's SHA-256 in the
// trial's code identity), and the shipped examples (docs/examples/python) at tiny scale.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <fmt/format.h>

#include "../cli_run.hpp"
#include "../runner/tiny_dataset.hpp"
#include "eqbench/datasets/dataset.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench {
namespace {

namespace fs = std::filesystem;
using runner::testing::FreshTempDir;
using runner::testing::TinyDataset;
using testing::CliResult;

// An experiment on the tiny dataset: `windows` windows of test unit 2, fit on unit 1, budget 40;
// the baseline is the first row. `tables`: more tables, as written.
std::string ExperimentText(const std::string& methods, int repetitions = 1, int windows = 2,
                           const std::string& tables = "") {
  const std::size_t label = methods.find("label = \"") + 9;
  return runner::testing::TinyExperimentFile("python-plugin")
      .Seed(11)
      .Repetitions(repetitions)
      .Budget(40)
      .Baseline(methods.substr(label, methods.find('"', label) - label))
      .Windows(windows)
      .Table(tables)
      .Methods(methods)
      .Text();
}

// A [[method]] of plugin python running class `cls` of `script` (relative to the experiment).
std::string Row(const std::string& label, const std::string& script, const std::string& cls,
                const std::string& args = "{}") {
  return fmt::format(
      "\n[[method]]\nplugin = \"python\"\nlabel = \"{}\"\noptions = {{ script = \"{}\", class = \"{}\", "
      "args = '{}' }}\n",
      label, script, cls, args);
}

class PythonPluginTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { dir_ = new fs::path(FreshTempDir("eqbench-python-plugin")); }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }

  static void Write(const std::string& name, const std::string& text) { std::ofstream(*dir_ / name) << text; }
  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }

  // Runs `methods` (the experiment written as `name`.toml) into `name`; the trials by label.
  static std::map<std::string, store::TrialRecord> RunRows(const std::string& name, const std::string& methods,
                                                           const std::string& flags = "", int repetitions = 1,
                                                           int windows = 2, const std::string& tables = "") {
    Write(name + ".toml", ExperimentText(methods, repetitions, windows, tables));
    last_ = testing::RunCommand(
        fmt::format("EQBENCH_PLUGIN_PATH= {} run {} --out {} {}", EQBENCH_CLI, Path(name + ".toml"), Path(name), flags),
        *dir_);
    EXPECT_EQ(last_.status, 0) << last_.err;
    return Trials(name);
  }

  static std::map<std::string, store::TrialRecord> Trials(const std::string& name) {
    std::map<std::string, store::TrialRecord> by_label;
    const store::Store store = store::Store::Open(*dir_ / name / "results.db", store::OpenMode::kReadOnly);
    for (store::TrialRecord& t : store.Trials()) by_label[t.method_label + "#" + std::to_string(t.repetition)] = t;
    return by_label;
  }

  static std::vector<store::WindowRecord> Windows(const std::string& name, const store::TrialRecord& trial) {
    return store::Store::Open(*dir_ / name / "results.db", store::OpenMode::kReadOnly).WindowResults(trial.run_id);
  }

  // What a trial's windows answered and scored, without their times.
  static std::vector<std::tuple<int, std::int64_t, std::vector<double>, double, std::int64_t>> Answers(
      const std::string& name, const store::TrialRecord& trial) {
    std::vector<std::tuple<int, std::int64_t, std::vector<double>, double, std::int64_t>> answers;
    for (const store::WindowRecord& w : Windows(name, trial))
      answers.emplace_back(w.unit, w.offset, w.params, w.equalized_area_mv_ps, w.evaluations);
    return answers;
  }

  static fs::path* dir_;
  static CliResult last_;
};

fs::path* PythonPluginTest::dir_ = nullptr;
CliResult PythonPluginTest::last_;

// The shipped random search and a greedy script that ignores the budget.
constexpr const char* kGreedy = R"(import numpy as np
class Greedy:
    def optimize(self, objective, budget, rng):
        while True:  # asks for twice the budget: the objective stops answering
            values = objective(rng.uniform(size=(2 * budget, objective.dim)))
            if len(values) == 0:
                return np.full(objective.dim, 0.25)
)";

TEST_F(PythonPluginTest, BothProtocolsAnswerWithinTheBudgetAndTheSameSeedGivesTheSameResults) {
  const std::string examples = std::string(EQBENCH_SOURCE_DIR) + "/docs/examples/python/";
  Write("greedy.py", kGreedy);
  const std::string rows =
      Row("Random", examples + "random_search.py", "RandomSearch", R"({"batch": 16})") +
      Row("Optuna", examples + "optuna_tpe.py", "OptunaTpe", R"({"max_evaluations": 12, "batch": 3})") +
      Row("Greedy", "greedy.py", "Greedy");
  const auto first = RunRows("protocols", rows, "", 2);
  ASSERT_EQ(first.size(), 6u);
  for (const auto& [label, t] : first) {
    EXPECT_EQ(t.status, store::TrialStatus::kOk) << label << ": " << t.error;
    const std::vector<store::WindowRecord> windows = Windows("protocols", t);
    ASSERT_EQ(windows.size(), 2u) << label;
    for (const store::WindowRecord& w : windows) {
      EXPECT_EQ(w.params.size(), 4u);
      EXPECT_EQ(w.evaluations, label.starts_with("Optuna") ? 12 : 40) << label;
      if (label.starts_with("Greedy")) {
        EXPECT_EQ(w.params, std::vector<double>(4, 0.25));
      }
      if (label.starts_with("Random")) {
        EXPECT_GT(*w.improvement_percent, 0.0) << label;
      }
    }
  }
  // Another seed gives other answers; a second run of the same cells the same ones.
  EXPECT_NE(Windows("protocols", first.at("Random#1"))[0].params, Windows("protocols", first.at("Random#2"))[0].params);
  EXPECT_NE(Windows("protocols", first.at("Optuna#1"))[0].params, Windows("protocols", first.at("Optuna#2"))[0].params);
  const auto second = RunRows("protocols-again", rows, "", 2);
  for (const auto& [label, t] : first) {
    EXPECT_EQ(second.at(label).run_id, t.run_id);
    EXPECT_EQ(Answers("protocols-again", second.at(label)), Answers("protocols", t)) << label;
  }
}

TEST_F(PythonPluginTest, FitSeesTheTrainingAndValidationWindowsAndRecordsItsCurve) {
  // Unit 1's 40,000 samples: 3 training windows in the first half, 1 validation window in the
  // next quarter, the scored window in the last.
  const std::string segments =
      "[segments]\ntrain = 0.5\nvalidation = 0.25\ntrain_windows_per_unit = 3\nvalidation_windows_per_unit = 1\n";
  // The script imports eqbench (the build tree's, which the plugin puts on sys.path): the windows
  // the harness gives it are those Dataset.segment_windows places.
  Write("learner.py", R"(import numpy as np
import eqbench
class Learner:
    def __init__(self, data):
        self.data = eqbench.Dataset(data)
    def windows(self, unit, segment, count, stride=1):
        return [self.data.window(unit, int(o)) for o in self.data.segment_windows(
            unit, segment, train=0.5, validation=0.25, count=count, stride=stride)]
    def fit(self, training):
        assert (training.units, training.windows, training.validation_windows) == (1, 3, 1)
        seen, windows = [], []
        for step in range(5):
            task = training.sample_task()
            seen.append(task.objective(np.full(task.objective.dim, 0.5))[0])
            windows.append(np.array(task.window))
            training.record("raw_area", step, seen[-1])
        assert task.window.shape == (10000,) and task.input.shape == (10000,) and task.state.shape == (0,)
        pool = self.windows(1, "training", 3)
        assert all(any(np.array_equal(w, p) for p in pool) for w in windows)
        validation = np.array(training.validation_task(0).window)
        assert np.array_equal(validation, training.validation_task(0).window)  # the same window for an index
        assert np.array_equal(validation, self.windows(1, "validation", 1)[0])
        assert not any(np.array_equal(validation, w) for w in windows)
        try:
            training.validation_task(1)
        except IndexError as e:
            assert "has 1 validation windows" in str(e)
        else:
            raise AssertionError("validation_task(1) of 1 window")
        self.taps = np.full(4, 0.5 + 0.01 * training.units)
    def optimize(self, objective, budget, rng, task):
        assert task.dt_ps == 10.0 and task.window.dtype == np.float32
        assert np.array_equal(task.window, self.windows(2, "scored", 1, stride=10000)[0])
        return self.taps
)");
  const std::string data = fmt::format(R"({{"data": "{}"}})", TinyDataset().dir().string());
  const auto trials = RunRows("fit", Row("Learner", "learner.py", "Learner", data), "", 1, 1, segments);
  const store::TrialRecord& t = trials.at("Learner#1");
  ASSERT_EQ(t.status, store::TrialStatus::kOk) << t.error;
  EXPECT_EQ(t.evaluations, 5) << "a trial counts its Fit's evaluations (5 here) and the scored windows' (none)";
  EXPECT_GE(t.training_windows, 1);
  EXPECT_LE(t.training_windows, 3) << "distinct training windows drawn of the 3";
  for (const store::WindowRecord& w : Windows("fit", t)) EXPECT_EQ(w.params, std::vector<double>(4, 0.51));
  const std::vector<store::CurvePoint> curve =
      store::Store::Open(*dir_ / "fit" / "results.db", store::OpenMode::kReadOnly).TrainingCurve(t.run_id);
  std::size_t raw_area_points = 0;
  for (const store::CurvePoint& point : curve) raw_area_points += point.metric == "raw_area";
  EXPECT_EQ(raw_area_points, 5u);
}

TEST_F(PythonPluginTest, PythonFailuresAndCrashesAreFailedTrialsNamingWhy) {
  Write("faults.py", R"(import ctypes, os, time
import numpy as np
class Divide:
    def optimize(self, objective, budget, rng):
        return 1 / 0
class Exit:
    def optimize(self, objective, budget, rng):
        os._exit(3)
class Segfault:
    def optimize(self, objective, budget, rng):
        ctypes.string_at(0)
class Sleep:
    def optimize(self, objective, budget, rng):
        time.sleep(60)
class Hog:
    def optimize(self, objective, budget, rng):
        block = np.ones(600 * 2**20, dtype=np.uint8)
        return np.full(objective.dim, 0.5 + 0 * block[-1])
class Keeper:
    kept = None
    def optimize(self, objective, budget, rng):
        if Keeper.kept is not None:
            Keeper.kept(np.full(objective.dim, 0.5))  # the previous window's objective
        Keeper.kept = objective
        return np.full(objective.dim, 0.5)
class Outside:
    def optimize(self, objective, budget, rng):
        return [0.5, 0.5, 0.5, 2.0]
class Nothing:
    pass
class BadArgs:
    def __init__(self, batch):
        pass
    def optimize(self, objective, budget, rng):
        return [0.5] * 4
)");
  Write("broken.py", "def broken(:\n");
  std::string rows;
  for (const char* cls : {"Divide", "Exit", "Segfault", "Sleep", "Hog", "Keeper", "Outside", "Nothing", "Missing"})
    rows += Row(cls, "faults.py", cls);
  rows += Row("BadArgs", "faults.py", "BadArgs", R"({"size": 3})") + Row("Broken", "broken.py", "Broken");
  // 20 s: long enough for Python and numpy to start on a loaded machine (5 s was not), short of Sleep's 60.
  const auto trials = RunRows("faults", rows, "--jobs 2 --timeout-s 20 --memory-limit-mb 256");
  EXPECT_NE(last_.out.find("0 ok, 11 failed"), std::string::npos) << last_.out;
  const std::map<std::string, std::string> reasons = {
      {"Divide", "the optimizer failed: exception: ZeroDivisionError: division by zero"},
      {"Exit", "the plugin exited with status 3 before answering"},
      {"Segfault", "the worker was killed by signal 11 (Segmentation fault) before answering"},
      {"Sleep", "worker timed out after 20 s"},
      {"Hog", "256 MiB"},
      {"Keeper", "RuntimeError: this objective belongs to a window that is done"},
      {"Outside", "returned parameter 3 = 2 outside [0, 1]"},
      {"Nothing",
       "has neither optimize(objective, budget, rng) nor start(dim, budget, rng), ask() and tell(points, values)"},
      {"Missing", "faults.py defines no class 'Missing'"},
      {"BadArgs", "TypeError: BadArgs.__init__() got an unexpected keyword argument 'size'"},
      {"Broken", "SyntaxError"}};
  for (const auto& [label, reason] : reasons) {
    const store::TrialRecord& t = trials.at(label + "#1");
    EXPECT_EQ(t.status, store::TrialStatus::kFailed) << label;
    EXPECT_NE(t.error.find(reason), std::string::npos) << label << ": " << t.error;
    EXPECT_EQ(t.error.find('\n'), std::string::npos) << label;
  }
  // The whole traceback is in the failed trial's log.
  const std::string log = testing::Slurp(*dir_ / "faults" / "work" / (trials.at("Divide#1").run_id + ".log"));
  EXPECT_NE(log.find("Traceback (most recent call last)"), std::string::npos) << log;
  EXPECT_NE(log.find("return 1 / 0"), std::string::npos) << log;
}

TEST_F(PythonPluginTest, TheScriptIsPartOfTheCellsCode) {
  Write("search.py", kGreedy);
  const auto trials = RunRows("identity", Row("Greedy", "search.py", "Greedy"));
  const store::TrialRecord& t = trials.at("Greedy#1");
  ASSERT_EQ(t.status, store::TrialStatus::kOk) << t.error;
  const std::string sha = Sha256OfFile(*dir_ / "search.py");
  EXPECT_EQ(t.code.option_files_sha256, (std::map<std::string, std::string>{{"script", sha}}));
  EXPECT_EQ(t.options_json, R"({"args":"{}","class":"Greedy","script":"search.py"})");

  std::ofstream(*dir_ / "search.py", std::ios::app) << "# edited\n";
  const CliResult refused = testing::RunCommand(
      fmt::format("EQBENCH_PLUGIN_PATH= {} run {} --out {}", EQBENCH_CLI, Path("identity.toml"), Path("identity")),
      *dir_);
  EXPECT_EQ(refused.status, 2) << refused.err;
  EXPECT_NE(refused.err.find(fmt::format("computed by another file of option 'script' (sha256 {}, now {})",
                                         sha.substr(0, 12), Sha256OfFile(*dir_ / "search.py").substr(0, 12))),
            std::string::npos)
      << refused.err;
  // A script that is missing is refused before any trial, at the experiment's line and key.
  Write("missing.toml", ExperimentText(Row("Gone", "gone.py", "Gone")));
  const CliResult gone = testing::RunCommand(
      fmt::format("EQBENCH_PLUGIN_PATH= {} run {} --out {}", EQBENCH_CLI, Path("missing.toml"), Path("missing")),
      *dir_);
  testing::ExpectOneLineUsageError(gone, "run missing.toml", "method[1].options.script: cannot read the file");
}

TEST_F(PythonPluginTest, TheShippedExamplesRunAsRowsBesidePso) {
  const std::string experiment = std::string(EQBENCH_SOURCE_DIR) + "/docs/examples/python/python_rows.toml";
  const CliResult r = testing::RunCommand(
      fmt::format("EQBENCH_PLUGIN_PATH= {} run {} --out {} --jobs 2", EQBENCH_CLI, experiment, Path("examples")),
      *dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto trials = Trials("examples");
  ASSERT_EQ(trials.size(), 3u);
  for (const auto& [label, t] : trials) {
    EXPECT_EQ(t.status, store::TrialStatus::kOk) << label << ": " << t.error;
    if (t.plugin == "python") {
      EXPECT_EQ(t.code.option_files_sha256.size(), 1u) << label;
    }
    for (const store::WindowRecord& w : Windows("examples", t)) EXPECT_GT(*w.improvement_percent, 0.0) << label;
  }
  const CliResult report = testing::RunCommand(
      fmt::format("{} report {} --out {} --no-plots", EQBENCH_CLI, Path("examples"), Path("examples-report")), *dir_);
  ASSERT_EQ(report.status, 0) << report.err;
}

}  // namespace
}  // namespace eqbench
