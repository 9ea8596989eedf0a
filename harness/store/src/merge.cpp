// Store::Merge: shards of one experiment into one store (rules in docs/store.md, "Merging").
#include <fmt/format.h>

#include <map>
#include <random>
#include <system_error>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/store/store.hpp"
#include "store_impl.hpp"

namespace eqbench::store {

namespace fs = std::filesystem;

namespace {

// Timings and timestamps measure the machine, not the result: a cell rerun elsewhere with the
// same seed gives the same result in another time. The code identity says what computed it (the
// shards of one experiment are often built on different machines); the first copy's is kept.
TrialRecord WithoutMeasurements(TrialRecord trial) {
  trial.fit_time_s = 0.0;
  trial.total_time_s = 0.0;
  trial.started_at = {};
  trial.finished_at.reset();
  trial.code = {};
  return trial;
}

WindowRecord WithoutMeasurements(WindowRecord window) {
  window.time_us = 0.0;
  return window;
}

// How two finished results of one run_id differ, or nothing when they agree.
std::optional<std::string> ResultDifference(const TrialRecord& kept, std::span<const WindowRecord> kept_windows,
                                            const TrialRecord& other, std::span<const WindowRecord> other_windows) {
  if (kept.status != other.status) return fmt::format("status {} vs {}", ToString(kept.status), ToString(other.status));
  if (WithoutMeasurements(kept) != WithoutMeasurements(other)) return "the trial rows differ";
  if (kept_windows.size() != other_windows.size())
    return fmt::format("{} vs {} window results", kept_windows.size(), other_windows.size());
  for (std::size_t i = 0; i < kept_windows.size(); ++i)
    if (WithoutMeasurements(kept_windows[i]) != WithoutMeasurements(other_windows[i]))
      return fmt::format("window (unit {}, offset {}) differs", kept_windows[i].unit, kept_windows[i].offset);
  return std::nullopt;
}

// The deployment rows hold no timings: two results agree when their rows are equal.
std::optional<std::string> DeploymentDifference(std::span<const DeploymentRecord> kept,
                                                std::span<const DeploymentRecord> other) {
  if (kept.size() != other.size()) return fmt::format("{} vs {} deployment rows", kept.size(), other.size());
  for (std::size_t i = 0; i < kept.size(); ++i)
    if (kept[i] != other[i])
      return fmt::format("deployment (unit {}, offset {}) differs", kept[i].unit, kept[i].offset);
  return std::nullopt;
}

// The store being built; removed with its WAL files unless the merge completes.
class PartialStore {
 public:
  explicit PartialStore(const fs::path& out) : path_(out) { path_ += ".tmp-" + std::to_string(std::random_device{}()); }
  ~PartialStore() {
    if (path_.empty()) return;
    for (const char* suffix : {"", "-wal", "-shm"}) {
      std::error_code ignored;
      fs::remove(fs::path(path_.string() + suffix), ignored);
    }
  }
  PartialStore(const PartialStore&) = delete;
  PartialStore& operator=(const PartialStore&) = delete;

  const fs::path& path() const { return path_; }
  void RenameTo(const fs::path& out) {
    std::error_code error;
    fs::rename(path_, out, error);
    if (error) throw InputError(out.string(), "cannot rename the merged store into place: " + error.message());
    path_.clear();
  }

