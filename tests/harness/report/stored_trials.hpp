// Test helper: stores written by hand for the report's tests. The run of an experiment text is
// begun as `eqbench run` begins it, and each cell of its run matrix gets the trial the runner
// would store for it, with windows whose numbers the test makes up (and checks the report against).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "../experiments/any_plugin.hpp"
#include "eqbench/experiments/experiment.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::report {

// A fresh folder under the system's temporary folder for one store, removed with the object.
struct StoreDir {
  explicit StoreDir(const std::string& prefix = "eqbench-report-store")
      : dir(std::filesystem::temp_directory_path() / (prefix + "-" + std::to_string(std::random_device{}()))) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~StoreDir() { std::filesystem::remove_all(dir); }
  StoreDir(const StoreDir&) = delete;
  StoreDir& operator=(const StoreDir&) = delete;

  std::filesystem::path db() const { return dir / "results.db"; }

  std::filesystem::path dir;
};

// A run begun in a store: the experiment (any plugin accepted), its cells, and the open store.
struct StoredRun {
  experiments::Experiment experiment;
  std::vector<experiments::RunCell> cells;
  store::Store store;
};

// Opens (creates) the store `db`, begins the run of `text` (`file` names it in parse errors) and
// records `provenance`.
inline StoredRun BeginStoredRun(const std::filesystem::path& db, const std::string& text,
                                const std::filesystem::path& file,
                                const std::map<std::string, std::string>& provenance) {
  experiments::Experiment experiment = experiments::ParseExperiment(text, file, experiments::testing::AnyPlugin());
  std::vector<experiments::RunCell> cells = experiments::BuildRunMatrix(experiment);
  store::Store store = store::Store::Open(db, store::OpenMode::kReadWrite);
  store.BeginRun(experiment.name, text);
  store.RecordProvenance(provenance);
  return {std::move(experiment), std::move(cells), std::move(store)};
}

// The trial of `cell` of `run` that ended ok: the cell's identity, no options, scored by the eye.
inline store::TrialRecord OkTrial(const StoredRun& run, const experiments::RunCell& cell) {
  store::TrialRecord trial;
  trial.run_id = cell.run_id;
  trial.method_label = cell.row.label;
  trial.plugin = cell.row.plugin;
  trial.options_json = "{}";
  trial.equalizer = cell.equalizer;
  trial.evaluator = cell.objective;
  trial.scoring_evaluator = "eye";
  trial.data_split = run.experiment.splits[cell.split].label;
  trial.repetition = static_cast<int>(cell.repetition);
  trial.seed = cell.seed;
  trial.status = store::TrialStatus::kOk;
  trial.started_at = store::Now();
  trial.finished_at = store::Now();
  return trial;
}

// A window of a raw eye area of 100 mV ps that the answer (every DFE-4 tap at 0.5) improved by
// `improvement` percent.
inline store::WindowRecord ScoredWindow(int unit, std::int64_t offset, double improvement, double time_us = 0.0) {
  store::WindowRecord w;
  w.unit = unit;
  w.offset = offset;
  w.raw_area_mv_ps = 100.0;
  w.improvement_percent = improvement;
  w.equalized_area_mv_ps = 100.0 + improvement;
  w.params = {0.5, 0.5, 0.5, 0.5};
  w.time_us = time_us;
  return w;
}

}  // namespace eqbench::report
