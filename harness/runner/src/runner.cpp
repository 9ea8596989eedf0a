#include "eqbench/runner/runner.hpp"

#include <unistd.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <deque>
#include <fstream>
#include <functional>
#include <limits>
#include <list>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>

#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/dataset.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/waveform_io.hpp"
#include "eqbench/eye/eye_labeler.hpp"
#include "eqbench/latent/latent_model.hpp"
#include "eqbench/latent/model_file.hpp"
#include "eqbench/process/worker_process.hpp"
#include "eqbench/runner/code_identity.hpp"
#include "eqbench/runner/folder_lock.hpp"
#include "eqbench/runner/plugins.hpp"
#include "eqbench/runner/worker.hpp"
#include "eqbench/sdk/text.hpp"

namespace eqbench::runner {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr auto kPollInterval = std::chrono::milliseconds(2);
constexpr auto kTickInterval = std::chrono::milliseconds(500);

// The signal that asked the run to stop (SIGINT or SIGTERM), 0 while it runs.
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void RequestStop(int signal) { g_stop_signal = signal; }

// SIGINT and SIGTERM ask the run loop to stop (instead of killing the process) while this lives.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction action {};
    action.sa_handler = RequestStop;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_int_);
    sigaction(SIGTERM, &action, &previous_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &previous_int_, nullptr);
    sigaction(SIGTERM, &previous_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

// The dataset of a preset, generated into `dir` once and reused by every resume.
Dataset GeneratedDataset(const fs::path& dir, const experiments::DatasetSpec& spec, RunObserver& observer) {
  if (!fs::exists(dir / "manifest.toml")) {
    GeneratorConfig config = experiments::GeneratorConfigOf(spec);
    eye::EyeOptions timing;
    timing.dt_ps = config.dt_ps;
    timing.ui_ps = config.ui_ps;
    config.mask_margin_probe = eye::MakeMaskMarginProbe(timing);
    WriteSyntheticDataset(dir, config, [&](int done, int total) { observer.DatasetProgress(done, total); });
  }
  Dataset dataset = Dataset::Load(dir);
  const DatasetManifest& m = dataset.manifest();
  bool same = m.preset == spec.preset && m.seed == spec.seed && dataset.unit_count() == spec.total_units() &&
              m.generator_version == kGeneratorVersion;
  for (const UnitInfo& unit : m.units) same = same && unit.samples == spec.samples_per_unit;
  for (std::size_t i = 0; same && i < m.units.size() && !spec.channel_files.empty(); ++i) {
    const ChannelFileInfo& channel = m.units[i].channel;
    same = channel.sha256 == spec.channel_sha256[i / static_cast<std::size_t>(spec.units_per_channel)] &&
           (spec.through == "auto" || channel.through == spec.through);
  }
  if (!same)
    throw InputError(dir.string(),
                     fmt::format("holds another dataset than the experiment's (preset {}, seed {}, {} units "
                                 "of {} samples, generator version {}, its channel files): remove it to "
                                 "regenerate",
                                 spec.preset, spec.seed, spec.total_units(), spec.samples_per_unit, kGeneratorVersion));
  return dataset;
}

store::TrialRecord CellRecord(const experiments::Experiment& experiment, const experiments::RunCell& cell) {
  store::TrialRecord record;
  record.run_id = cell.run_id;
  record.method_label = cell.row.label;
  record.plugin = cell.row.plugin;
  record.options_json = experiments::CanonicalJson(cell.row.options);
  record.equalizer = cell.equalizer;
  record.evaluator = cell.objective;
  record.scoring_evaluator = cell.scoring;
  record.data_split = experiment.splits[cell.split].label;
  record.repetition = static_cast<int>(cell.repetition);
  record.seed = cell.seed;
  record.status = store::TrialStatus::kIncomplete;
  record.started_at = store::Now();
  return record;
}

// The model file of a latent model for the cells of `split`.
fs::path ModelFile(const experiments::LatentModelRef& model, const fs::path& run_dir,
                   const experiments::DataSplit& split) {
  return fs::absolute(model.trained_by_run() ? model.TrainedFile(run_dir, split.label) : model.path).lexically_normal();
}

// The trial's latent model (its state; its objective when the cell's objective is latent).
std::optional<TrialLatent> CellLatent(const experiments::Experiment& experiment, const experiments::RunCell& cell,
                                      const fs::path& run_dir) {
  const experiments::LatentModelRef* model = experiment.latent.ModelOfCell(cell.objective);
  if (model == nullptr) return std::nullopt;
  const experiments::LatentSettings& settings = experiment.latent;
  return TrialLatent{.model = ModelFile(*model, run_dir, experiment.splits[cell.split]).string(),
                     .reward = settings.reward,
                     .distance = settings.DistanceOf(*model),
                     .mc_samples = static_cast<std::size_t>(settings.mc_samples),
                     .lambda_unc = settings.lambda_unc};
}

// A generated dataset exists only once the run has made it: its latent model files are checked then.
void CheckLatentModels(const experiments::Experiment& experiment, const Dataset& dataset) {
  latent::ModelExpectations expected;
  expected.dataset_checksum = dataset.manifest().Checksum();
  for (const experiments::LatentModelRef& model : experiment.latent.models)
    if (!model.trained_by_run()) latent::ReadModelHeader(model.path, expected);
}

// The encoder and windows of a model the run trains on `split`'s training units.
std::pair<latent::EncoderConfig, latent::WindowSetOptions> TrainingOf(const experiments::Experiment& experiment,
                                                                      const experiments::LatentModelRef& model,
                                                                      const experiments::DataSplit& split) {
  const experiments::EncoderTraining t = experiment.encoder_training.For(model);
  latent::EncoderConfig config;
  config.kind = *latent::KindFromName(model.train_kind);
  config.input = *latent::InputTransformFromName(t.input);
  config.input_length = experiment.windows.length;
  config.latent_dim = static_cast<std::size_t>(t.latent_dim);
  config.hidden1 = static_cast<std::size_t>(t.hidden);
  config.hidden2 = config.hidden1 / 2;
  config.beta = t.beta;
  config.lambda_area = t.lambda_area;
  config.epochs = static_cast<int>(t.epochs);
  config.seed = static_cast<std::uint64_t>(t.seed);
  latent::WindowSetOptions windows;
  windows.units = split.train_units;
  windows.windows_per_unit = static_cast<std::size_t>(t.windows_per_unit);
  windows.length = experiment.windows.length;
  windows.equalized_per_window = static_cast<std::size_t>(t.equalized_per_window);
  windows.validation_fraction = t.validation_fraction;
  // An encoder of a segmented experiment sees only the training and validation segments: never a
  // sample of a window it will be asked to score.
  if (experiment.segments.record.segmented())
    windows.record_samples = experiment.segments.record.Validation(experiment.dataset.samples_per_unit).end;
  windows.seed = config.seed;
  return {config, windows};
}

// Trains the models of [evaluators.latent] train that `cells` use, once per split, into
// DIR/models; a file an earlier run trained with the same settings is reused. Returns provenance
// lines (a diverged training is a result, recorded there, not an error).
std::map<std::string, std::string> TrainRunModels(const experiments::Experiment& experiment, const Dataset& dataset,
                                                  const fs::path& run_dir,
                                                  const std::vector<experiments::RunCell>& cells,
                                                  RunObserver& observer) {
  std::map<std::string, std::string> provenance;
  std::set<std::pair<std::string, std::size_t>> needed;  // (objective, split)
  for (const experiments::RunCell& cell : cells) {
    const experiments::LatentModelRef* model = experiment.latent.ModelOfCell(cell.objective);
    if (model != nullptr && model->trained_by_run() && !cell.plugin_missing)
      needed.emplace(model->objective, cell.split);
  }
  const auto trained_with = [&](const fs::path& file, const latent::WindowSetOptions& windows,
                                const latent::EncoderConfig& config) {
    try {
      return fs::exists(file) && latent::TrainedWith(latent::ReadModelHeader(file), dataset, windows, config);
    } catch (const InputError&) {
      return false;  // a damaged file is trained again
    }
  };
  std::vector<fs::path> ready;  // the model files of this run so far
  for (const auto& [objective, split_index] : needed) {
    const experiments::LatentModelRef& model = *experiment.latent.Find(objective);
    const experiments::DataSplit& split = experiment.splits[split_index];
    const fs::path file = ModelFile(model, run_dir, split);
    const std::string name = file.stem().string();
    const auto [config, windows] = TrainingOf(experiment, model, split);
    bool reuse = trained_with(file, windows, config);
    // Models of other names trained with the same settings on the same units are the same model
    // (Table VI's five distances, Table VIII's three splits): trained once, copied.
    if (!reuse) {
      for (const fs::path& earlier : ready) {
        if (!trained_with(earlier, windows, config)) continue;
        fs::create_directories(file.parent_path());
        fs::copy_file(earlier, file, fs::copy_options::overwrite_existing);
        reuse = true;
        break;
      }
    }
    if (reuse) {
      observer.ModelTraining(name, config.epochs, config.epochs, true);
    } else {
      fs::create_directories(file.parent_path());
      latent::TrainingCallbacks callbacks;
      callbacks.epoch_done = [&](const latent::EpochMetrics& m) {
        observer.ModelTraining(name, m.epoch, config.epochs, false);
      };
      latent::TrainOnDataset(dataset, windows, config, callbacks).model.Save(file);
    }
    ready.push_back(file);
    const latent::ModelHeader header = latent::ReadModelHeader(file);
    provenance["latent_model." + name] =
        fmt::format("{} {}, {} epochs{}", Sha256OfFile(file), file.string(), header.epochs_completed,
                    header.diverged_at_epoch ? fmt::format(", diverged in epoch {}", *header.diverged_at_epoch) : "");
  }
  return provenance;
}

// The deployment scoring of a cell: only a cell with a latent model has a sigma_unc.
std::optional<TrialDeployment> CellDeployment(const experiments::Experiment& experiment,
                                              const experiments::RunCell& cell) {
  if (!experiment.deployment || experiment.latent.ModelOfCell(cell.objective) == nullptr) return std::nullopt;
  return TrialDeployment{.draws = static_cast<std::size_t>(experiment.deployment->draws),
                         .noise_v = experiment.deployment->noise_v,
                         .jitter_ps = experiment.deployment->jitter_ps};
}

TrialSpec CellTrial(const experiments::Experiment& experiment, const experiments::RunCell& cell,
                    const fs::path& run_dir) {
  const experiments::DataSplit& split = experiment.splits[cell.split];
  return TrialSpec{
      .equalizer = cell.equalizer,
      .objective = experiments::IsLatentObjective(cell.objective) ? "latent" : cell.objective,
      .latent = CellLatent(experiment, cell, run_dir),
      .train_units = split.train_units,
      .test_units = split.test_units,
      .windows = experiment.windows,
      .segments = {.record = experiment.segments.record,
                   .train_windows_per_unit = static_cast<std::size_t>(experiment.segments.train_windows_per_unit),
                   .validation_windows_per_unit =
                       static_cast<std::size_t>(experiment.segments.validation_windows_per_unit)},
      .budget = static_cast<std::size_t>(experiment.budget),
      .seed = cell.seed,
      .observation_noise = split.observation_noise,
      .deployment = CellDeployment(experiment, cell)};
}

// The files one worker reads and writes in DIR/work.
struct WorkerFiles {
  fs::path request;
  fs::path result;
  fs::path log;

  WorkerFiles(const fs::path& work, const std::string& run_id)
      : request(work / (run_id + ".request.json")),
        result(work / (run_id + ".result.json")),
        log(work / (run_id + ".log")) {}

  // A failed trial's log stays when the plugin printed something: it may say why.
  void Remove(bool keep_log) const {
    std::error_code ignored;
    fs::remove(request, ignored);
    fs::remove(result, ignored);
    if (!keep_log || fs::file_size(log, ignored) == 0) fs::remove(log, ignored);
  }
};

// The memory this process may use: MemTotal, or the lowest limit of its memory cgroup and the
// cgroup's ancestors when lower (v2 memory.max, where "max" reads as no limit; v1
// memory.limit_in_bytes). 8 GiB when /proc tells nothing.
std::uint64_t MachineMemoryBytes() {
  std::uint64_t memory = std::numeric_limits<std::uint64_t>::max();
  std::ifstream meminfo("/proc/meminfo");
  for (std::string key; meminfo >> key;) {
    std::uint64_t kib = 0;
    if (key == "MemTotal:" && meminfo >> kib) memory = kib * 1024;
    meminfo.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  std::ifstream cgroup("/proc/self/cgroup");  // lines "0::/path" (v2) and "4:memory:/path" (v1)
  for (std::string line; std::getline(cgroup, line);) {
    const bool v2 = line.starts_with("0::");
    const std::size_t v1 = line.find(":memory:");
    if (!v2 && v1 == std::string::npos) continue;
    const fs::path root = v2 ? "/sys/fs/cgroup" : "/sys/fs/cgroup/memory";
    const std::string path = v2 ? line.substr(3) : line.substr(v1 + 8);
    for (fs::path group = (root / fs::path(path).relative_path()).lexically_normal();
         group.string().size() >= root.string().size(); group = group.parent_path()) {
      std::ifstream max(group / (v2 ? "memory.max" : "memory.limit_in_bytes"));
      std::uint64_t limit = 0;
      if (max >> limit && limit > 0) memory = std::min(memory, limit);
      if (group == root) break;
    }
  }
  return memory == std::numeric_limits<std::uint64_t>::max() ? std::uint64_t{8} << 30 : memory;
}

// What killed runs left in DIR/work: requests and results, with the temporary files of a result
// being written. Logs stay (a failed trial's log says why). Only the folder's lock holder calls it.
void RemoveLeftoverWorkFiles(const fs::path& work) {
  std::error_code error;
  std::vector<fs::path> leftovers;
  for (const fs::directory_entry& entry : fs::directory_iterator(work, error)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".request.json") != std::string::npos || name.find(".result.json") != std::string::npos)
      leftovers.push_back(entry.path());
  }
  for (const fs::path& file : leftovers) fs::remove(file, error);
}

