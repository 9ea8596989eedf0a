// The result store: one SQLite file per run or shard (DIR/results.db) holding the experiment, the
// provenance of every session that wrote it, and every trial with its per-window results and
// training curve. The schema, durability and merge rules are in docs/store.md.
//
// One writer per store file (the process running the shard); any number of concurrent readers
// (WAL mode). A Store object is not thread-safe: use one per thread.
//
// Errors a user can fix or must know about (a folder that cannot be written, a file that is not
// an eqbench store, another schema version, a folder holding another experiment, conflicting
// shards, SQLite I/O failures) are eqbench::InputError with the database path in the message.
// Misuse by the calling code (an invalid record, writing a finished trial again, writing before
// BeginRun or to a read-only store) is std::invalid_argument or std::logic_error.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace eqbench::store {

// The layout version in the file's `PRAGMA user_version`; a store of another version is refused.
// Version 2 added table deployment_window; version 3 the code identity and training windows of
// every trial, the experiment text of every session and table experiment_version. A version-1 or
// -2 file opened for writing is migrated; one opened read-only reads as having no deployment rows
// (version 1) and trials with an empty CodeIdentity and 0 training windows. Version 4 added the
// SHA-256s of a trial's option files (CodeIdentity::option_files_sha256; none in older trials),
// version 5 the best-so-far trace of every window (WindowRecord::best_so_far; empty in the windows
// of older files).
inline constexpr int kSchemaVersion = 5;

// Wall-clock times, stored as ISO 8601 UTC text with milliseconds ("2024-05-01T12:34:56.789Z").
using Timestamp = std::chrono::sys_time<std::chrono::milliseconds>;
Timestamp Now();

enum class TrialStatus {
  kOk,          // every window was optimized and scored
  kFailed,      // the trial ended with an error (crash, timeout, exception, bad answer)
  kIncomplete,  // in flight or stopped before it finished; a resume runs it again
};
// "ok", "failed", "incomplete": the values of the trial.status column.
std::string_view ToString(TrialStatus status);

// What computed a trial's result (docs/store.md, "Code identity"): recorded beside it, compared on
// resume, never part of its run_id. Empty in the trials of a store written before version 3.
struct CodeIdentity {
  std::string plugin_version;         // the version the plugin declares
  std::string plugin_sha256;          // hex SHA-256 of the plugin's library file
  std::string eqbench_sha256;         // hex SHA-256 of eqbench's worker executable (its build)
  std::string eqbench_revision;       // the git revision of that build's source tree; informative only
  std::string latent_backend_sha256;  // of the LibTorch backend library, for a cell with a latent model; else empty
  // Hex SHA-256 of each file the row's options name (sdk::OptionType::kFile: a Python optimizer's
  // script), by option name; empty for a plugin without file options.
  std::map<std::string, std::string> option_files_sha256;

  bool operator==(const CodeIdentity&) const = default;
};

// One cell of the run matrix and its outcome (table `trial`).
struct TrialRecord {
  std::string run_id;             // stable id the caller derives from the cell identity
  std::string method_label;       // the experiment's row label (method and variant)
  std::string plugin;             // plugin name
  std::string options_json;       // plugin options, a JSON object; stored canonical (sorted keys, no spaces)
  std::string equalizer;          // equalizer config, e.g. "dfe4"
  std::string evaluator;          // objective the method optimized against, e.g. "eye"
  std::string scoring_evaluator;  // evaluator that scored every answer (the true eye)
  std::string data_split;         // the units evaluated, e.g. "test"
  int repetition = 0;
  std::uint64_t seed = 0;  // derived from the cell identity; stored as its 64-bit pattern
  TrialStatus status = TrialStatus::kIncomplete;
  std::string error;                  // why it failed or stopped; empty when ok
  double fit_time_s = 0.0;            // fit on the training units (0 for per-window search)
  double total_time_s = 0.0;          // the whole trial
  std::int64_t evaluations = 0;       // objective evaluations, fit and every window
  std::int64_t training_windows = 0;  // distinct training windows the method's Fit drew; 0 without a Fit
  Timestamp started_at{};
  std::optional<Timestamp> finished_at;  // empty while in flight
  CodeIdentity code;                     // what computed it

