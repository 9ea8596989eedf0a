// An experiment file (TOML): what to run, on which data, how often, and what to compare against.
// Every key is documented in docs/experiments.md; LoadExperiment validates the whole file before
// any trial starts and refuses every problem with the file, line and key.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "eqbench/datasets/dataset.hpp"
#include "eqbench/sdk/options.hpp"

namespace eqbench::experiments {

// The dataset the trials run on: a folder on disk, or one the generator makes from a preset.
struct DatasetSpec {
  std::filesystem::path path;  // non-empty: a dataset folder (relative to the experiment file)
  std::string preset;          // otherwise: the generator preset, seed and size below
  std::uint64_t seed = 0;
  int units = 0;                     // a folder's unit count, or how many nominal units to generate
  int shifted_units = 0;             // generated only: units from the shifted corner after them
  std::size_t samples_per_unit = 0;  // a folder's shortest unit, or how many samples to generate
  std::string checksum;              // a folder's DatasetManifest::Checksum(); empty when generated
  // Generated on Touchstone files (`channels`, relative to the experiment file): units_per_channel
  // units on each, in order; `units` is their product.
  std::vector<std::filesystem::path> channel_files;
  std::vector<std::string> channel_sha256;  // each file's SHA-256: it enters the run_id
  int units_per_channel = 1;
  std::string through = "auto";  // auto, single-ended or differential

  bool generated() const { return path.empty(); }
  int total_units() const { return units + shifted_units; }
};

// [segments]: how every unit's record is cut into training, validation and scored windows, and how
// many training and validation windows the learning methods get per training unit.
struct Segments {
  RecordSegments record;                         // the fractions (unsegmented when record.train is 0)
  std::int64_t train_windows_per_unit = 256;     // distinct training windows, evenly spaced in the training segment
  std::int64_t validation_windows_per_unit = 8;  // validation windows, evenly spaced in the validation segment

  nlohmann::json ToJson() const;  // every field: it enters the run_id
};

// Which units the learning methods fit on and which units' windows every method is scored on.
struct DataSplit {
  std::string label;
  std::vector<int> train_units;  // 1-based, no repeats
  std::vector<int> test_units;
  // > 0: the method sees each test window with Gaussian noise of this rms relative to the window's
  // standard deviation added (its state and objective are of the noisy copy); the answer is scored
  // on the clean window (Table VIII). It enters the run_id, not the seed: the fit is the clean split's.
  double observation_noise = 0.0;
  // Empty: the split belongs to the experiment's main tables. Otherwise the title of a separate block
  // of tables its trials are reported in, never pooled with the main rows ("Robustness to a shifted
  // corner"); splits with the same block share its tables.
  std::string block;
  // Test units reported in a block of their own though scored by the split's trials (the same fit):
  // unit -> block title ([[split]] block_units). A unit not listed is in `block`.
  std::map<int, std::string> unit_blocks;

  // The block the windows of `unit` are reported in.
  const std::string& BlockOf(int unit) const {
    const auto found = unit_blocks.find(unit);
    return found == unit_blocks.end() ? block : found->second;
  }
  // Whether some test unit of the split is reported in `wanted`.
  bool Reaches(const std::string& wanted) const {
    for (int unit : test_units)
      if (BlockOf(unit) == wanted) return true;
    return false;
  }
};

// One set of option overrides of a method, reported as its own row.
struct MethodVariant {
  std::string label;
  nlohmann::json options = nlohmann::json::object();  // overrides, key by key
};

struct Method {
  std::string plugin;
  std::string label;
  nlohmann::json options = nlohmann::json::object();
  std::vector<MethodVariant> variants;  // empty: the method is one row
  std::string objective;  // one of the experiment's objectives: its rows run on it alone; empty: on every one
  std::string block;      // a block of tables its rows are reported in apart from the main rows; empty: main
  std::vector<std::string> file_options;  // the options its plugin declares as files (sdk::OptionType::kFile);
                                          // empty when the plugin is missing or was not asked
};

// A method with one of its variants applied: one row of the result tables.
struct MethodRow {
  std::size_t method = 0;  // index into Experiment::methods
  std::string plugin;
  std::string method_label;
  std::string variant_label;  // empty for a method without variants
  std::string label;          // "method/variant", or the method label alone
  nlohmann::json options;     // the method's options with the variant's overrides applied
  std::string objective;      // the method's objective; empty: every objective of the experiment
  std::string block;          // the method's block; empty: the main tables
  // Its file options as paths: each value, as written, against the experiment file's folder. The
  // run hands the plugin these paths and records each file's SHA-256 as part of the cell's code.
  std::map<std::string, std::filesystem::path> option_files;