// Profiles never share a run folder (their run_ids differ anyway; a report reads one profile).
void CheckProfile(const std::vector<store::SessionRecord>& sessions, const experiments::Experiment& experiment,
                  const fs::path& out) {
  auto describe = [](const std::string& profile) { return profile.empty() ? "no profile" : "profile " + profile; };
  for (const store::SessionRecord& session : sessions) {
    if (session.provenance.empty()) continue;  // stopped before it recorded anything: ran nothing
    const auto ran = session.provenance.find("profile");
    const std::string profile = ran != session.provenance.end() ? ran->second : "";
    if (profile != experiment.profile)
      throw InputError(out.string(), fmt::format("holds a run of this experiment with {}, not {}: choose another --out",
                                                 describe(profile), describe(experiment.profile)));
  }
}

// The code a cell runs now.
store::CodeIdentity CellCode(CodeIdentities& code, plugin_host::PluginHost& host,
                             const experiments::Experiment& experiment, const experiments::RunCell& cell) {
  return code.Of(host.Load(cell.row.plugin), experiment.latent.ModelOfCell(cell.objective) != nullptr,
                 cell.row.option_files);
}

// The finished cells of `cells` whose stored code differs from the current one. Throws
// ChangedCodeError naming each row with such cells unless `rerun` is set.
std::set<std::string> ChangedCells(const std::vector<experiments::RunCell>& cells,
                                   const std::map<std::string, store::TrialRecord>& finished,
                                   const std::function<store::CodeIdentity(const experiments::RunCell&)>& current,
                                   bool rerun, const fs::path& out) {
  struct RowChanges {
    std::string plugin;
    std::size_t cells = 0;
    std::set<std::string> changes;
  };
  std::vector<std::pair<std::string, RowChanges>> rows;  // in the matrix's order
  std::set<std::string> changed;
  for (const experiments::RunCell& cell : cells) {
    const auto stored = finished.find(cell.run_id);
    if (cell.plugin_missing || stored == finished.end()) continue;
    const std::vector<std::string> changes = CodeChanges(stored->second.code, current(cell));
    if (changes.empty()) continue;
    changed.insert(cell.run_id);
    auto row = std::find_if(rows.begin(), rows.end(), [&](const auto& r) { return r.first == cell.row.label; });
    if (row == rows.end())
      row = rows.insert(rows.end(), {cell.row.label, RowChanges{.plugin = cell.row.plugin, .cells = 0, .changes = {}}});
    ++row->second.cells;
    row->second.changes.insert(changes.begin(), changes.end());
  }
  if (changed.empty() || rerun) return changed;
  std::vector<std::string> lines;
  for (const auto& [label, row] : rows)
    lines.push_back(fmt::format("{}: row '{}' (plugin {}): {} finished cell{} computed by {}", out.string(), label,
                                row.plugin, row.cells, row.cells == 1 ? " was" : "s were",
                                fmt::join(row.changes, " and by ")));
  lines.push_back(
      fmt::format("{}: rerun exactly these cells with --rerun-changed (the others are kept), or choose "
                  "another --out",
                  out.string()));
  throw ChangedCodeError(std::move(lines));
}

