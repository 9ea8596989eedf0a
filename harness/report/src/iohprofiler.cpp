// The IOHprofiler export (iohprofiler.hpp). The format as IOHanalyzer documents and reads it
// (inst/shiny-server/markdown/dataformat.md and R/readFiles.R of IOHprofiler/IOHanalyzer): an
// .info file of 3-line blocks (name = value pairs with funcId, DIM and algId; a line starting with
// '%'; the data file's relative path followed by "instance:evaluations|best f(x)" per run) and a
// .dat file whose runs each begin with the "function evaluation" header line, five columns, the
// third the best-so-far f(x), the last line of a run at its last evaluation.
#include "eqbench/report/iohprofiler.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <tuple>

#include <fmt/format.h>

#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/equalizers/equalizer.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "eqbench/experiments/stored_experiment.hpp"
#include "eqbench/eye/eye.hpp"
#include "slug.hpp"

namespace eqbench::report {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kIndexName = "eqbench-export.md";
constexpr std::string_view kDatHeader =
    "\"function evaluation\" \"current f(x)\" \"best-so-far f(x)\" \"current af(x)+b\" \"best af(x)+b\"";

struct ExportRun {
  std::int64_t offset = 0;
  std::uint64_t repetition = 0;
  std::int64_t evaluations = 0;
  std::vector<std::pair<std::int64_t, double>> steps;  // (evaluation, best improvement %)
};

struct Algorithm {
  std::string label;
  std::string plugin;
  std::map<std::pair<std::size_t, int>, std::vector<ExportRun>> runs;  // (equalizer index, unit) -> runs
};

// True when a unit is scored by more than one split: its runs would then be one function's twice.
bool SplitsShareUnits(const experiments::Experiment& experiment) {
  std::set<int> seen;
  for (const experiments::DataSplit& split : experiment.splits)
    for (int unit : split.test_units)
      if (!seen.insert(unit).second) return true;
  return false;
}

// An algorithm: the row's label, plus its objective where the experiment has several and its split
// where splits score the same unit.
std::string AlgorithmLabel(const experiments::Experiment& experiment, const experiments::RunCell& cell) {
  std::string label = cell.row.label;
  if (experiment.objectives.size() > 1) label += " [" + cell.objective + "]";
  if (SplitsShareUnits(experiment)) label += " (" + experiment.splits[cell.split].label + ")";
  return label;
}

// A value inside the .info header's quotes: IOHanalyzer splits the line at commas and strips quotes.
std::string InfoText(const std::string& text) {
  std::string out;
  for (char c : text) out += c == ',' ? ';' : (c == '\'' || c == '"' || c == '\n' || c == '\r') ? ' ' : c;
  return out;
}

// A folder name: lower-case letters, digits and '-'.
std::string Slug(const std::string& label) { return internal::Slug(label, "method"); }

std::string Number(double value) { return fmt::format("{}", value); }

// The data lines of one run: every improvement, then its last evaluation when it improved nothing.
std::string RunLines(const ExportRun& run) {
  std::string text = std::string(kDatHeader) + "\n";
  for (const auto& [evaluation, value] : run.steps)
    text += fmt::format("{0} {1} {1} {1} {1}\n", evaluation, Number(value));
  if (run.evaluations > run.steps.back().first)
    text += fmt::format("{0} {1} {1} {1} {1}\n", run.evaluations, Number(run.steps.back().second));
  return text;
}

bool IsEarlierExport(const fs::path& out) {
  std::error_code error;
  if (!fs::exists(out, error)) return true;
  if (!fs::is_directory(out, error)) return false;
  return fs::is_empty(out, error) || fs::is_regular_file(out / kIndexName, error);
}

}  // namespace