 private:
  fs::path path_;
};

}  // namespace

MergeSummary Store::Merge(std::span<const fs::path> shards, const fs::path& out) {
  if (shards.empty()) throw InputError(out.string(), "merge needs at least one shard");
  std::error_code ignored;
  if (fs::exists(out, ignored)) throw InputError(out.string(), "already exists; merge writes a new store");

  std::vector<Store> inputs;
  std::vector<RunRecord> runs;
  for (const fs::path& shard : shards) {
    inputs.push_back(Open(shard, OpenMode::kReadOnly));
    std::optional<RunRecord> run = inputs.back().Run();
    if (!run) throw InputError(shard.string(), "holds no experiment (no run was ever started in it)");
    if (!runs.empty() && run->experiment_name != runs.front().experiment_name)
      throw InputError("merge",
                       fmt::format("{} and {} hold different experiments ('{}', '{}')", shards.front().string(),
                                   shard.string(), runs.front().experiment_name, run->experiment_name));
    // The merged store has one current text: the shards' must agree (an edited file is run into
    // every shard before they are merged).
    if (!runs.empty() && run->experiment_sha256 != runs.front().experiment_sha256)
      throw InputError("merge",
                       fmt::format("{} and {} hold different versions of experiment '{}' (sha256 {}, {}): "
                                   "run the same file into every shard before merging",
                                   shards.front().string(), shard.string(), run->experiment_name,
                                   runs.front().experiment_sha256.substr(0, 12), run->experiment_sha256.substr(0, 12)));
    runs.push_back(std::move(*run));
  }

  PartialStore partial(out);
  MergeSummary summary;
  {
    Store merged = Open(partial.path(), OpenMode::kReadWrite);
    Impl& target = *merged.impl_;
    RunRecord run = runs.front();
    for (const RunRecord& other : runs) run.created_at = std::min(run.created_at, other.created_at);
    target.InsertRun(run);
    for (Store& input : inputs)
      for (const ExperimentVersion& version : input.impl_->ReadExperimentVersions())
        target.InsertExperimentVersion(version);

    std::map<std::string, std::size_t> source_of;  // run_id -> the shard its stored trial came from
    std::size_t rows = 0;
    for (std::size_t shard = 0; shard < inputs.size(); ++shard) {
      Impl& input = *inputs[shard].impl_;
      // A shard's sessions are copied with the first trial they wrote that the merge keeps.
      std::map<std::int64_t, SessionRecord> sessions;
      for (SessionRecord& session : input.ReadSessions()) sessions[session.session_id] = std::move(session);
      std::map<std::int64_t, std::int64_t> merged_session;
      const auto session_in_merged = [&](std::int64_t id) {
        auto [entry, inserted] = merged_session.try_emplace(id);
        if (inserted) {
          const SessionRecord& session = sessions.at(id);
          entry->second = target.InsertSession(session.started_at, session.experiment_sha256);
          target.InsertProvenance(entry->second, session.provenance);
        }
        return entry->second;
      };
      const auto take = [&](const StoredTrial& trial, std::span<const WindowRecord> windows) {
        target.ReplaceTrial(trial.record, session_in_merged(trial.session_id), windows,
                            input.ReadCurve(trial.record.run_id), input.ReadDeployment(trial.record.run_id));
        source_of[trial.record.run_id] = shard;
      };

      for (const StoredTrial& trial : input.ReadTrials()) {
        ++rows;
        const std::string& run_id = trial.record.run_id;
        const std::vector<WindowRecord> windows = input.ReadWindows(run_id);
        const auto source = source_of.find(run_id);
        if (source == source_of.end()) {
          take(trial, windows);
          continue;
        }
        if (trial.record.status == TrialStatus::kIncomplete) continue;  // the stored one is as good or better
        const TrialRecord kept = target.ReadTrial(run_id)->record;
        if (kept.status == TrialStatus::kIncomplete) {
          take(trial, windows);
          continue;
        }
        std::optional<std::string> difference =
            ResultDifference(kept, target.ReadWindows(run_id), trial.record, windows);
        if (!difference) difference = DeploymentDifference(target.ReadDeployment(run_id), input.ReadDeployment(run_id));
        if (difference)
          throw InputError("merge", fmt::format("run_id {} has different results in {} and {} ({})", run_id,
                                                shards[source->second].string(), shards[shard].string(), *difference));
      }
    }
    summary.trials = source_of.size();
    summary.duplicates = rows - source_of.size();
  }  // closing the last connection checkpoints the WAL into the file
  partial.RenameTo(out);
  return summary;
}

}  // namespace eqbench::store