// A row's options as its worker reads them: each file option as the path the experiment's value
// names (the worker runs in another folder; the run_id and seed keep the value as written).
nlohmann::json WorkerOptions(const experiments::MethodRow& row) {
  nlohmann::json options = row.options;
  for (const auto& [option, file] : row.option_files) options[option] = file.string();
  return options;
}

// The windows a trial scores, for checking that a worker's answer is complete.
std::size_t ScoredWindows(const TrialSpec& spec, const Dataset& dataset) {
  std::size_t windows = 0;
  for (int unit : spec.test_units)
    windows += spec.windows.Offsets(dataset.manifest().units.at(unit - 1).samples).size();
  return windows;
}

struct RunningCell {
  const experiments::RunCell* cell;
  store::TrialRecord record;
  std::string token;             // of this attempt: a report with another is not its
  std::size_t expected_windows;  // a complete answer scores these
  bool deployment;               // with a deployment row each
  WorkerFiles files;
  Clock::time_point start;
  process::WorkerProcess worker;
};

fs::path WorkFolder(const fs::path& out) { return out / "work"; }

std::string AbsolutePath(const fs::path& path) { return fs::absolute(path).lexically_normal().string(); }

// A worker's resident memory limit and what set it.
struct WorkerMemoryLimit {
  std::int64_t mb = 0;
  const char* source = "";  // "--memory-limit-mb", "memory_limit_mb" (the experiment's) or "default"
};

