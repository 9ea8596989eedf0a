// A run: an experiment's run matrix (one shard of it) executed into DIR/results.db, one fresh
// worker process per trial, resuming where an earlier run on DIR stopped. docs/running.md
// describes the lifecycle, the isolation, resume, sharding and merge, and the exit statuses.
#pragma once

#include <chrono>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "eqbench/experiments/experiment.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "eqbench/plugin_host/plugin_host.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::runner {

struct RunOptions {
  std::filesystem::path experiment;             // the experiment file
  std::string profile;                          // its [profile.<name>] to run (required when it has profiles)
  std::filesystem::path out;                    // DIR: results.db, the generated dataset, worker files
  int jobs = 1;                                 // workers at a time
  experiments::ShardSpec shard;                 // the cells this process runs
  double timeout_s = 3600.0;                    // wall-clock limit of one trial (its worker is killed)
  bool rerun_changed = false;                   // rerun the finished cells whose code changed (else refuse them)
  std::optional<std::int64_t> memory_limit_mb;  // a worker's resident memory limit (MiB); empty: the
                                                // experiment's memory_limit_mb, else DefaultMemoryLimitMb(jobs)
  std::filesystem::path worker_executable;      // the program that runs one trial (eqbench-worker)
  std::vector<std::filesystem::path> plugin_folders = plugin_host::PluginHost::DefaultFolders();

  // True when usable; otherwise false with a one-line reason naming the flag.
  bool IsValid(std::string* error) const;
};

// The memory limit of one worker when neither the flag nor the experiment sets one: 80 % of the
// machine's memory (MemTotal, or the memory.max of the cgroup eqbench runs in when lower) shared
// by `jobs` workers, at least 512 MiB.
std::int64_t DefaultMemoryLimitMb(int jobs);

// Where a run stands, for a progress display.
struct RunProgress {
  std::size_t cells = 0;     // cells of this shard that run in this process
  std::size_t finished = 0;  // of those: ok or failed so far
  std::size_t failed = 0;
  std::size_t running = 0;
};

// A finished cell, for logs.
struct CellReport {
  const experiments::RunCell* cell = nullptr;
  store::TrialStatus status = store::TrialStatus::kOk;
  std::string error;
  double seconds = 0.0;
};

// What the caller watches. Every method has a do-nothing default and must not throw.
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void DatasetProgress(int /*units_done*/, int /*units*/) {}
  // A latent model the run trains ([evaluators.latent] train): after each epoch, and with
  // `reused` true when an earlier run's model file is reused instead.
  virtual void ModelTraining(const std::string& /*model*/, int /*epoch*/, int /*epochs*/, bool /*reused*/) {}
  virtual void Started(const RunProgress& /*progress*/, std::size_t /*already_finished*/) {}
  virtual void CellFinished(const CellReport& /*report*/, const RunProgress& /*progress*/) {}
  // Called every few hundred milliseconds while cells run.
  virtual void Tick(const RunProgress& /*progress*/) {}
};

struct RunSummary {
  std::size_t shard_cells = 0;       // cells of the shard
  std::size_t already_finished = 0;  // skipped: finished by an earlier run on DIR
  std::size_t missing_plugin = 0;    // not run: the plugin is not installed
  std::size_t ok = 0;                // run now
  std::size_t failed = 0;            // run now, failed (a result)
  std::size_t interrupted = 0;       // stopped by a signal, stored as incomplete
  std::size_t rerun_changed = 0;     // of the cells run now: finished before, rerun because their code changed
  int stop_signal = 0;               // SIGINT or SIGTERM when the run was stopped, else 0
};

// Thrown by Execute before any trial when finished cells of the shard were computed by other code
// than the current (docs/store.md, "Code identity") and RunOptions::rerun_changed is not set. Each
// of lines() names the run folder and is one line: one per changed row (its label, its plugin and
// what changed), then how to go on. what() is the lines joined by newlines.
class ChangedCodeError : public InputError {
 public:
  explicit ChangedCodeError(std::vector<std::string> lines);
  const std::vector<std::string>& lines() const { return lines_; }

 private:
  std::vector<std::string> lines_;
};

// A validated run, ready to print its matrix or to execute.
class Run {
 public:
  // Checks everything before any trial: the options, the experiment file (with the plugins'
  // option schemas), the dataset. Throws InputError (one line) for anything wrong. Touches
  // nothing on disk: Execute creates DIR.
  static Run Prepare(const RunOptions& options);

  Run(Run&&) noexcept;
  ~Run();

  const experiments::Experiment& experiment() const;
  const std::vector<experiments::RunCell>& cells() const;  // the whole matrix, canonical order
  std::string RenderMatrix() const;                        // the --dry-run table

  // Opens DIR/results.db (refusing a DIR that holds another experiment), refuses finished cells
  // whose code changed (ChangedCodeError) unless they are to be rerun, generates or reuses the
  // dataset, records the provenance, and runs every cell of the shard that is not finished,
  // `jobs` at a time. SIGINT and SIGTERM stop it: running workers are killed and their cells
  // marked incomplete. Throws InputError for a DIR that cannot be used, and other exceptions when
  // the harness itself fails (a worker that cannot be started, a store that cannot be written).
  RunSummary Execute(RunObserver& observer);

 private:
  struct State;
  explicit Run(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// Cells by status for one method row (eqbench status).
struct RowStatus {
  std::string label;
  std::size_t ok = 0;
  std::size_t failed = 0;
  std::size_t incomplete = 0;                    // started and stopped (interrupted, or the run was killed)
  std::size_t missing = 0;                       // in the matrix of the run's shards, never started
  std::map<std::string, std::size_t> code = {};  // cells stored, by the code that computed them (DescribeCode)
};

struct StoreStatus {
  std::string experiment_name;
  std::vector<std::string> shards;  // the shards that wrote the store ("1/1" for a whole run)
  std::vector<RowStatus> rows;      // in the experiment's row order
  // The stored cells that the current experiment text no longer has (a row removed or changed in
  // an edited file), by their stored row label: kept, never reported.
  std::vector<RowStatus> not_in_file;
  std::map<std::string, std::size_t> failure_reasons;  // failed trials by error, for a glance
};

// Reads DIR/results.db and the experiment stored in it. Throws InputError for a DIR without one.
StoreStatus ReadStoreStatus(const std::filesystem::path& dir);

// The store file of a run folder.
std::filesystem::path StorePath(const std::filesystem::path& dir);

}  // namespace eqbench::runner