  bool RunsOn(std::string_view cell_objective) const { return objective.empty() || objective == cell_objective; }
};

// Values published elsewhere (the paper) for one row and equalizer. Shown beside the harness's
// own numbers, never instead of them.
struct ReferenceValues {
  std::optional<double> mean_pct;         // mean window-area improvement, %
  std::optional<double> worst10_pct;      // lower-tail CVaR at alpha = 0.1, %
  std::optional<double> std_pct;          // standard deviation of the improvement, %
  std::optional<double> time_us;          // time per optimization, microseconds
  std::optional<double> rel_time;         // time relative to the source's first row
  std::map<std::string, double> columns;  // by [report] column spec ("worst5", "mean@noise-0.01")
};

// One column of [report] columns: a kind of ReportColumnKinds() (report_column_kinds.hpp), optionally restricted to the
// trials of one split ("kind@split-label").
struct ReportColumn {
  std::string spec;  // as written
  std::string kind;
  std::string split;  // empty: every split
};

// [report]: the columns of the experiment's main tables (docs/reports.md, "Columns of the
// ablation tables"). Without it the tables have the columns of Tables I and II.
struct ReportSettings {
  std::vector<ReportColumn> columns;
  std::string relative_to;  // the row convergence_rate divides by; empty: the baseline
  // One table per equalizer whose rows are every (objective, method row), labelled
  // "<row> [<objective>]" (Table VI: one latent model per distance). References, the baseline and
  // relative_to then name such labels.
  bool objectives_as_rows = false;

  bool custom() const { return !columns.empty(); }
};

struct References {
  std::string source;  // where the values come from, printed with them ("paper, Table I")
  std::map<std::string, std::map<std::string, ReferenceValues>> values;  // row label -> equalizer
};

// A method whose plugin is not installed: listed, and its cells are not run.
struct MissingPlugin {
  std::string plugin;
  std::string method_label;
  std::size_t line = 0;  // of the [[method]] table
};

// A model of the latent proxy (docs/latent.md) that an objective or the tasks' state uses: a model
// file, or an encoder the run trains on each split's training units ([encoder_training]).
struct LatentModelRef {
  std::string objective;                    // "latent" (the [evaluators.latent] model) or "latent:<name>"
  std::filesystem::path path;               // a model file (`eqbench encoder train`), relative to the experiment file
  std::string file_sha256;                  // the file's SHA-256: it enters the run_id
  std::vector<int> train_units;             // the units it was trained on: never a split's test unit
  std::string train_kind;                   // non-empty: the encoder kind the run trains (path, sha and units unused)
  std::optional<std::string> train_input;   // this model's [encoder_training] input, when it has its own
  std::optional<double> train_lambda_area;  // this model's [encoder_training] lambda_area, when it has its own
  std::string distance;                     // [evaluators.latent] distances.<name>; empty: LatentSettings::distance