WorkerMemoryLimit WorkerMemoryLimitOf(const RunOptions& options, const experiments::Experiment& experiment) {
  if (options.memory_limit_mb) return {*options.memory_limit_mb, "--memory-limit-mb"};
  if (experiment.memory_limit_mb) return {*experiment.memory_limit_mb, "memory_limit_mb"};
  return {DefaultMemoryLimitMb(options.jobs), "default"};
}

// A session's provenance (docs/store.md): the machine, eqbench's code, the experiment file, its
// dataset and model files, and the run's settings; TrainRunModels and PluginProvenance add the rest.
std::map<std::string, std::string> SessionProvenance(const RunOptions& options,
                                                     const experiments::Experiment& experiment, CodeIdentities& code,
                                                     const Dataset& dataset, const WorkerMemoryLimit& memory_limit) {
  std::map<std::string, std::string> provenance = store::MachineProvenance();
  provenance["git_revision"] = SourceRevision();
  provenance["eqbench_worker"] = fmt::format("{} {}", code.WorkerSha256(), AbsolutePath(options.worker_executable));
  provenance["experiment_file"] = AbsolutePath(options.experiment);
  provenance["dataset"] = AbsolutePath(dataset.dir());
  provenance["dataset_checksum"] = dataset.manifest().Checksum();
  for (const experiments::LatentModelRef& model : experiment.latent.models)
    if (!model.trained_by_run())
      provenance["latent_model." + model.objective] = model.file_sha256 + " " + AbsolutePath(model.path);
  provenance["jobs"] = std::to_string(options.jobs);
  provenance["threads_per_worker"] = "1";  // the harness gives a trial one thread; a plugin may start more
  provenance["shard"] = options.shard.ToString();
  provenance["profile"] = experiment.profile;
  provenance["timeout_s"] = sdk::NumberText(options.timeout_s);
  provenance["memory_limit_mb"] = fmt::format("{} ({})", memory_limit.mb, memory_limit.source);
  return provenance;
}

