// eqbench run | status | merge. Each trial runs in build/bin/eqbench-worker (worker_main.cpp).
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "eqbench/runner/folder_lock.hpp"
#include "eqbench/runner/runner.hpp"
#include "eqbench/store/store.hpp"
#include "run_progress.hpp"

namespace eqbench::cli {

namespace fs = std::filesystem;

namespace {

// The worker program beside this one (build/bin/eqbench-worker).
fs::path WorkerExecutable() {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (error) throw std::runtime_error("cannot find this program's folder (/proc/self/exe): " + error.message());
  return self.parent_path() / "eqbench-worker";
}

struct RunFlags {
  std::string experiment;
  std::string profile;
  std::string out;
  int jobs = 1;
  std::string shard = "1/1";
  bool dry_run = false;
  double timeout_s = 3600.0;
  bool rerun_changed = false;
  std::optional<std::int64_t> memory_limit_mb;
};

void RunExperiment(const RunFlags& flags) {
  runner::RunOptions options;
  options.experiment = flags.experiment;
  options.profile = flags.profile;
  options.out = flags.out;
  options.jobs = flags.jobs;
  options.shard = experiments::ShardSpec::Parse(flags.shard);
  options.timeout_s = flags.timeout_s;
  options.rerun_changed = flags.rerun_changed;
  options.memory_limit_mb = flags.memory_limit_mb;
  options.worker_executable = WorkerExecutable();
  runner::Run run = runner::Run::Prepare(options);
  if (flags.dry_run) {
    fmt::print("{}", run.RenderMatrix());
    return;
  }
  const std::string label = options.shard.count == 1
                                ? run.experiment().name
                                : fmt::format("{}, shard {}", run.experiment().name, options.shard.ToString());
  RunDisplay display(label);
  runner::RunSummary summary;
  try {
    summary = run.Execute(display);
  } catch (const runner::ChangedCodeError& e) {
    for (const std::string& line : e.lines()) fmt::print(stderr, "eqbench: error: {}\n", line);
    throw ExitStatus{2};
  }
  display.Finish();
  fmt::print(
      "{}: {} cells in shard {}: {} already finished, {} ok, {} failed, {} missing plugin{}{}\n", label,
      summary.shard_cells, options.shard.ToString(), summary.already_finished, summary.ok, summary.failed,
      summary.missing_plugin,
      summary.rerun_changed == 0 ? "" : fmt::format(" ({} rerun because their code changed)", summary.rerun_changed),
      summary.interrupted == 0 ? "" : fmt::format(", {} interrupted (rerun on resume)", summary.interrupted));
  fmt::print("store: {}\n", runner::StorePath(options.out).string());
  // An interrupted run did not do its job: the shell's convention for death by that signal.
  if (summary.stop_signal != 0) throw ExitStatus{128 + summary.stop_signal};
}

void PrintStatus(const std::string& dir) {
  const runner::StoreStatus status = runner::ReadStoreStatus(dir);
  std::string shards;
  for (const std::string& shard : status.shards) shards += (shards.empty() ? "" : ", ") + shard;
  fmt::print("experiment '{}' in {} (shards: {})\n", status.experiment_name, runner::StorePath(dir).string(),
             shards.empty() ? "merged" : shards);
  std::size_t width = 6;
  for (const auto* rows : {&status.rows, &status.not_in_file})
    for (const runner::RowStatus& row : *rows) width = std::max(width, row.label.size());
  fmt::print("{:<{}}  {:>6}  {:>6}  {:>10}  {:>7}\n", "method", width, "ok", "failed", "incomplete", "missing");
  runner::RowStatus total{.label = "total"};
  for (const runner::RowStatus& row : status.rows) {
    fmt::print("{:<{}}  {:>6}  {:>6}  {:>10}  {:>7}\n", row.label, width, row.ok, row.failed, row.incomplete,
               row.missing, width);
    total.ok += row.ok;
    total.failed += row.failed;
    total.incomplete += row.incomplete;
    total.missing += row.missing;
  }
  fmt::print("{:<{}}  {:>6}  {:>6}  {:>10}  {:>7}\n", total.label, width, total.ok, total.failed, total.incomplete,
             total.missing);
  // Cells of rows an edited experiment file no longer has (docs/store.md, "Growing experiments").
  if (!status.not_in_file.empty()) fmt::print("not in the current file (kept in the store, not reported):\n");
  for (const runner::RowStatus& row : status.not_in_file)
    fmt::print("  {:<{}}  {:>6}  {:>6}  {:>10}\n", row.label, width, row.ok, row.failed, row.incomplete);
  // Which code computed each row's stored cells (docs/store.md, "Code identity").
  fmt::print("code of the stored cells:\n");
  for (const runner::RowStatus& row : status.rows)
    for (const auto& [code, cells] : row.code) fmt::print("  {:<{}}  {:>4}  {}\n", row.label, width, cells, code);
  if (!status.failure_reasons.empty()) fmt::print("failures:\n");
  for (const auto& [reason, count] : status.failure_reasons) fmt::print("  {:>4}  {}\n", count, reason);
}

void Merge(const std::vector<std::string>& dirs, const std::string& out) {
  std::vector<fs::path> shards;
  for (const std::string& dir : dirs) {
    const fs::path path = runner::StorePath(dir);
    if (!fs::exists(path)) throw InputError(dir, "no results.db: not a run folder");
    shards.push_back(path);
  }
  std::error_code created;
  fs::create_directories(out, created);
  if (created) throw InputError(out, "cannot create the output folder: " + created.message());
  const runner::FolderLock lock = runner::FolderLock::Acquire(out);  // one writer per run folder
  const fs::path merged = runner::StorePath(out);
  const store::MergeSummary summary = store::Store::Merge(shards, merged);
  fmt::print("merged {} stores into {}: {} trials ({} found in more than one store, stored once)\n", shards.size(),
             merged.string(), summary.trials, summary.duplicates);
}

}  // namespace

void AddRunCommands(CLI::App& app) {
  auto* run = app.add_subcommand("run", "Run an experiment (resumes a run already in --out)");
  auto flags = std::make_shared<RunFlags>();
  run->add_option("EXPERIMENT", flags->experiment, "Experiment file (TOML)")->required();
  run->add_option("--out", flags->out, "Run folder: results.db, the generated dataset, worker files")->required();
  run->add_option("--profile", flags->profile, "The experiment's [profile.NAME] to run (e.g. quick, full)");
  run->add_option("--jobs", flags->jobs, "Trials at a time, each in its own worker process")->default_val(1);
  run->add_option("--shard", flags->shard, "Run only every n-th cell: k/n takes cells i with i mod n = k-1")
      ->default_val("1/1");
  run->add_flag("--dry-run", flags->dry_run, "Print the run matrix and stop");
  run->add_option("--timeout-s", flags->timeout_s, "Wall-clock limit of one trial; its worker is killed after it")
      ->default_val(3600.0);
  run->add_option_function<std::int64_t>(
      "--memory-limit-mb", [flags](const std::int64_t& mb) { flags->memory_limit_mb = mb; },
      fmt::format("Resident memory limit of one worker in MiB, its processes included; a worker above it is stopped "
                  "and its trial failed (default: the experiment's memory_limit_mb, else 80% of this machine's memory "
                  "/ --jobs: {} MiB with --jobs 1)",
                  runner::DefaultMemoryLimitMb(1)));
  run->add_flag("--rerun-changed", flags->rerun_changed,
                "Rerun the finished cells whose plugin library, eqbench build or latent backend changed (without it "
                "such cells stop the run before any trial)");
  run->callback([flags] { RunExperiment(*flags); });

  auto* status = app.add_subcommand("status", "Cells ok, failed, incomplete and missing per method of a run folder");
  auto status_dir = std::make_shared<std::string>();
  status->add_option("DIR", *status_dir, "Run folder")->required();
  status->callback([status_dir] { PrintStatus(*status_dir); });

  auto* merge = app.add_subcommand("merge", "Combine the stores of shard run folders into a new one");
  auto merge_dirs = std::make_shared<std::vector<std::string>>();
  auto merge_out = std::make_shared<std::string>();
  merge->add_option("DIR", *merge_dirs, "Run folders of the shards")->required();
  merge->add_option("--out", *merge_out, "New run folder for the merged store")->required();
  merge->callback([merge_dirs, merge_out] { Merge(*merge_dirs, *merge_out); });
}

}  // namespace eqbench::cli
