// eqbench run | status | merge end to end, with test-only plugins: faults become failed trials,
// and a run killed, interrupted, sharded or run with two jobs stores the same results as one
// uninterrupted run.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "../cli_run.hpp"
#include "eqbench/datasets/dataset.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/runner/runner.hpp"
#include "eqbench/store/store.hpp"
#include "tiny_dataset.hpp"

extern char** environ;

namespace eqbench::runner {
namespace {

namespace fs = std::filesystem;
using testing::FreshTempDir;
using testing::TinyExperimentFile;

using eqbench::testing::CliResult;
using eqbench::testing::Slurp;

// An experiment on the shared tiny dataset: 2 windows of test unit 2 per trial, budget 20.
eqbench::testing::ExperimentFile Experiment(const std::string& name, int repetitions, const std::string& methods) {
  return TinyExperimentFile(name)
      .Seed(7)
      .Repetitions(repetitions)
      .Budget(20)
      .Baseline("Search")
      .Windows(2)
      .EyeObjective()
      .Methods(methods);
}

std::string ExperimentText(const std::string& name, int repetitions, const std::string& methods) {
  return Experiment(name, repetitions, methods).Text();
}

constexpr const char* kSearch = R"(
[[method]]
plugin = "runner_search"
label = "Search"
)";

// Six cells of about 0.3 s each (two answers of 150 ms): long enough to interrupt a run.
constexpr const char* kSlowSearch = R"(
[[method]]
plugin = "runner_search"
label = "Search"
options = { delay_ms = 150 }
)";

class RunTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(FreshTempDir("eqbench-run-test"));
    Write("slow.toml", ExperimentText("slow", 6, kSlowSearch));
    reference_ = new std::string();
    const CliResult r = Run("run " + Path("slow.toml") + " --out " + Path("reference"));
    ASSERT_EQ(r.status, 0) << r.err;
    *reference_ = StoredResults(*dir_ / "reference");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete reference_;
  }

  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }
  static void Write(const std::string& name, const std::string& text) { std::ofstream(*dir_ / name) << text; }

  // `plugins`: another plugin folder, before the test plugins'; `eqbench`: the program to run.
  static std::string Command(const std::string& args, const fs::path& plugins = {},
                             const fs::path& eqbench = EQBENCH_CLI) {
    const std::string path = plugins.empty() ? std::string(EQBENCH_RUNNER_TEST_PLUGIN_DIR)
                                             : plugins.string() + ":" + EQBENCH_RUNNER_TEST_PLUGIN_DIR;
    return fmt::format("EQBENCH_PLUGIN_PATH='{}' exec {} {}", path, eqbench.string(), args);
  }

  static CliResult Run(const std::string& args) { return eqbench::testing::RunCommand(Command(args), *dir_); }
  static CliResult RunWith(const std::string& args, const fs::path& plugins, const fs::path& eqbench = EQBENCH_CLI) {
    return eqbench::testing::RunCommand(Command(args, plugins, eqbench), *dir_);
  }

  static std::vector<std::string> Lines(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }

  static std::map<std::string, store::TrialRecord> TrialsByRunId(const fs::path& dir) {
    const store::Store store = store::Store::Open(dir / "results.db", store::OpenMode::kReadOnly);
    std::map<std::string, store::TrialRecord> trials;
    for (store::TrialRecord& t : store.Trials()) trials.emplace(t.run_id, std::move(t));
    return trials;
  }

  // Starts the CLI without waiting (the shell execs it: the pid is eqbench's).
  static pid_t Start(const std::string& args) {
    const std::string command = Command(args) + " >/dev/null 2>" + Path("background-stderr.txt");
    const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
    pid_t pid = -1;
    EXPECT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char* const*>(argv), environ), 0);
    return pid;
  }

  static int Wait(pid_t pid) {
    int raw = 0;
    waitpid(pid, &raw, 0);
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  }

  // Waits until the run in `dir` has stored a trial with `status`.
  // Waits until the trials the run in `dir` has stored satisfy `ready`.
  static bool WaitForTrials(const fs::path& dir,
                            const std::function<bool(const std::vector<store::TrialRecord>&)>& ready) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < deadline) {
      try {
        const store::Store store = store::Store::Open(dir / "results.db", store::OpenMode::kReadOnly);
        if (ready(store.Trials())) return true;
      } catch (const InputError&) {  // not created yet, or still empty
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  // Waits until the run in `dir` has stored a trial with `status`.
  static bool WaitForTrial(const fs::path& dir, store::TrialStatus status) {
    return WaitForTrials(dir, [&](const std::vector<store::TrialRecord>& trials) {
      return std::any_of(trials.begin(), trials.end(), [&](const store::TrialRecord& t) { return t.status == status; });
    });
  }

  // Everything stored that must not depend on how the run went: timings and dates left out.
  static std::string StoredResults(const fs::path& dir) {
    const store::Store store = store::Store::Open(dir / "results.db", store::OpenMode::kReadOnly);
    nlohmann::json trials = nlohmann::json::array();
    for (const store::TrialRecord& t : store.Trials()) {
      nlohmann::json windows = nlohmann::json::array();
      for (const store::WindowRecord& w : store.WindowResults(t.run_id))
        windows.push_back({w.unit, w.offset, w.raw_area_mv_ps, w.equalized_area_mv_ps,
                           w.improvement_percent.value_or(-1e300), w.raw_mask_pass, w.equalized_mask_pass, w.params,
                           w.evaluations});
      trials.push_back({t.run_id, t.method_label, t.plugin, t.options_json, t.equalizer, t.repetition, t.seed,
                        std::string(store::ToString(t.status)), t.error, t.evaluations, windows});
    }
    return trials.dump(1);
  }

  static fs::path* dir_;
  static std::string* reference_;
};

fs::path* RunTest::dir_ = nullptr;
std::string* RunTest::reference_ = nullptr;

TEST_F(RunTest, ReferenceRunStoresEveryCell) {
  const nlohmann::json trials = nlohmann::json::parse(*reference_);
  ASSERT_EQ(trials.size(), 6u);
  for (const auto& t : trials) {
    EXPECT_EQ(t[7], "ok") << t;
    EXPECT_EQ(t[10].size(), 2u);
    EXPECT_EQ(t[9], 40);
  }
}

TEST_F(RunTest, FaultsBecomeFailedTrialsAndTheRunGoesOn) {
  std::string methods = kSearch;
  for (const char* fault : {"segfault", "hang", "throw", "nan", "exit0", "exit3", "exit255", "sigkill"})
    methods += fmt::format("\n[[method]]\nplugin = \"runner_{0}\"\nlabel = \"{0}\"\n", fault);
  Write("faults.toml", ExperimentText("faults", 1, methods));
  const CliResult r = Run("run " + Path("faults.toml") + " --out " + Path("faults") + " --jobs 2 --timeout-s 3");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("1 ok, 8 failed"), std::string::npos) << r.out;

  const store::Store store = store::Store::Open(*dir_ / "faults" / "results.db", store::OpenMode::kReadOnly);
  std::map<std::string, store::TrialRecord> by_label;
  for (const store::TrialRecord& t : store.Trials()) by_label[t.method_label] = t;
  ASSERT_EQ(by_label.size(), 9u);
  EXPECT_EQ(by_label["Search"].status, store::TrialStatus::kOk);
  EXPECT_EQ(store.WindowResults(by_label["Search"].run_id).size(), 2u);
  // Whatever status the plugin's process ends with, 3 (the worker's own "could not run") and 0
  // included, a trial without an answer is the plugin's failure, never the harness's.
  const std::map<std::string, std::string> reasons = {
      {"segfault", "the worker was killed by signal 11 (Segmentation fault) before answering"},
      {"hang", "worker timed out after 3 s"},
      {"throw", "deliberate failure of the test plugin"},
      {"nan", "nan"},
      {"exit0", "the plugin exited with status 0 before answering"},
      {"exit3", "the plugin exited with status 3 before answering"},
      {"exit255", "the plugin exited with status 255 before answering"},
      {"sigkill", "the worker was killed by signal 9 (Killed) before answering"}};
  for (const auto& [label, reason] : reasons) {
    const store::TrialRecord& t = by_label[label];
    EXPECT_EQ(t.status, store::TrialStatus::kFailed) << label;
    EXPECT_NE(t.error.find(reason), std::string::npos) << label << ": " << t.error;
    EXPECT_TRUE(store.WindowResults(t.run_id).empty()) << label;
  }

  const CliResult status = Run("status " + Path("faults"));
  ASSERT_EQ(status.status, 0) << status.err;
  EXPECT_NE(status.out.find("total"), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("killed by signal 11"), std::string::npos) << status.out;

  // Failed trials are results: a second run skips every cell.
  const CliResult again = Run("run " + Path("faults.toml") + " --out " + Path("faults") + " --timeout-s 3");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.out.find("9 already finished, 0 ok, 0 failed"), std::string::npos) << again.out;
}

