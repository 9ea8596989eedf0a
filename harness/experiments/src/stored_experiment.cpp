#include "eqbench/experiments/stored_experiment.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <optional>
#include <set>
#include <string>
#include <string_view>

#include "eqbench/datasets/input_error.hpp"

namespace eqbench::experiments {

namespace fs = std::filesystem;

Experiment StoredExperiment(const store::RunRecord& run, const std::vector<store::SessionRecord>& sessions,
                            std::function<DatasetShape(const fs::path&)> read_dataset_shape) {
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
  LoadOptions load;
  load.find_plugin = [](std::string_view) {
    return InstalledPlugin{.check_options = [](const nlohmann::json&) { return std::optional<OptionsProblem>(); }};
  };
  load.read_dataset_shape = std::move(read_dataset_shape);
  load.objective_evaluators = {"eye", "latent"};  // a latent objective's models are read again (their run_ids)
  if (!profiles.empty()) load.profile = *profiles.begin();
  return ParseExperiment(run.experiment_text, file, load);
}

}  // namespace eqbench::experiments