// "plugin.<name>": the version and file of each installed plugin the rows use.
std::map<std::string, std::string> PluginProvenance(const experiments::Experiment& experiment,
                                                    plugin_host::PluginHost& host) {
  std::map<std::string, std::string> provenance;
  for (const experiments::MethodRow& row : experiment.Rows()) {
    if (experiment.IsMissing(row.plugin)) continue;
    const plugin_host::PluginInfo& plugin = host.Load(row.plugin);
    provenance["plugin." + plugin.name] = plugin.version + " " + plugin.file.string();
  }
  return provenance;
}

// Runs cells in fresh worker processes, `jobs` at a time, and writes each result to the store as
// its worker ends (docs/running.md, "Isolation"). SIGINT and SIGTERM stop it while it lives.
class WorkerPool {
 public:
  struct Settings {
    const RunOptions& options;
    const experiments::Experiment& experiment;
    const Dataset& dataset;
    const std::vector<fs::path>& plugin_folders;
    std::function<store::CodeIdentity(const experiments::RunCell&)> current_code;
    const std::set<std::string>& changed;  // finished cells rerun because their code changed
    std::uint64_t memory_limit_bytes;      // of each worker
  };

  WorkerPool(Settings settings, store::Store& store, RunObserver& observer)
      : settings_(std::move(settings)),
        work_(WorkFolder(settings_.options.out)),
        base_arguments_{"--parent", std::to_string(getpid())},
        store_(store),
        observer_(observer) {}

