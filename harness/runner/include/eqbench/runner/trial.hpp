// One trial, in process: fit the optimizer on the training units, optimize every evaluation window
// of the test units, and score every answer with the true eye of the equalized raw window.
// The worker process runs this; nothing here knows about processes or the store's file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eqbench/datasets/dataset.hpp"
#include "eqbench/sdk/optimizer.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::runner {

// The latent proxy model of a trial (docs/latent.md) and how a latent objective values its statistics.
struct TrialLatent {
  std::string model;               // the model file
  std::string reward = "sw2-unc";  // eqbench/latent/reward.hpp
  std::string distance = "sw2";    // eqbench/latent/geometry.hpp
  std::size_t mc_samples = 100;    // M
  double lambda_unc = 0.1;

  bool operator==(const TrialLatent&) const = default;
};

// The deployment scoring of a trial's test windows (eqbench/runner/deployment.hpp).
struct TrialDeployment {
  std::size_t draws = 32;           // K re-draws of noise and jitter per window
  std::optional<double> noise_v;    // empty: each unit's generator noise_mv
  std::optional<double> jitter_ps;  // empty: each unit's generator rj_ps

  bool operator==(const TrialDeployment&) const = default;
};

// Where a trial's windows lie in each record (docs/experiments.md, "Segments"): the learning
// methods' training and validation windows, and the scored windows of `TrialSpec::windows`.
struct TrialSegments {
  RecordSegments record;  // unsegmented: every kind of window from the whole record
  std::size_t train_windows_per_unit = 256;
  std::size_t validation_windows_per_unit = 8;

  bool operator==(const TrialSegments&) const = default;
};

// Everything a trial's result depends on besides the optimizer and the dataset.
struct TrialSpec {
  std::string equalizer;                      // "dfe4" or "ctle-dfe4"
  std::string objective = "eye";              // the evaluator the optimizer maximizes: "eye" or "latent"
  std::optional<TrialLatent> latent;          // the model whose statistics are every task's state (and, for
                                              // objective "latent", the objective); required by "latent"
  std::vector<int> train_units;               // 1-based; the optimizer's Fit sees these (learning methods)
  std::vector<int> test_units;                // 1-based; every window of these is optimized and scored
  WindowSpec windows;                         // the scored windows of each test unit, inside its scored segment
  TrialSegments segments;                     // the record layout and the Fit's training and validation windows
  std::size_t budget = 0;                     // objective evaluations per window (and per training task)
  std::uint64_t seed = 0;                     // the cell's seed: every random stream of the trial derives from it
  double observation_noise = 0.0;             // > 0: the optimizer sees each test window plus Gaussian noise of this
                                              // rms x the window's SD (ObservedWindow); it is scored on the clean one
  std::optional<TrialDeployment> deployment;  // score every test window for deployment; needs `latent`

  // True when the spec can run; otherwise false with a one-line reason naming the field.
  bool IsValid(std::string* error) const;
  nlohmann::json ToJson() const;
  // Throws InputError("trial spec", ...) for a malformed object.
  static TrialSpec FromJson(const nlohmann::json& json);
};

struct TrialOutcome {
  bool ok = false;
  std::string error;  // one line; why the trial failed
  double fit_time_s = 0.0;
  double total_time_s = 0.0;
  std::int64_t evaluations = 0;                     // fit and every window, as the objectives counted them
  std::int64_t training_windows = 0;                // distinct training windows the Fit drew; 0 without a Fit
  std::vector<store::WindowRecord> windows;         // every window when ok, none when failed
  std::vector<store::CurvePoint> curve;             // the Fit's training curve (learning methods), none when failed
  std::vector<store::DeploymentRecord> deployment;  // one per window when the spec asks for it and ok

  nlohmann::json ToJson() const;
  // Throws InputError("trial outcome", ...) for a malformed object.
  static TrialOutcome FromJson(const nlohmann::json& json);
};

// The random stream of the window of `unit` at `offset` of a trial.
// Hashing the position makes each window's answer independent of which windows ran before it.
std::uint64_t StreamSeed(std::uint64_t trial_seed, int unit, std::uint64_t offset);

// Why an answer cannot be scored (wrong length, a value that is NaN or outside [0, 1]), or empty.
std::string AnswerProblem(const std::vector<double>& params, std::size_t dim);

// Runs the trial. An exception from the optimizer, a failed status or an unusable answer ends it
// as a failed trial naming the window; it does not throw for anything the optimizer does. Throws
// InputError for a spec that does not fit `dataset` (a harness bug: the experiment was validated).
TrialOutcome RunTrial(const TrialSpec& spec, const Dataset& dataset, sdk::Optimizer& optimizer);

}  // namespace eqbench::runner