  // True when the record can be stored; otherwise false with a one-line reason naming the field.
  bool IsValid(std::string* error) const;
  bool operator==(const TrialRecord&) const = default;
};

// A step of a window's best-so-far trace: after `evaluation` objective evaluations the best true eye
// area the objective had returned rose to `best_area_mv_ps`.
struct TracePoint {
  std::int64_t evaluation = 0;  // 1-based
  double best_area_mv_ps = 0.0;

  bool operator==(const TracePoint&) const = default;
};

// One evaluation window of a trial, scored with the true eye (table `window_result`).
struct WindowRecord {
  int unit = 0;             // 1-based dataset unit
  std::int64_t offset = 0;  // first sample of the window in the unit's d_o record
  double raw_area_mv_ps = 0.0;
  double equalized_area_mv_ps = 0.0;
  std::optional<double> improvement_percent;  // empty when the raw area is below the floor
  bool raw_mask_pass = false;
  bool equalized_mask_pass = false;
  std::vector<double> params;    // the optimizer's answer in [0,1]^d; stored as a JSON array
  std::int64_t evaluations = 0;  // objective evaluations spent on this window
  double time_us = 0.0;          // optimize time of this window
  // Every evaluation at which the eye objective's best value rose (evaluations strictly increasing,
  // at most `evaluations`; areas strictly increasing): the window's anytime curve, the best being
  // the last value until the budget. Empty for a latent objective (its values are no eye areas),
  // an optimizer that evaluated nothing, and the windows of stores before version 5.
  std::vector<TracePoint> best_so_far;

  bool IsValid(std::string* error) const;
  bool operator==(const WindowRecord&) const = default;
};

// The deployment scoring of one window of a trial (table `deployment_window`; docs/reports.md,
// "Deployment classification"): the latent model's sigma_unc and expected improvement of the
// equalized window, and the true-eye improvements of the same parameters under re-drawn noise
// and jitter of the window, reduced to their lower tail.
struct DeploymentRecord {
  int unit = 0;
  std::int64_t offset = 0;
  double sigma_unc = 0.0;                              // ||diag(Sigma_z)^{1/2}||_2 of the equalized window
  std::optional<double> expected_improvement_percent;  // 100 (D_raw - D_eq) / D_raw; empty when D_raw = 0
  std::int64_t draws = 0;                              // K re-draws
  std::int64_t scored_draws = 0;                       // of them with an improvement (raw area above the floor)
  std::optional<double> cvar05_percent;                // lower-tail CVaR at 0.05 of the scored draws
  std::optional<double> cvar10_percent;                // at 0.1
  std::optional<double> worst_percent;                 // the worst scored draw
  std::optional<double> mean_percent;                  // their mean

  bool IsValid(std::string* error) const;
  bool operator==(const DeploymentRecord&) const = default;
};

// One point of a learning method's training curve (table `training_curve`).
struct CurvePoint {
  std::int64_t step = 0;
  std::string metric;  // e.g. "episode_return", "critic_loss"
  double value = 0.0;  // NaN is kept (a diverged loss is a result)

  bool IsValid(std::string* error) const;
};

// The experiment a store belongs to (table `run`, one row): its name and current text.
struct RunRecord {
  std::string experiment_name;
  std::string experiment_text;    // the experiment file as given to the latest BeginRun
  std::string experiment_sha256;  // hex SHA-256 of experiment_text
  Timestamp created_at{};

  bool operator==(const RunRecord&) const = default;
};

// One text of the experiment that a session of the store ran (table `experiment_version`).
struct ExperimentVersion {
  std::string experiment_sha256;
  std::string experiment_text;

  bool operator==(const ExperimentVersion&) const = default;
};

// One process that wrote the store (a run, each resume, each shard), with its provenance.
struct SessionRecord {
  std::int64_t session_id = 0;
  Timestamp started_at{};
  std::string experiment_sha256;  // the experiment text it ran
  std::map<std::string, std::string> provenance;

  bool operator==(const SessionRecord&) const = default;
};

struct MergeSummary {
  std::size_t trials = 0;      // trials in the merged store
  std::size_t duplicates = 0;  // identical trials found in more than one shard, stored once
};

