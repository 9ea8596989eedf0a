// The worker: the process that runs one trial. The parent writes a request file, starts
// `eqbench-worker --parent PID --request FILE --result FILE` with exec, and, once it has ended,
// reads the report the worker wrote (atomically) to the result file. Everything the trial needs is
// in the request, so a worker can be rerun by hand on a kept request to debug a plugin.
//
// The parent never takes the worker's exit status for the trial's outcome: the plugin runs in the
// worker's process and can exit with any status (docs/running.md, "Isolation"). Only a complete
// report of this attempt with exit status 0 is a result; a worker that ended while the plugin ran
// is a failed trial; only a worker that ended before loading the plugin, or reported that it could
// not run, is the harness failing.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "eqbench/process/worker_process.hpp"
#include "eqbench/runner/trial.hpp"

namespace eqbench::runner {

struct WorkerRequest {
  std::string plugin;                                 // plugin name
  nlohmann::json options = nlohmann::json::object();  // the row's options (validated by the parent)
  std::vector<std::filesystem::path> plugin_folders;  // where the parent found the plugin
  std::filesystem::path dataset;                      // dataset folder
  TrialSpec trial;
  std::string token;  // this attempt's, echoed in every report

  nlohmann::json ToJson() const;
  // Throws InputError("worker request", ...) for a malformed object.
  static WorkerRequest FromJson(const nlohmann::json& json);
};

// A fresh random token for one attempt at a trial (128 bits, hex).
std::string NewAttemptToken();

// What the worker reports in its result file, each state written atomically over the last.
struct WorkerReport {
  enum class State {
    kMissing,      // no result file: the worker ended before it reached the plugin
    kUnreadable,   // a file that is not a report of this attempt (`error` says why)
    kPlugin,       // written just before the plugin is loaded: from then on its code runs in the worker
    kAnswered,     // the trial's outcome, after the trial (a trial the plugin failed is an outcome too)
    kCouldNotRun,  // the worker itself could not run the trial (`error` says why)
  };
  State state = State::kMissing;
  std::string token;
  TrialOutcome outcome;  // kAnswered
  std::string error;     // kCouldNotRun, kUnreadable

  nlohmann::json ToJson() const;
};

// The report in `result_file` of the attempt with `token`: kMissing without a file, kUnreadable
// for a file that does not parse or carries another token.
WorkerReport ReadWorkerReport(const std::filesystem::path& result_file, std::string_view token);

// Why `outcome` is not a complete, valid result of a trial scoring `expected_windows` windows
// (with a deployment row each when `deployment`), or empty.
std::string OutcomeProblem(const TrialOutcome& outcome, std::size_t expected_windows, bool deployment);

// How the parent takes a worker that has ended.
struct WorkerVerdict {
  bool harness_failure = false;  // the worker could not run the trial: the run stops, the cell stays incomplete
  TrialOutcome outcome;          // otherwise the trial's outcome: the worker's, or failed with the reason
  std::string reason;            // harness_failure: why
};

// `last_log_line`: the worker's log's (what the plugin or the worker last said), added to a
// failure's reason. A timeout or a kill for memory is a failed trial whatever the report says.
WorkerVerdict JudgeWorker(const process::WorkerExit& exit, const WorkerReport& report, std::size_t expected_windows,
                          bool deployment, std::string_view last_log_line, double timeout_s);

// The exit status of a worker that could not run its trial (with a kCouldNotRun report when it
// could write one). The parent does not rely on it: the plugin can exit with it too.
inline constexpr int kWorkerCouldNotRun = 3;

// Makes the calling worker die with its parent `parent`, so that a run killed with SIGKILL
// leaves no workers behind; exits at once when `parent` is already gone.
void DieWithParent(pid_t parent);

// Runs the trial of `request_file`, reporting to `result_file`: kPlugin before the plugin is
// loaded, then kAnswered, or kCouldNotRun (an unreadable request or dataset, a spec that does not
// fit the dataset). Returns the exit status: 0 when it answered, kWorkerCouldNotRun otherwise.
// Throws InputError only when the result file cannot be written.
int RunWorker(const std::filesystem::path& request_file, const std::filesystem::path& result_file);

}  // namespace eqbench::runner