  bool trained_by_run() const { return !train_kind.empty(); }
  // The model file of a model the run trains, for the split labelled `split`: DIR/models/<name>-<split>.model.
  std::filesystem::path TrainedFile(const std::filesystem::path& run_dir, const std::string& split) const;
};

// [encoder_training]: how the run trains the models of [evaluators.latent] train (a profile may
// replace it). Each is trained on its split's training units with `eqbench encoder train`'s code.
struct EncoderTraining {
  std::int64_t windows_per_unit = 500;
  std::int64_t equalized_per_window = 1;
  double validation_fraction = 0.1;
  std::int64_t epochs = 60;
  std::int64_t latent_dim = 11;
  std::int64_t hidden = 512;  // the first hidden layer; the second has half as many units
  double beta = 0.01;
  std::string input = "envelopes";  // raw (the paper), sorted, envelopes (docs/latent.md, "Input")
  double lambda_area = 1.0;         // the eye-area head's weight (0: none, as the paper)
  std::int64_t seed = 1;

  nlohmann::json ToJson() const;  // every field: it enters the run_id of the cells that use such a model
  // These settings with a trained model's own input and lambda_area, where it has them.
  EncoderTraining For(const LatentModelRef& model) const;
};

// [evaluators.latent]: the latent models and how a latent objective turns their statistics into a value.
struct LatentSettings {
  std::vector<LatentModelRef> models;
  std::string state;               // the objective name of the model whose statistics are every eye-objective
                                   // cell's task state; empty: those cells have no state
  std::string reward = "sw2-unc";  // "sw2-unc" (-D - lambda_unc sigma_unc) or "improvement" ((D_raw - D) / D_raw)
  std::string distance = "sw2";    // D: "sw2", "euclidean", "cosine", "mahalanobis", "mmd"
  std::int64_t mc_samples = 100;   // M
  double lambda_unc = 0.1;

  // The distance D of `model`'s objective: its own (distances.<name>) or the shared one.
  const std::string& DistanceOf(const LatentModelRef& model) const {
    return model.distance.empty() ? distance : model.distance;
  }
  // The model named by a latent objective ("latent" or "latent:<name>"), or nullptr.
  const LatentModelRef* Find(std::string_view objective) const;
  // The model a cell of `objective` uses: its own for a latent objective, the state model for the
  // others (nullptr when there is none).
  const LatentModelRef* ModelOfCell(std::string_view objective) const;
};

// [evaluators.deployment] (docs/experiments.md): per-window deployment scoring of every test
// window of a cell with a latent model: sigma_unc and the proxy's expected improvement of the
// equalized window, and the true-eye improvements of the same parameters under `draws` seeded
// re-draws of noise and timing jitter of the window (CVaR_0.05, CVaR_0.1, worst). The class
// thresholds are the report's (docs/reports.md, "Deployment classification").
struct DeploymentSettings {
  std::int64_t draws = 32;          // K re-draws per window
  std::optional<double> noise_v;    // rms of the added Gaussian noise; empty: each unit's generator noise_mv
  std::optional<double> jitter_ps;  // rms of the per-UI random delay; empty: each unit's generator rj_ps
  double threshold_pct = 36.0;      // the improvement a class promises (the paper's mu_threshold)
  double high_sigma = 0.02;         // High Reliability: sigma_unc below this
  double moderate_sigma = 0.024;    // Moderate Confidence: sigma_unc in [high_sigma, moderate_sigma)