  // Runs the cells of `queue` until they are done or a stop signal arrives; then kills the running
  // workers and marks their cells incomplete. Counts into `summary`.
  void Run(std::deque<const experiments::RunCell*> queue, RunSummary& summary) {
    fs::create_directories(work_);
    progress_ = RunProgress{.cells = queue.size()};
    observer_.Started(progress_, summary.already_finished);
    Clock::time_point last_tick = Clock::now();
    while ((!queue.empty() || !running_.empty()) && g_stop_signal == 0) {
      while (static_cast<int>(running_.size()) < settings_.options.jobs && !queue.empty()) {
        Start(*queue.front());
        queue.pop_front();
      }
      progress_.running = running_.size();
      bool reaped = false;
      for (auto it = running_.begin(); it != running_.end();) {
        if (const std::optional<process::WorkerExit> exit = it->worker.Poll()) {
          Finish(*it, *exit, summary);
          it = running_.erase(it);
          reaped = true;
        } else {
          ++it;
        }
      }
      progress_.running = running_.size();
      if (Clock::now() - last_tick >= kTickInterval) {
        last_tick = Clock::now();
        observer_.Tick(progress_);
      }
      if (!reaped) std::this_thread::sleep_for(kPollInterval);
    }

    summary.stop_signal = g_stop_signal;
    const std::string reason = fmt::format("interrupted by {}", summary.stop_signal == SIGTERM ? "SIGTERM" : "SIGINT");
    for (RunningCell& interrupted : running_) {
      interrupted.worker.Kill();
      store_.MarkIncomplete(interrupted.cell->run_id, reason);
      interrupted.files.Remove(false);
      ++summary.interrupted;
    }
  }

 private:
  void Start(const experiments::RunCell& cell) {
    const RunOptions& options = settings_.options;
    const WorkerFiles files(work_, cell.run_id);
    files.Remove(false);  // what an earlier, interrupted attempt left
    store::TrialRecord record = CellRecord(settings_.experiment, cell);
    record.code = settings_.current_code(cell);
    const WorkerRequest request{.plugin = cell.row.plugin,
                                .options = WorkerOptions(cell.row),
                                .plugin_folders = settings_.plugin_folders,
                                .dataset = fs::absolute(settings_.dataset.dir()),
                                .trial = CellTrial(settings_.experiment, cell, options.out),
                                .token = NewAttemptToken()};
    WriteFileAtomically(files.request, request.ToJson().dump());
    if (settings_.changed.count(cell.run_id) != 0) {
      store_.RestartTrial(record);  // --rerun-changed: its old result goes
    } else {
      store_.StartTrial(record);
    }
    std::vector<std::string> arguments = base_arguments_;
    arguments.insert(arguments.end(), {"--request", files.request.string(), "--result", files.result.string()});
    process::WorkerProcess worker =
        process::WorkerProcess::Start(options.worker_executable, arguments, files.log,
                                      std::chrono::duration<double>(options.timeout_s), settings_.memory_limit_bytes);
    const std::size_t expected_windows = ScoredWindows(request.trial, settings_.dataset);
    running_.push_back(RunningCell{&cell, std::move(record), request.token, expected_windows,
                                   request.trial.deployment.has_value(), files, Clock::now(), std::move(worker)});
  }

