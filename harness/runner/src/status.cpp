// eqbench status: what a run folder's store holds, against the run matrix of its experiment.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <set>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/runner/code_identity.hpp"
#include "eqbench/runner/runner.hpp"

namespace eqbench::runner {

namespace fs = std::filesystem;

experiments::Experiment StoredExperiment(const store::RunRecord& run, const std::vector<store::SessionRecord>& sessions,
                                         std::function<experiments::DatasetShape(const fs::path&)> read_dataset_shape) {
  fs::path file = run.experiment_name + ".toml";
  std::set<std::string> profiles;
  for (const store::SessionRecord& session : sessions) {
    const auto it = session.provenance.find("experiment_file");
    if (it != session.provenance.end()) file = it->second;
    const auto profile = session.provenance.find("profile");
    // A session that stopped before recording its provenance ran nothing.
    if (!session.provenance.empty()) profiles.insert(profile != session.provenance.end() ? profile->second : "");
  }
  if (profiles.size() > 1)
    throw InputError(run.experiment_name, fmt::format("the store's sessions ran different profiles ({}): runs of "
                                                      "different profiles cannot be read as one",
                                                      fmt::join(profiles, ", ")));
  experiments::LoadOptions load;
  load.find_plugin = [](std::string_view) {
    return experiments::InstalledPlugin{.check_options = [](const nlohmann::json&) {
      return std::optional<experiments::OptionsProblem>();
    }};
  };
  load.read_dataset_shape = std::move(read_dataset_shape);
  load.objective_evaluators = {"eye", "latent"};  // a latent objective's models are read again (their run_ids)
  if (!profiles.empty()) load.profile = *profiles.begin();
  return experiments::ParseExperiment(run.experiment_text, file, load);
}

StoreStatus ReadStoreStatus(const fs::path& dir) {
  const fs::path path = StorePath(dir);
  if (!fs::exists(path)) throw InputError(dir.string(), "no results.db: not a run folder");
  const store::Store store = store::Store::Open(path, store::OpenMode::kReadOnly);
  const std::optional<store::RunRecord> run = store.Run();
  if (!run) throw InputError(path.string(), "holds no run yet");
  const std::vector<store::SessionRecord> sessions = store.Sessions();
  const experiments::Experiment experiment = StoredExperiment(*run, sessions);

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
