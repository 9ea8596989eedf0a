// The experiment a run's store holds, read back for the commands that read a store (status,
// report, plots, export): beside the experiment files, so that they need no runner.
#pragma once

#include <filesystem>
#include <functional>
#include <vector>

#include "eqbench/experiments/experiment.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::experiments {

// The experiment stored in a run's store, parsed where it was first run from (the provenance's
// experiment_file: its relative paths resolve there); plugin options are not checked again (the
// store is about what ran, not about the plugins installed now). `read_dataset_shape` as in
// LoadOptions (empty: a dataset folder is loaded and checked). The profile is the one the
// sessions ran (provenance key "profile"). Throws InputError, also for sessions that ran
// different profiles (a merge of such shards).
Experiment StoredExperiment(const store::RunRecord& run, const std::vector<store::SessionRecord>& sessions,
                            std::function<DatasetShape(const std::filesystem::path&)> read_dataset_shape = {});

}  // namespace eqbench::experiments