  void Finish(RunningCell& done, const process::WorkerExit& exit, RunSummary& summary) {
    const double timeout_s = settings_.options.timeout_s;
    const double seconds = std::chrono::duration<double>(Clock::now() - done.start).count();
    // Never the exit status alone: the plugin can exit with any (docs/running.md, "Isolation").
    WorkerVerdict verdict = JudgeWorker(exit, ReadWorkerReport(done.files.result, done.token), done.expected_windows,
                                        done.deployment, process::LastLogLine(done.files.log), timeout_s);
    if (verdict.harness_failure) {
      store_.MarkIncomplete(done.cell->run_id, "the worker could not run: " + verdict.reason);
      throw std::runtime_error(fmt::format("the worker of cell {} ({}) could not run the trial: {}", done.cell->index,
                                           done.cell->run_id, verdict.reason));
    }
    TrialOutcome& outcome = verdict.outcome;
    if (!outcome.ok && outcome.total_time_s == 0.0) outcome.total_time_s = seconds;  // ended without an answer
    store::TrialRecord& record = done.record;
    record.status = outcome.ok ? store::TrialStatus::kOk : store::TrialStatus::kFailed;
    record.error = outcome.error;
    record.fit_time_s = outcome.fit_time_s;
    record.total_time_s = outcome.total_time_s;
    record.evaluations = outcome.evaluations;
    record.training_windows = outcome.training_windows;
    record.finished_at = store::Now();
    store_.WriteTrial(record, outcome.windows, outcome.curve, outcome.deployment);
    done.files.Remove(!outcome.ok);
    ++progress_.finished;
    (outcome.ok ? summary.ok : summary.failed) += 1;
    if (!outcome.ok) ++progress_.failed;
    observer_.CellFinished({.cell = done.cell, .status = record.status, .error = record.error, .seconds = seconds},
                           progress_);
  }

  Settings settings_;
  fs::path work_;
  std::vector<std::string> base_arguments_;
  store::Store& store_;
  RunObserver& observer_;
  RunProgress progress_;
  const StopSignals stop_signals_;  // destroyed after the workers below are killed
  std::list<RunningCell> running_;
};

}  // namespace

std::int64_t DefaultMemoryLimitMb(int jobs) {
  constexpr std::int64_t kFloorMb = 512;
  const std::uint64_t memory = MachineMemoryBytes();
  const auto share =
      static_cast<std::int64_t>(0.8 * static_cast<double>(memory) / (1024.0 * 1024.0) / std::max(jobs, 1));
  return std::clamp(share, kFloorMb, experiments::kMaxMemoryLimitMb);
}

ChangedCodeError::ChangedCodeError(std::vector<std::string> lines)
    : InputError("", fmt::format("{}", fmt::join(lines, "\n"))), lines_(std::move(lines)) {}

bool RunOptions::IsValid(std::string* error) const {
  auto fail = [error](std::string message) {
    if (error) *error = std::move(message);
    return false;
  };
  if (experiment.empty()) return fail("EXPERIMENT: missing");
  if (out.empty()) return fail("--out: missing");
  if (jobs < 1) return fail(fmt::format("--jobs: {} is not a number of workers (at least 1)", jobs));
  if (!(timeout_s > 0.0)) return fail(fmt::format("--timeout-s: {} is not a positive number of seconds", timeout_s));
  std::string shard_error;
  if (!shard.IsValid(&shard_error)) return fail("--shard: " + shard_error);
  if (worker_executable.empty()) return fail("the worker executable is not set");
  if (memory_limit_mb &&
      (*memory_limit_mb < experiments::kMinMemoryLimitMb || *memory_limit_mb > experiments::kMaxMemoryLimitMb))
    return fail(fmt::format("--memory-limit-mb: {} is not between {} and {} MiB", *memory_limit_mb,
                            experiments::kMinMemoryLimitMb, experiments::kMaxMemoryLimitMb));
  return true;
}

fs::path StorePath(const fs::path& dir) { return dir / "results.db"; }

struct Run::State {
  RunOptions options;
  std::unique_ptr<plugin_host::PluginHost> host;  // the experiment's plugin lookup refers to it
  std::string experiment_text;
  experiments::Experiment experiment;
  std::vector<experiments::RunCell> cells;
};

Run::Run(std::unique_ptr<State> state) : state_(std::move(state)) {}
Run::Run(Run&&) noexcept = default;
Run::~Run() = default;

const experiments::Experiment& Run::experiment() const { return state_->experiment; }
const std::vector<experiments::RunCell>& Run::cells() const { return state_->cells; }