TEST_F(RunTest, KilledRunResumesToTheSameResults) {
  const fs::path out = *dir_ / "killed";
  const pid_t pid = Start("run " + Path("slow.toml") + " --out " + out.string());
  ASSERT_TRUE(WaitForTrial(out, store::TrialStatus::kOk));
  kill(pid, SIGKILL);
  EXPECT_EQ(Wait(pid), 128 + SIGKILL);
  {
    const store::Store store = store::Store::Open(out / "results.db", store::OpenMode::kReadOnly);
    EXPECT_LT(store.FinishedRunIds().size(), 6u) << "the run finished before the kill: the test proves nothing";
  }
  // What a killed run can leave in its work folder (a result half-written by its worker too).
  const std::vector<fs::path> leftovers = {out / "work" / "0123456789abcdef.request.json",
                                           out / "work" / "0123456789abcdef.result.json",
                                           out / "work" / "0123456789abcdef.result.json.tmp-42"};
  for (const fs::path& file : leftovers) std::ofstream(file) << "{";
  std::ofstream(out / "work" / "0123456789abcdef.log") << "what the plugin said\n";
  // The kernel released the killed run's lock: the resume takes it at once.
  const CliResult resumed = Run("run " + Path("slow.toml") + " --out " + out.string());
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("resuming"), std::string::npos) << resumed.err;
  EXPECT_EQ(StoredResults(out), *reference_);
  for (const fs::path& file : leftovers) EXPECT_FALSE(fs::exists(file)) << file;
  EXPECT_TRUE(fs::exists(out / "work" / "0123456789abcdef.log")) << "logs are kept";
}