  // What a stored result depends on (the draws and the perturbation; not the report's thresholds).
  nlohmann::json ToJson() const;
};

// "latent" and "latent:<name>" are latent objectives.
bool IsLatentObjective(std::string_view objective);

// The range of a worker's memory limit in MiB (`memory_limit_mb`, `eqbench run --memory-limit-mb`).
inline constexpr std::int64_t kMinMemoryLimitMb = 64;
inline constexpr std::int64_t kMaxMemoryLimitMb = std::int64_t{1} << 24;  // 16 TiB

struct Experiment {
  std::filesystem::path file;
  std::string name;
  std::string description;
  std::string profile;                // the [profile.<name>] applied; empty: the file has none
  std::vector<std::string> profiles;  // every profile the file defines, sorted by name
  DatasetSpec dataset;
  std::vector<DataSplit> splits;
  WindowSpec windows;                   // the scored windows, inside each record's scored segment
  Segments segments;                    // [segments]
  std::vector<std::string> equalizers;  // "dfe4", "ctle-dfe4"
  std::uint64_t master_seed = 0;
  std::vector<std::uint64_t> repetitions;        // the repetition numbers (1..n, or the listed seeds)
  std::vector<std::string> objectives;           // evaluators the methods optimize against
  std::string scoring = "eye";                   // the evaluator every answer is scored with
  LatentSettings latent;                         // [evaluators.latent]
  EncoderTraining encoder_training;              // [encoder_training]
  std::optional<DeploymentSettings> deployment;  // [evaluators.deployment]; empty: no deployment scoring
  std::int64_t budget = 0;                       // objective evaluations per window
  std::vector<Method> methods;
  std::string baseline;                         // a row label
  bool require_plugins = false;                 // a missing plugin is an error
  std::optional<std::int64_t> memory_limit_mb;  // a worker's memory limit (MiB); empty: the run's default.
                                                // How a cell is run, not what it computes: not in the run_id
  References references;
  ReportSettings report;               // [report]
  std::vector<MissingPlugin> missing;  // filled against the caller's plugin lookup

  // Every method and variant, in file order.
  std::vector<MethodRow> Rows() const;
  // True when the methods choose their own objectives (every method sets `objective`): the tables
  // then hold each row on its objective instead of one table per objective.
  bool RowObjectives() const;
  bool IsMissing(const std::string& plugin) const;
};

// What a caller's plugin says about one options set. `option` names the option the problem is
// about, or is empty when it concerns the set as a whole.
struct OptionsProblem {
  std::string option;
  std::string problem;
};

// An installed plugin, as far as the experiment needs it: a check of a complete options set (a
// method's options with one variant's overrides applied), nullopt when the set is accepted.
struct InstalledPlugin {
  std::function<std::optional<OptionsProblem>(const nlohmann::json& options)> check_options;
  // The options that name files (sdk::OptionType::kFile): every one an options set gives must be
  // a readable file, relative to the experiment file's folder.
  std::vector<std::string> file_options = {};
};

// A plugin whose options are checked against its SDK schema with sdk::ValidateOptions (unknown
// keys, wrong types, numbers out of range, unknown choices, missing required options), each
// problem naming its option; its file options are the schema's.
InstalledPlugin PluginWithSchema(sdk::OptionsSchema schema);

// The shape of a dataset folder: what validation needs without running anything.
struct DatasetShape {
  int units = 0;
  std::size_t shortest_unit_samples = 0;
  std::string checksum;
};

struct LoadOptions {
  // The plugin of a name, or nullopt when none is installed. Required.
  std::function<std::optional<InstalledPlugin>(std::string_view plugin)> find_plugin;
  // The objective evaluators this build has: "eye" always; "latent" (and every "latent:<name>")
  // when the caller can run the latent proxy.
  std::vector<std::string> objective_evaluators = {"eye"};
  // Reads a dataset folder's shape; empty: load it with Dataset::Load (checks every checksum).
  std::function<DatasetShape(const std::filesystem::path& dir)> read_dataset_shape;
  // The [profile.<name>] to apply (`eqbench run --profile`). Required when the file defines
  // profiles, refused when it defines none.
  std::string profile;

  bool IsValid(std::string* error) const;
};

// Reads and validates an experiment file. Throws InputError ("file:line: key: problem") for a
// bad file, and std::invalid_argument for invalid `options`.
Experiment LoadExperiment(const std::filesystem::path& file, const LoadOptions& options);

// As LoadExperiment, on text that `file` names in messages and resolves relative paths against.
Experiment ParseExperiment(std::string_view toml_text, const std::filesystem::path& file, const LoadOptions& options);

// The shape of a loaded dataset.
DatasetShape ShapeOf(const Dataset& dataset);

// The generator settings of a generated dataset spec (the caller sets the mask-margin probe).
GeneratorConfig GeneratorConfigOf(const DatasetSpec& dataset);

}  // namespace eqbench::experiments