std::string Run::RenderMatrix() const {
  return experiments::RenderRunMatrix(state_->experiment, state_->cells, state_->options.shard);
}

Run Run::Prepare(const RunOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("", error);
  auto state = std::make_unique<State>();
  state->options = options;
  state->host = std::make_unique<plugin_host::PluginHost>(options.plugin_folders);
  state->experiment_text = ReadFileBytes(options.experiment);
  experiments::LoadOptions load;
  load.find_plugin = PluginLookup(*state->host);
  load.objective_evaluators = {"eye", "latent"};
  load.profile = options.profile;
  state->experiment = experiments::ParseExperiment(state->experiment_text, options.experiment, load);
  state->cells = experiments::BuildRunMatrix(state->experiment);
  return Run(std::move(state));
}

RunSummary Run::Execute(RunObserver& observer) {
  const RunOptions& options = state_->options;
  const experiments::Experiment& experiment = state_->experiment;
  if (::access(options.worker_executable.c_str(), X_OK) != 0)
    throw std::runtime_error(
        fmt::format("the worker program {} is missing or not executable (build the eqbench-worker "
                    "target)",
                    options.worker_executable.string()));
  std::error_code created;
  fs::create_directories(options.out, created);
  if (created) throw InputError(options.out.string(), "cannot create the output folder: " + created.message());
  const FolderLock lock = FolderLock::Acquire(options.out);  // held until the run ends
  RemoveLeftoverWorkFiles(WorkFolder(options.out));
  store::Store store = store::Store::Open(StorePath(options.out), store::OpenMode::kReadWrite);
  CheckProfile(store.Sessions(), experiment, options.out);
  const std::vector<experiments::RunCell> shard_cells = experiments::CellsOfShard(state_->cells, options.shard);
  CodeIdentities code(options.worker_executable, SourceRevision());
  const auto current_code = [&](const experiments::RunCell& cell) {
    return CellCode(code, *state_->host, experiment, cell);
  };
  std::map<std::string, store::TrialRecord> finished;
  for (store::TrialRecord& trial : store.Trials())
    if (trial.status != store::TrialStatus::kIncomplete) finished.emplace(trial.run_id, std::move(trial));
  // Before anything is written: a refused resume leaves the store as it was.
  const std::set<std::string> changed =
      ChangedCells(shard_cells, finished, current_code, options.rerun_changed, options.out);
  store.BeginRun(experiment.name, state_->experiment_text);
  // At once, before the dataset and the models (minutes): `eqbench status` reads the experiment of
  // a running session by its file, profile and shard. The full provenance below updates both.
  store.RecordProvenance({{"profile", experiment.profile},
                          {"experiment_file", AbsolutePath(options.experiment)},
                          {"shard", options.shard.ToString()}});

  const Dataset dataset = experiment.dataset.generated()
                              ? GeneratedDataset(options.out / "dataset", experiment.dataset, observer)
                              : Dataset::Load(experiment.dataset.path);
  CheckLatentModels(experiment, dataset);
  const WorkerMemoryLimit memory_limit = WorkerMemoryLimitOf(options, experiment);
  std::map<std::string, std::string> provenance = SessionProvenance(options, experiment, code, dataset, memory_limit);
  provenance.merge(TrainRunModels(experiment, dataset, options.out, shard_cells, observer));
  provenance.merge(PluginProvenance(experiment, *state_->host));
  store.RecordProvenance(provenance);

  RunSummary summary;
  std::deque<const experiments::RunCell*> queue;
  for (const experiments::RunCell& cell : shard_cells) {
    ++summary.shard_cells;
    if (cell.plugin_missing) {
      ++summary.missing_plugin;
    } else if (finished.count(cell.run_id) != 0 && changed.count(cell.run_id) == 0) {
      ++summary.already_finished;
    } else {
      queue.push_back(&cell);
    }
  }
  summary.rerun_changed = changed.size();
  WorkerPool pool({.options = options,
                   .experiment = experiment,
                   .dataset = dataset,
                   .plugin_folders = state_->host->folders(),
                   .current_code = current_code,
                   .changed = changed,
                   .memory_limit_bytes = static_cast<std::uint64_t>(memory_limit.mb) << 20},
                  store, observer);
  pool.Run(std::move(queue), summary);
  return summary;
}

}  // namespace eqbench::runner