TEST_F(RunTest, OneWriterPerRunFolderWhileReadersGoOn) {
  const fs::path out = *dir_ / "locked";
  const pid_t pid = Start("run " + Path("slow.toml") + " --out " + out.string());
  ASSERT_TRUE(WaitForTrial(out, store::TrialStatus::kIncomplete));
  const std::string holder = fmt::format("is in use by another eqbench run or merge (pid {})", pid);

  // A second writer, run or merge, is refused at once, naming the folder and the holder.
  const auto start = std::chrono::steady_clock::now();
  const std::string second = "run " + Path("slow.toml") + " --out " + out.string();
  eqbench::testing::ExpectOneLineUsageError(Run(second), second, out.string() + ": " + holder);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  const std::string merge = "merge " + Path("reference") + " --out " + out.string();
  eqbench::testing::ExpectOneLineUsageError(Run(merge), merge, holder);

  // Readers work meanwhile.
  const CliResult status = Run("status " + out.string());
  EXPECT_EQ(status.status, 0) << status.err;
  const CliResult report = Run("report " + out.string() + " --no-plots --format json --out " + Path("locked-tables"));
  EXPECT_EQ(report.status, 0) << report.err;

  // The workers do not inherit the lock file: after a SIGKILL of the run nothing would hold it.
  const auto lock_fds = [&](pid_t process) {
    std::size_t count = 0;
    std::error_code error;
    for (const fs::directory_entry& fd : fs::directory_iterator(fmt::format("/proc/{}/fd", process), error))
      if (fs::read_symlink(fd.path(), error) == out / "eqbench.lock") ++count;
    return count;
  };
  EXPECT_EQ(lock_fds(pid), 1u);
  std::size_t workers = 0;
  for (int attempt = 0; attempt < 200 && workers == 0; ++attempt) {
    std::istringstream children(Slurp(fmt::format("/proc/{0}/task/{0}/children", pid)));
    for (pid_t child; children >> child; ++workers) EXPECT_EQ(lock_fds(child), 0u) << "worker " << child;
    if (workers == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_GE(workers, 1u) << "no worker seen: the test proves nothing";

  EXPECT_EQ(Wait(pid), 0);
  EXPECT_EQ(StoredResults(out), *reference_);
}

TEST_F(RunTest, InterruptedRunMarksCellsIncompleteAndResumes) {
  const fs::path out = *dir_ / "interrupted";
  const pid_t pid = Start("run " + Path("slow.toml") + " --out " + out.string() + " --jobs 2");
  // Interrupted while cells run: one started after the first ones finished (the two cells of a
  // pair end together, and between them and the next pair nothing runs).
  ASSERT_TRUE(WaitForTrials(out, [](const std::vector<store::TrialRecord>& trials) {
    store::Timestamp last_finish{};
    for (const store::TrialRecord& t : trials)
      if (t.status == store::TrialStatus::kOk) last_finish = std::max(last_finish, *t.finished_at);
    return last_finish != store::Timestamp{} &&
           std::any_of(trials.begin(), trials.end(), [&](const store::TrialRecord& t) {
             return t.status == store::TrialStatus::kIncomplete && t.started_at >= last_finish;
           });
  }));
  kill(pid, SIGINT);
  EXPECT_EQ(Wait(pid), 128 + SIGINT);
  {
    const store::Store store = store::Store::Open(out / "results.db", store::OpenMode::kReadOnly);
    std::size_t incomplete = 0;
    for (const store::TrialRecord& t : store.Trials()) {
      if (t.status != store::TrialStatus::kIncomplete) continue;
      ++incomplete;
      EXPECT_EQ(t.error, "interrupted by SIGINT");
    }
    EXPECT_GE(incomplete, 1u);
  }
  const CliResult status = Run("status " + out.string());
  EXPECT_NE(status.out.find("incomplete"), std::string::npos) << status.out;
  const CliResult resumed = Run("run " + Path("slow.toml") + " --out " + out.string());
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_EQ(StoredResults(out), *reference_);
}

TEST_F(RunTest, TwoJobsStoreWhatOneJobStores) {
  const CliResult r = Run("run " + Path("slow.toml") + " --out " + Path("two-jobs") + " --jobs 2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(StoredResults(*dir_ / "two-jobs"), *reference_);
}

TEST_F(RunTest, MergedShardsEqualTheWholeRun) {
  for (const char* shard : {"1/2", "2/2"}) {
    const std::string out = Path(std::string("shard") + shard[0]);
    const CliResult r = Run("run " + Path("slow.toml") + " --out " + out + " --shard " + shard);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("3 ok"), std::string::npos) << r.out;
  }
  const CliResult status = Run("status " + Path("shard1"));
  EXPECT_NE(status.out.find("shards: 1/2"), std::string::npos) << status.out;
  const CliResult merged = Run("merge " + Path("shard1") + " " + Path("shard2") + " --out " + Path("merged"));
  ASSERT_EQ(merged.status, 0) << merged.err;
  EXPECT_EQ(StoredResults(*dir_ / "merged"), *reference_);
}

TEST_F(RunTest, APluginRebuiltWithOtherCodeIsNeverSilentlyReused) {
  // runner_rebuilt, version 1.0.0 both times: build a searches, build b answers the centre.
  const fs::path plugins = *dir_ / "rebuilt-plugins";
  const fs::path installed = plugins / "runner_rebuilt.so";
  const auto install = [&](const char* build) {
    const fs::path built = fs::path(EQBENCH_RUNNER_REBUILT_PLUGIN_DIR) / build / "runner_rebuilt.so";
    fs::create_directories(plugins);
    fs::remove(installed);  // as a linker writes it: a new file
    fs::copy_file(built, installed);
    return Sha256OfFile(built);
  };
  Write("rebuilt.toml", ExperimentText("rebuilt", 2, std::string(kSearch) + R"(
[[method]]
plugin = "runner_rebuilt"
label = "Rebuilt"
)"));
  const fs::path out = *dir_ / "rebuilt";
  const std::string run = "run " + Path("rebuilt.toml") + " --out " + out.string();
  const std::string sha_a = install("a");
  const CliResult first = RunWith(run, plugins);
  ASSERT_EQ(first.status, 0) << first.err;
  const std::map<std::string, store::TrialRecord> before = TrialsByRunId(out);
  ASSERT_EQ(before.size(), 4u);
  for (const auto& [run_id, t] : before) {
    EXPECT_EQ(t.code.plugin_version, "1.0.0") << t.method_label;
    EXPECT_EQ(t.code.eqbench_sha256.size(), 64u);
    EXPECT_TRUE(t.code.latent_backend_sha256.empty()) << "no latent model in these cells";
    if (t.method_label == "Rebuilt") {
      EXPECT_EQ(t.code.plugin_sha256, sha_a);
    }
  }
  const std::size_t sessions = store::Store::Open(out / "results.db", store::OpenMode::kReadOnly).Sessions().size();

  const std::string sha_b = install("b");
  ASSERT_NE(sha_a, sha_b);
  const CliResult refused = RunWith(run, plugins);
  EXPECT_EQ(refused.status, 2) << refused.err;
  const std::vector<std::string> lines = Lines(refused.err);
  ASSERT_EQ(lines.size(), 2u) << refused.err;
  EXPECT_EQ(lines[0], fmt::format("eqbench: error: {}: row 'Rebuilt' (plugin runner_rebuilt): 2 finished cells were "
                                  "computed by another plugin library (sha256 {}, now {})",
                                  out.string(), sha_a.substr(0, 12), sha_b.substr(0, 12)));
  EXPECT_NE(lines[1].find("--rerun-changed"), std::string::npos) << lines[1];
  // Refused before anything was written.
  EXPECT_EQ(TrialsByRunId(out), before);
  EXPECT_EQ(store::Store::Open(out / "results.db", store::OpenMode::kReadOnly).Sessions().size(), sessions);

  const CliResult rerun = RunWith(run + " --rerun-changed", plugins);
  ASSERT_EQ(rerun.status, 0) << rerun.err;
  EXPECT_NE(rerun.out.find("2 already finished, 2 ok, 0 failed, 0 missing plugin (2 rerun because their code changed)"),
            std::string::npos)
      << rerun.out;
  const store::Store store = store::Store::Open(out / "results.db", store::OpenMode::kReadOnly);
  for (const auto& [run_id, t] : TrialsByRunId(out)) {
    if (t.method_label == "Search") {
      EXPECT_EQ(t, before.at(run_id)) << "a cell whose code did not change is kept as it was";
      continue;
    }
    EXPECT_EQ(t.status, store::TrialStatus::kOk);
    EXPECT_EQ(t.code.plugin_sha256, sha_b);
    for (const store::WindowRecord& w : store.WindowResults(run_id))
      EXPECT_EQ(w.params, std::vector<double>(w.params.size(), 0.5)) << "computed by build b";
  }

  const CliResult again = RunWith(run, plugins);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.out.find("4 already finished, 0 ok"), std::string::npos) << again.out;
  const CliResult status = RunWith("status " + out.string(), plugins);
  ASSERT_EQ(status.status, 0) << status.err;
  EXPECT_NE(status.out.find("runner_rebuilt 1.0.0 " + sha_b.substr(0, 12)), std::string::npos) << status.out;
  EXPECT_EQ(status.out.find(sha_a.substr(0, 12)), std::string::npos) << status.out;
}

TEST_F(RunTest, AnEditedOptionFileIsNeverSilentlyReused) {
  // runner_file answers what its option file says; the file lies beside the experiment, which the
  // run reads from another folder than the worker's.
  fs::create_directories(*dir_ / "file-option" / "answers");
  const fs::path answer = *dir_ / "file-option" / "answers" / "answer.txt";
  std::ofstream(answer) << "0.25\n";
  std::ofstream(*dir_ / "file-option" / "file.toml") << ExperimentText("file", 2, std::string(kSearch) + R"(
[[method]]
plugin = "runner_file"
label = "File"
options = { answer_file = "answers/answer.txt" }
)");
  const fs::path out = *dir_ / "file-out";
  const std::string run = "run " + (*dir_ / "file-option" / "file.toml").string() + " --out " + out.string();
  const CliResult first = Run(run);
  ASSERT_EQ(first.status, 0) << first.err;
  const std::string sha_first = Sha256OfFile(answer);
  const std::map<std::string, store::TrialRecord> before = TrialsByRunId(out);
  ASSERT_EQ(before.size(), 4u);
  const store::Store first_store = store::Store::Open(out / "results.db", store::OpenMode::kReadOnly);
  for (const auto& [run_id, t] : before) {
    if (t.method_label != "File") {
      EXPECT_TRUE(t.code.option_files_sha256.empty()) << "runner_search has no file option";
      continue;
    }
    EXPECT_EQ(t.status, store::TrialStatus::kOk) << t.error;
    EXPECT_EQ(t.code.option_files_sha256, (std::map<std::string, std::string>{{"answer_file", sha_first}}));
    EXPECT_EQ(t.options_json, R"({"answer_file":"answers/answer.txt"})") << "stored as written";
    for (const store::WindowRecord& w : first_store.WindowResults(run_id))
      EXPECT_EQ(w.params, std::vector<double>(w.params.size(), 0.25)) << "the worker read the file";
  }

  std::ofstream(answer) << "0.75\n";
  const std::string sha_second = Sha256OfFile(answer);
  const CliResult refused = Run(run);
  EXPECT_EQ(refused.status, 2) << refused.err;
  const std::vector<std::string> lines = Lines(refused.err);
  ASSERT_EQ(lines.size(), 2u) << refused.err;
  EXPECT_EQ(lines[0], fmt::format("eqbench: error: {}: row 'File' (plugin runner_file): 2 finished cells were computed "
                                  "by another file of option 'answer_file' (sha256 {}, now {})",
                                  out.string(), sha_first.substr(0, 12), sha_second.substr(0, 12)));
  EXPECT_EQ(TrialsByRunId(out), before);

  const CliResult rerun = Run(run + " --rerun-changed");
  ASSERT_EQ(rerun.status, 0) << rerun.err;
  const store::Store store = store::Store::Open(out / "results.db", store::OpenMode::kReadOnly);
  for (const auto& [run_id, t] : TrialsByRunId(out)) {
    if (t.method_label != "File") {
      EXPECT_EQ(t, before.at(run_id));
      continue;
    }
    EXPECT_EQ(t.code.option_files_sha256.at("answer_file"), sha_second);
    for (const store::WindowRecord& w : store.WindowResults(run_id))
      EXPECT_EQ(w.params, std::vector<double>(w.params.size(), 0.75));
  }
  const CliResult status = Run("status " + out.string());
  ASSERT_EQ(status.status, 0) << status.err;
  EXPECT_NE(status.out.find("answer_file " + sha_second.substr(0, 12)), std::string::npos) << status.out;

  // A file that is gone is refused before any trial, naming the experiment's line and key.
  fs::remove(answer);
  const CliResult gone = Run(run);
  eqbench::testing::ExpectOneLineUsageError(gone, run, "method[2].options.answer_file: cannot read the file");
}

TEST_F(RunTest, AnotherEqbenchBuildIsNeverSilentlyReused) {
  // A copy of eqbench and its worker, as another build in another folder would be.
  const fs::path bin = *dir_ / "other-build" / "bin";
  fs::create_directories(bin);
  const fs::path eqbench = bin / "eqbench";
  fs::copy_file(EQBENCH_CLI, eqbench);
  fs::copy_file(fs::path(EQBENCH_CLI).parent_path() / "eqbench-worker", bin / "eqbench-worker");
  Write("build.toml", ExperimentText("build", 2, kSearch));
  const fs::path out = *dir_ / "build";
  const std::string run = "run " + Path("build.toml") + " --out " + out.string();
  const CliResult first = RunWith(run, {}, eqbench);
  ASSERT_EQ(first.status, 0) << first.err;
  const std::string old_sha = Sha256OfFile(bin / "eqbench-worker");
  for (const auto& [run_id, t] : TrialsByRunId(out)) EXPECT_EQ(t.code.eqbench_sha256, old_sha);

  std::ofstream(bin / "eqbench-worker", std::ios::app | std::ios::binary) << '\0';  // the worker rebuilt otherwise
  const std::string new_sha = Sha256OfFile(bin / "eqbench-worker");
  const CliResult refused = RunWith(run, {}, eqbench);
  EXPECT_EQ(refused.status, 2) << refused.err;
  const std::vector<std::string> lines = Lines(refused.err);
  ASSERT_EQ(lines.size(), 2u) << refused.err;
  EXPECT_NE(lines[0].find("row 'Search' (plugin runner_search): 2 finished cells were computed by another eqbench "
                          "build (worker sha256 " +
                          old_sha.substr(0, 12)),
            std::string::npos)
      << lines[0];
  EXPECT_NE(lines[0].find("now " + new_sha.substr(0, 12)), std::string::npos) << lines[0];

  const CliResult rerun = RunWith(run + " --rerun-changed", {}, eqbench);
  ASSERT_EQ(rerun.status, 0) << rerun.err;
  EXPECT_NE(rerun.out.find("0 already finished, 2 ok"), std::string::npos) << rerun.out;
  for (const auto& [run_id, t] : TrialsByRunId(out)) EXPECT_EQ(t.code.eqbench_sha256, new_sha);
}

TEST_F(RunTest, AnExperimentGrownByARowReusesItsCellsAndReportsExactlyTheCurrentFile) {
  const auto row = [](const char* label, int batch) {
    return fmt::format("\n[[method]]\nplugin = \"runner_search\"\nlabel = \"{}\"\noptions = {{ batch = {} }}\n", label,
                       batch);
  };
  const fs::path out = *dir_ / "grown";
  const auto run = [&](const std::string& methods) {
    Write("grown.toml", ExperimentText("grown", 2, std::string(kSearch) + methods));
    return Run("run " + Path("grown.toml") + " --out " + out.string());
  };
  const CliResult first = run(row("Batch5", 5));
  ASSERT_EQ(first.status, 0) << first.err;
  const std::map<std::string, store::TrialRecord> before = TrialsByRunId(out);
  ASSERT_EQ(before.size(), 4u);

  // Grown by a row: the four cells are reused as they are, the two new ones run.
  const CliResult grown = run(row("Batch5", 5) + row("Batch3", 3));
  ASSERT_EQ(grown.status, 0) << grown.err;
  EXPECT_NE(grown.out.find("6 cells in shard 1/1: 4 already finished, 2 ok"), std::string::npos) << grown.out;
  std::map<std::string, store::TrialRecord> after = TrialsByRunId(out);
  ASSERT_EQ(after.size(), 6u);
  for (const auto& [run_id, t] : before) EXPECT_EQ(after.at(run_id), t) << t.method_label;

  // A row removed: its cells stay in the store, status lists them apart, the report leaves them out.
  const CliResult shrunk = run(row("Batch3", 3));
  ASSERT_EQ(shrunk.status, 0) << shrunk.err;
  EXPECT_NE(shrunk.out.find("4 cells in shard 1/1: 4 already finished, 0 ok"), std::string::npos) << shrunk.out;
  EXPECT_EQ(TrialsByRunId(out).size(), 6u);
  const CliResult status = Run("status " + out.string());
  ASSERT_EQ(status.status, 0) << status.err;
  const std::string not_in_file = "not in the current file (kept in the store, not reported):\n  Batch5";
  EXPECT_NE(status.out.find(not_in_file), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("Batch3  ", status.out.find("method")), std::string::npos) << status.out;
  const CliResult report = Run("report " + out.string() + " --no-plots --format json --out " + Path("grown-tables"));
  ASSERT_EQ(report.status, 0) << report.err;
  const nlohmann::json tables = nlohmann::json::parse(Slurp(*dir_ / "grown-tables" / "grown.json"));
  std::vector<std::string> reported;
  for (const nlohmann::json& r : tables.at("rows")) reported.push_back(r.at("method"));
  EXPECT_EQ(reported, (std::vector<std::string>{"Search", "Batch3"})) << tables.dump(1);

  // The store keeps every text it ran; the current one is the last.
  const store::Store store = store::Store::Open(out / "results.db", store::OpenMode::kReadOnly);
  EXPECT_EQ(store.ExperimentVersions().size(), 3u);
  EXPECT_EQ(store.Run()->experiment_text, Slurp(*dir_ / "grown.toml"));
}

TEST_F(RunTest, AWorkerAboveTheMemoryLimitIsStoppedAndItsTrialFailed) {
  const auto hog = [](const char* plugin, const char* label, int mb) {
    return fmt::format("\n[[method]]\nplugin = \"{}\"\nlabel = \"{}\"\noptions = {{ memory_mb = {} }}\n", plugin, label,
                       mb);
  };
  const std::string methods = std::string(kSearch) + hog("runner_hog", "Small", 64) + hog("runner_hog", "Hog", 600) +
                              hog("runner_hog_child", "Child", 600);
  Write("memory.toml", ExperimentText("memory", 1, methods));
  const fs::path out = *dir_ / "memory";
  const CliResult r =
      Run("run " + Path("memory.toml") + " --out " + out.string() + " --jobs 2 --timeout-s 60 --memory-limit-mb 256");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("2 ok, 2 failed"), std::string::npos) << r.out;
  const store::Store store = store::Store::Open(out / "results.db", store::OpenMode::kReadOnly);
  for (const store::TrialRecord& t : store.Trials()) {
    if (t.method_label == "Search" || t.method_label == "Small") {
      EXPECT_EQ(t.status, store::TrialStatus::kOk) << t.method_label << ": " << t.error;
      continue;
    }
    // The worker and the process it started count together; the kill comes before the hog is whole.
    EXPECT_EQ(t.status, store::TrialStatus::kFailed) << t.method_label;
    const std::string reason = "worker stopped: it exceeded the memory limit of 256 MiB (resident ";
    ASSERT_EQ(t.error.rfind(reason, 0), 0u) << t.method_label << ": " << t.error;
    const double resident = std::stod(t.error.substr(reason.size()));
    EXPECT_GE(resident, 256.0) << t.error;  // above the limit in bytes, rounded to 0.1 MiB
    EXPECT_LT(resident, 600) << t.error;
    EXPECT_LT(t.total_time_s, 30.0) << "stopped by the limit, not by the timeout";
  }
  EXPECT_EQ(store.Sessions().back().provenance.at("memory_limit_mb"), "256 (--memory-limit-mb)");
}

TEST_F(RunTest, TheExperimentsMemoryLimitAppliesAndIsNotPartOfTheRunIds) {
  const std::string methods =
      std::string(kSearch) + "\n[[method]]\nplugin = \"runner_hog\"\nlabel = \"Hog\"\noptions = { memory_mb = 600 }\n";
  Write("unlimited.toml", ExperimentText("limited", 1, methods));
  Write("limited.toml", Experiment("limited", 1, methods).TopLevel("memory_limit_mb = 256").Text());
  const auto run_ids = [&](const std::string& file) {
    const CliResult dry = Run("run " + Path(file) + " --out " + Path("limited") + " --dry-run");
    EXPECT_EQ(dry.status, 0) << dry.err;
    std::vector<std::string> ids;
    for (const std::string& line : Lines(dry.out)) {  // a cell's line: index, run_id, ...
      std::istringstream words(line);
      std::string index;
      std::string run_id;
      if (words >> index >> run_id && run_id.size() == 16 &&
          run_id.find_first_not_of("0123456789abcdef") == std::string::npos)
        ids.push_back(run_id);
    }
    return ids;
  };
  EXPECT_EQ(run_ids("limited.toml"), run_ids("unlimited.toml"));
  EXPECT_EQ(run_ids("limited.toml").size(), 2u);

  const CliResult r = Run("run " + Path("limited.toml") + " --out " + Path("limited"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("1 ok, 1 failed"), std::string::npos) << r.out;
  const store::Store store = store::Store::Open(*dir_ / "limited" / "results.db", store::OpenMode::kReadOnly);
  EXPECT_EQ(store.Sessions().back().provenance.at("memory_limit_mb"), "256 (memory_limit_mb)");
  // The flag wins over the file; a file without either gets the machine's default.
  const CliResult flag =
      Run("run " + Path("limited.toml") + " --out " + Path("limited-flag") + " --memory-limit-mb 2048");
  ASSERT_EQ(flag.status, 0) << flag.err;
  EXPECT_NE(flag.out.find("2 ok, 0 failed"), std::string::npos) << flag.out;
  const CliResult unlimited = Run("run " + Path("unlimited.toml") + " --out " + Path("limited-default"));
  ASSERT_EQ(unlimited.status, 0) << unlimited.err;
  const store::Store defaulted =
      store::Store::Open(*dir_ / "limited-default" / "results.db", store::OpenMode::kReadOnly);
  EXPECT_EQ(defaulted.Sessions().back().provenance.at("memory_limit_mb"),
            fmt::format("{} (default)", DefaultMemoryLimitMb(1)));
}

// `eqbench status` while the first session still generates its dataset (or trains its models,
// which can take minutes): the store has the experiment but no trial yet, and its profile must be
// known already, else the experiment file's profiles cannot be chosen from.
class StatusWhileTheDatasetIsGenerated final : public RunObserver {
 public:
  explicit StatusWhileTheDatasetIsGenerated(fs::path out) : out_(std::move(out)) {}
  void DatasetProgress(int, int) override {
    if (status_) return;
    status_ = ReadStoreStatus(out_);
    throw std::runtime_error("stop here: the test has read the status");
  }
  const std::optional<StoreStatus>& status() const { return status_; }

 private:
  fs::path out_;
  std::optional<StoreStatus> status_;
};

TEST_F(RunTest, StatusReadsARunStillGeneratingItsDataset) {
  Write("profiled.toml", Experiment("profiled", 1, kSearch)
                             .Generated(2, 40000)
                             .Table("[profile.small]\nrepetitions = 1\n[profile.large]\nrepetitions = 3")
                             .Text());
  RunOptions options;
  options.experiment = Path("profiled.toml");
  options.profile = "large";
  options.out = Path("profiled");
  options.worker_executable = EQBENCH_CLI;  // never started: the observer stops the run before any trial
  options.plugin_folders = {EQBENCH_RUNNER_TEST_PLUGIN_DIR};
  runner::Run run = runner::Run::Prepare(options);  // the fixture's Run() is the CLI
  StatusWhileTheDatasetIsGenerated observer(options.out);
  EXPECT_THROW(run.Execute(observer), std::runtime_error);
  ASSERT_TRUE(observer.status().has_value());
  EXPECT_EQ(observer.status()->experiment_name, "profiled");
  ASSERT_EQ(observer.status()->rows.size(), 1u);
  EXPECT_EQ(observer.status()->rows[0].label, "Search");
  EXPECT_EQ(observer.status()->rows[0].ok, 0u);
  // The profile chosen is the run's: its 3 repetitions, none finished.
  EXPECT_EQ(observer.status()->rows[0].missing, 3u);
}

TEST_F(RunTest, DryRunPrintsTheMatrixAndWritesNothing) {
  const CliResult r = Run("run " + Path("slow.toml") + " --out " + Path("dry") + " --dry-run --shard 2/3");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("cells: 6; shard 2/3 runs 2"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(*dir_ / "dry"));
}

TEST_F(RunTest, BadInputIsOneLineAndExitStatus2) {
  Write("other.toml", ExperimentText("other", 1, kSearch));
  Write("broken.toml", "name = \"broken\"\nbudget = \n");
  Write("no_data.toml", Experiment("no_data", 1, kSearch).DatasetPath(Path("nowhere")).Text());
  Write("unknown.toml", Experiment("unknown", 1, "[[method]]\nplugin = \"no_such\"\nlabel = \"Search\"\n")
                            .TopLevel("require_plugins = true")
                            .Text());
  Write("a_file", "x");
  Write("small_limit.toml", Experiment("small_limit", 1, kSearch).TopLevel("memory_limit_mb = 8").Text());

  const std::vector<std::pair<std::string, std::string>> cases = {
      {"run " + Path("broken.toml") + " --out " + Path("x"), "broken.toml:2"},
      {"run " + Path("missing.toml") + " --out " + Path("x"), "missing.toml"},
      {"run " + Path("no_data.toml") + " --out " + Path("x"), "nowhere"},
      {"run " + Path("unknown.toml") + " --out " + Path("x"), "no_such"},
      {"run " + Path("slow.toml") + " --out " + Path("a_file") + "/run", "a_file"},
      {"run " + Path("slow.toml") + " --out " + Path("x") + " --shard 3/2", "--shard"},
      {"run " + Path("slow.toml") + " --out " + Path("x") + " --jobs 0", "--jobs"},
      {"run " + Path("slow.toml") + " --out " + Path("x") + " --memory-limit-mb 10",
       "--memory-limit-mb: 10 is not between 64"},
      {"run " + Path("small_limit.toml") + " --out " + Path("x"),
       "small_limit.toml:1: memory_limit_mb: must be between 64"},
      {"run " + Path("other.toml") + " --out " + Path("reference"), "holds experiment 'slow'"},
      {"status " + Path("nowhere"), "nowhere"},
      {"merge " + Path("reference") + " --out " + Path("reference"), "results.db"},
  };
  for (const auto& [args, what] : cases) {
    eqbench::testing::ExpectOneLineUsageError(Run(args), args, what);
  }
  EXPECT_FALSE(fs::exists(*dir_ / "x"));
}

}  // namespace
}  // namespace eqbench::runner