enum class OpenMode {
  kReadOnly,   // an existing store, for reports and merging
  kReadWrite,  // creates the file when it does not exist
};

class Store {
 public:
  // Opens or creates the store at `path`. Throws InputError naming `path` when the folder is
  // missing or not writable, the file is not an eqbench store, or its schema version differs.
  static Store Open(const std::filesystem::path& path, OpenMode mode);

  // Writes a new store `out` combining the trials of `shards`: a run_id found in several shards
  // is stored once when its results agree (timings aside) and refused with an InputError naming
  // the run_id and both files when they differ; an incomplete trial gives way to a finished one.
  // Shards of different experiments, or an existing `out`, are refused. All or nothing: `out` is
  // built under a temporary name and renamed at the end.
  static MergeSummary Merge(std::span<const std::filesystem::path> shards, const std::filesystem::path& out);

  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;
  ~Store();

  const std::filesystem::path& path() const;

  // Starts a session writing `experiment_text`: records the experiment in a new store, or checks
  // that an existing store holds the same experiment (same name; throws InputError otherwise, so a
  // resume never mixes experiments). An edited text of it becomes the stored experiment's current
  // text (Run()); every text run stays in ExperimentVersions(). Returns the stored experiment.
  RunRecord BeginRun(std::string_view experiment_name, std::string_view experiment_text);
  // Adds key/value provenance to the current session (a key given twice keeps the last value).
  void RecordProvenance(const std::map<std::string, std::string>& entries);

  // Records a cell as in flight (status incomplete, no finish time), replacing an incomplete
  // record of the same run_id. Throws std::logic_error when run_id has already finished.
  void StartTrial(const TrialRecord& cell);
  // As StartTrial, also for a finished cell, whose results are deleted: a cell rerun because the
  // code that computed it changed (eqbench run --rerun-changed).
  void RestartTrial(const TrialRecord& cell);
  // Stores a trial with its windows and training curve in one transaction: all or nothing.
  // Replaces an incomplete record of the same run_id; throws std::logic_error when run_id has
  // already finished (a resume skips finished trials) and std::invalid_argument for an invalid
  // record.
  void WriteTrial(const TrialRecord& trial, std::span<const WindowRecord> windows, std::span<const CurvePoint> curve,
                  std::span<const DeploymentRecord> deployment = {});
  // Marks a started cell as stopped (SIGINT/SIGTERM) with `reason` and a finish time; it stays
  // incomplete and is rerun on resume. A trial that finished meanwhile is left as it is. Throws
  // std::invalid_argument when run_id was never started.
  void MarkIncomplete(std::string_view run_id, std::string_view reason = "interrupted");

  // The experiment, or nothing before the first BeginRun.
  std::optional<RunRecord> Run() const;
  // Every text of the experiment the store's sessions ran, in the order they first ran them.
  std::vector<ExperimentVersion> ExperimentVersions() const;
  // Every session in the order they started.
  std::vector<SessionRecord> Sessions() const;
  // run_ids whose status is ok or failed: a resume skips these and reruns the rest.
  std::set<std::string> FinishedRunIds() const;
  // Every trial, ordered by run_id.
  std::vector<TrialRecord> Trials() const;
  // The windows of one trial, ordered by (unit, offset); empty for an unknown run_id.
  std::vector<WindowRecord> WindowResults(std::string_view run_id) const;
  // The training curve of one trial, ordered by (metric, step).
  std::vector<CurvePoint> TrainingCurve(std::string_view run_id) const;
  // The deployment rows of one trial, ordered by (unit, offset); empty when it has none.
  std::vector<DeploymentRecord> Deployment(std::string_view run_id) const;

 private:
  struct Impl;
  explicit Store(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The machine and build parts of the provenance, to pass to RecordProvenance: hostname, os,
// cpu_model (/proc/cpuinfo), hardware_threads, compiler (__VERSION__), compiler_flags and
// build_type (of this build), sqlite_version. The caller adds git_revision, threads,
// dataset_checksum and the plugins' names and versions.
std::map<std::string, std::string> MachineProvenance();

}  // namespace eqbench::store
