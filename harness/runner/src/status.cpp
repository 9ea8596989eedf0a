// eqbench status: what a run folder's store holds, against the run matrix of its experiment.

#include <algorithm>
#include <set>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/experiments/stored_experiment.hpp"
#include "eqbench/runner/code_identity.hpp"
#include "eqbench/runner/runner.hpp"

namespace eqbench::runner {

namespace fs = std::filesystem;

StoreStatus ReadStoreStatus(const fs::path& dir) {
  const fs::path path = StorePath(dir);
  if (!fs::exists(path)) throw InputError(dir.string(), "no results.db: not a run folder");
  const store::Store store = store::Store::Open(path, store::OpenMode::kReadOnly);
  const std::optional<store::RunRecord> run = store.Run();
  if (!run) throw InputError(path.string(), "holds no run yet");
  const std::vector<store::SessionRecord> sessions = store.Sessions();
  const experiments::Experiment experiment = experiments::StoredExperiment(*run, sessions);

  StoreStatus status;
  status.experiment_name = run->experiment_name;
  std::set<std::string> shard_names;
  bool whole_matrix = sessions.empty();
  for (const store::SessionRecord& session : sessions) {
    const auto it = session.provenance.find("shard");
    if (it == session.provenance.end()) {
      whole_matrix = true;  // a merged store: its sessions came with it from every shard
    } else {
      shard_names.insert(it->second);
    }
  }
  status.shards.assign(shard_names.begin(), shard_names.end());
  std::vector<experiments::ShardSpec> shards;
  for (const std::string& name : status.shards) shards.push_back(experiments::ShardSpec::Parse(name));

  std::map<std::string, store::TrialRecord> trials;
  for (store::TrialRecord& trial : store.Trials()) trials.emplace(trial.run_id, std::move(trial));
  for (const experiments::MethodRow& row : experiment.Rows()) status.rows.push_back({.label = row.label});
  auto row_of = [&](const std::string& label) -> RowStatus& {
    return *std::find_if(status.rows.begin(), status.rows.end(), [&](const RowStatus& r) { return r.label == label; });
  };
  const auto count = [&](RowStatus& row, const store::TrialRecord& trial) {
    if (trial.status != store::TrialStatus::kIncomplete) ++row.code[DescribeCode(trial)];
    switch (trial.status) {
      case store::TrialStatus::kOk: ++row.ok; break;
      case store::TrialStatus::kFailed: ++row.failed; break;
      case store::TrialStatus::kIncomplete: ++row.incomplete; break;
    }
  };
  for (const experiments::RunCell& cell : experiments::BuildRunMatrix(experiment)) {
    const bool in_run = whole_matrix || std::any_of(shards.begin(), shards.end(), [&](const experiments::ShardSpec& s) {
                          return s.Takes(cell.index);
                        });
    const auto trial = trials.find(cell.run_id);
    RowStatus& row = row_of(cell.row.label);
    if (trial == trials.end()) {
      if (in_run) ++row.missing;
      continue;
    }
    count(row, trial->second);
    if (trial->second.status == store::TrialStatus::kFailed) ++status.failure_reasons[trial->second.error];
    trials.erase(trial);
  }
  for (const auto& [run_id, trial] : trials) {
    auto row = std::find_if(status.not_in_file.begin(), status.not_in_file.end(),
                            [&](const RowStatus& r) { return r.label == trial.method_label; });
    if (row == status.not_in_file.end()) row = status.not_in_file.insert(row, {.label = trial.method_label});
    count(*row, trial);
  }
  return status;
}

}  // namespace eqbench::runner