ExportSummary WriteIohProfiler(const store::Store& store, const fs::path& out) {
  const std::optional<store::RunRecord> run = store.Run();
  if (!run) throw InputError(store.path().string(), "holds no run yet");
  if (!IsEarlierExport(out))
    throw InputError(
        out.string(),
        fmt::format("exists and is not an earlier export (no {}): give a new or empty folder", kIndexName));
  const experiments::Experiment experiment = experiments::StoredExperiment(*run, store.Sessions());
  std::map<std::string, experiments::RunCell> cells;
  for (experiments::RunCell& cell : experiments::BuildRunMatrix(experiment))
    cells.emplace(cell.run_id, std::move(cell));

  ExportSummary summary;
  std::vector<Algorithm> algorithms;  // in the order of the run matrix
  std::map<std::string, std::string> left_out;
  std::vector<store::TrialRecord> trials = store.Trials();
  std::sort(trials.begin(), trials.end(), [&](const store::TrialRecord& a, const store::TrialRecord& b) {
    const auto index = [&](const store::TrialRecord& t) {
      const auto it = cells.find(t.run_id);
      return it == cells.end() ? cells.size() : it->second.index;
    };
    return index(a) < index(b);
  });
  for (const store::TrialRecord& trial : trials) {
    const auto cell = cells.find(trial.run_id);
    if (cell == cells.end() || trial.status != store::TrialStatus::kOk) continue;
    const std::string label = AlgorithmLabel(experiment, cell->second);
    if (trial.training_windows > 0) {
      left_out.emplace(label,
                       "a learning row: it answers each window at its inference cost, there is no search to trace");
      continue;
    }
    const std::size_t equalizer = static_cast<std::size_t>(
        std::find(experiment.equalizers.begin(), experiment.equalizers.end(), trial.equalizer) -
        experiment.equalizers.begin());
    auto algorithm =
        std::find_if(algorithms.begin(), algorithms.end(), [&](const Algorithm& a) { return a.label == label; });
    std::size_t traced = 0;
    for (const store::WindowRecord& w : store.WindowResults(trial.run_id)) {
      if (!w.improvement_percent || w.best_so_far.empty()) continue;
      ExportRun exported{
          .offset = w.offset, .repetition = cell->second.repetition, .evaluations = w.evaluations, .steps = {}};
      for (const store::TracePoint& p : w.best_so_far)
        exported.steps.emplace_back(p.evaluation, *eye::ImprovementPercent(w.raw_area_mv_ps, p.best_area_mv_ps));
      if (algorithm == algorithms.end()) {
        algorithms.push_back({label, trial.plugin, {}});
        algorithm = std::prev(algorithms.end());
      }
      algorithm->runs[{equalizer, w.unit}].push_back(std::move(exported));
      ++traced;
    }
    if (traced == 0 && algorithm == algorithms.end())
      left_out.emplace(label,
                       "no stored best-so-far trace (it evaluated no eye, or it optimized a latent objective, "
                       "whose values are no eye areas, or the store predates schema version 5)");
  }
  for (const Algorithm& a : algorithms) left_out.erase(a.label);
  if (algorithms.empty())
    throw InputError(store.path().string(), "has no ok search trial with a best-so-far trace to export");

  // Functions: (equalizer, unit) in the experiment's equalizer order, then by unit; instances: the
  // unit's windows by offset.
  std::map<std::pair<std::size_t, int>, std::set<std::int64_t>> functions;
  for (const Algorithm& a : algorithms)
    for (const auto& [function, runs] : a.runs)
      for (const ExportRun& r : runs) functions[function].insert(r.offset);
  std::map<std::pair<std::size_t, int>, int> function_id;
  for (const auto& [function, offsets] : functions)
    function_id.emplace(function, static_cast<int>(function_id.size()) + 1);
  const auto instance_of = [&](const std::pair<std::size_t, int>& function, std::int64_t offset) {
    const std::set<std::int64_t>& offsets = functions.at(function);
    return static_cast<int>(std::distance(offsets.begin(), offsets.find(offset))) + 1;
  };

  // Everything is written beside `out` and renamed into place at the end.
  const fs::path target = fs::absolute(out).lexically_normal();
  const fs::path stage =
      target.parent_path() / fmt::format(".{}.eqbench-export-{}", target.filename().string(), getpid());
  std::error_code error;
  fs::remove_all(stage, error);
  fs::create_directories(stage, error);
  if (error) throw InputError(out.string(), "cannot create the export folder: " + error.message());
  try {
    std::set<std::string> folders;
    std::string algorithm_rows;
    for (Algorithm& a : algorithms) {
      std::string folder = Slug(a.label);
      for (int k = 2; folders.contains(folder); ++k) folder = fmt::format("{}-{}", Slug(a.label), k);
      folders.insert(folder);
      std::size_t runs_written = 0;
      for (auto& [function, runs] : a.runs) {
        std::sort(runs.begin(), runs.end(), [](const ExportRun& x, const ExportRun& y) {
          return std::tie(x.offset, x.repetition) < std::tie(y.offset, y.repetition);
        });
        const int id = function_id.at(function);
        const std::string& equalizer = experiment.equalizers[function.first];
        const std::size_t dim = equalizers::MakeEqualizer(equalizer)->param_names().size();
        const std::string dat = fmt::format("data_f{0}/IOHprofiler_f{0}_DIM{1}.dat", id, dim);
        std::string info = fmt::format(
            "suite = 'eqbench', funcId = {}, funcName = '{}', DIM = {}, maximization = T, algId = '{}', algInfo = "
            "'{}'\n"
            "% eqbench export of experiment {}: f(x) = window-area improvement (%) of the best parameters evaluated so "
            "far "
            "over the raw window; instances = the unit's scored windows; runs = seeds; current f(x) = best-so-far f(x) "
            "(eqbench stores improvements only)\n{}",
            id, InfoText(fmt::format("{} unit {}", equalizer, function.second)), dim, InfoText(a.label),
            InfoText(fmt::format("plugin {}", a.plugin)), InfoText(experiment.name), dat);
        std::string lines;
        for (const ExportRun& r : runs) {
          info +=
              fmt::format(", {}:{}|{}", instance_of(function, r.offset), r.evaluations, Number(r.steps.back().second));
          lines += RunLines(r);
        }
        fs::create_directories((stage / folder / dat).parent_path());
        WriteFileAtomically(stage / folder / fmt::format("IOHprofiler_f{}.info", id), info + "\n");
        WriteFileAtomically(stage / folder / dat, lines);
        runs_written += runs.size();
      }
      algorithm_rows += fmt::format("| `{}` | {} | {} | {} |\n", folder, a.label, a.runs.size(), runs_written);
      summary.runs += runs_written;
    }
    std::string index = fmt::format(
        "# {}: IOHprofiler data\n\nWritten by `eqbench export --format iohprofiler` from {}. Load this folder in "
        "IOHanalyzer as it is (upload it zipped, or `DataSetList(\"{}\")` in R). f(x) is the window-area improvement "
        "(%) "
        "of the best parameters evaluated so far over the raw window, maximized; each function is one equalizer on one "
        "DRAM unit, its instances the unit's scored windows, its runs the seeds. Only improvements are stored, so the "
        "current f(x) columns repeat the best-so-far value. docs/reports.md, \"Export for IOHanalyzer\".\n\n"
        "## Algorithms\n\n| Folder | algId | Functions | Runs |\n|---|---|---:|---:|\n{}\n## Functions\n\n"
        "| funcId | Equalizer | Unit | DIM | Instances (window offsets in the unit's d_o record, in order) |\n"
        "|---:|---|---:|---:|---|\n",
        experiment.name, store.path().string(), target.filename().string(), algorithm_rows);
    for (const auto& [function, offsets] : functions) {
      const std::string& equalizer = experiment.equalizers[function.first];
      std::string list;
      int instance = 0;
      for (std::int64_t offset : offsets) {
        ++instance;  // its own statement: an argument beside `instance == 0` would be read in either order
        list += fmt::format("{}{}: {}", instance == 1 ? "" : ", ", instance, offset);
      }
      index += fmt::format("| {} | {} | {} | {} | {} |\n", function_id.at(function), equalizer, function.second,
                           equalizers::MakeEqualizer(equalizer)->param_names().size(), list);
    }
    if (!left_out.empty()) {
      index += "\n## Not exported\n\n";
      for (const auto& [label, reason] : left_out) {
        index += fmt::format("- {}: {}\n", label, reason);
        summary.left_out.push_back(fmt::format("{}: {}", label, reason));
      }
    }
    WriteFileAtomically(stage / kIndexName, index);
    // Replace an earlier export as a whole: moved aside, the new one renamed in, the old removed.
    const fs::path old = stage.string() + ".old";
    fs::remove_all(old, error);
    if (fs::exists(target)) fs::rename(target, old);
    fs::rename(stage, target);
    fs::remove_all(old, error);
  } catch (const std::filesystem::filesystem_error& e) {
    fs::remove_all(stage, error);
    throw InputError(out.string(), fmt::format("cannot write the export: {}", e.code().message()));
  } catch (...) {
    fs::remove_all(stage, error);
    throw;
  }
  summary.algorithms = algorithms.size();
  summary.functions = functions.size();
  summary.index = target / kIndexName;
  return summary;
}

}  // namespace eqbench::report
