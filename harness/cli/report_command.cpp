// eqbench report DIR...: the comparison tables of stored runs (harness/report) and their figures
// (harness/plots), with an index.md that links the tables and shows the figures.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/plots/report_plots.hpp"
#include "eqbench/report/report.hpp"
#include "eqbench/runner/runner.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::cli {

namespace fs = std::filesystem;

namespace {

struct ReportFlags {
  std::vector<std::string> dirs;
  std::string formats = "md,tex,csv,json";
  std::string out;  // empty: DIR/tables for each DIR
  bool no_plots = false;
};

std::vector<report::Format> ParseFormats(const std::string& list) {
  std::vector<report::Format> formats;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, comma - start);
    const std::optional<report::Format> format = report::ParseFormat(name);
    if (!format) throw InputError("--format", fmt::format("'{}' is not a format (md, tex, csv, json)", name));
    if (std::find(formats.begin(), formats.end(), *format) == formats.end()) formats.push_back(*format);
    start = comma + 1;
  }
  return formats;
}

// A report's output folder while it is built: every file goes into a staging folder inside it
// (same file system, so the moves are renames), and only when all of them were written does
// Commit move them into place. Destroyed without a commit, it removes the staging folder, and the
// output folder too when it created it: a failed report leaves the folder as it was.
class StagedFolder {
 public:
  explicit StagedFolder(fs::path out) : out_(std::move(out)) {
    std::error_code error;
    for (fs::path missing = out_; !missing.empty() && !fs::exists(missing, error); missing = missing.parent_path())
      created_ = missing;  // the outermost folder this report creates
    stage_ = out_ / fmt::format(".eqbench-report-{}", getpid());
    fs::remove_all(stage_, error);
    for (const char* part : {"new", "old"}) {
      fs::create_directories(stage_ / part, error);
      if (error) {
        const std::string problem = "cannot create the output folder: " + error.message();
        if (!created_.empty()) fs::remove_all(created_, error);
        throw InputError(out_.string(), problem);
      }
    }
  }
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;
  ~StagedFolder() {
    std::error_code error;
    fs::remove_all(stage_, error);
    if (!committed_ && !created_.empty()) fs::remove_all(created_, error);
  }

  const fs::path& out() const { return out_; }
  fs::path files() const { return stage_ / "new"; }  // where the report writes

  // Where a staged file will be once committed.
  fs::path Final(const fs::path& staged) const { return out_ / staged.lexically_relative(files()); }

  // Moves every staged entry into the output folder, replacing an entry of the same name (moved
  // aside first, then removed); index.md goes last, once everything it lists is in place.
  void Commit() {
    std::vector<fs::path> entries;
    for (const fs::directory_entry& entry : fs::directory_iterator(files())) entries.push_back(entry.path());
    std::sort(entries.begin(), entries.end(), [](const fs::path& a, const fs::path& b) {
      return std::pair(a.filename() == "index.md", a) < std::pair(b.filename() == "index.md", b);
    });
    for (const fs::path& entry : entries) {
      const fs::path target = out_ / entry.filename();
      std::error_code error;
      if (fs::exists(fs::symlink_status(target))) fs::rename(target, stage_ / "old" / entry.filename(), error);
      if (!error) fs::rename(entry, target, error);
      if (error) throw InputError(target.string(), "cannot move the new report into place: " + error.message());
    }
    committed_ = true;
  }

 private:
  fs::path out_;
  fs::path stage_;
  fs::path created_;  // empty: the output folder existed
  bool committed_ = false;
};

// One run folder's tables and figures, written into `stage`; its section of the index and the
// files it wrote (where they will be).
struct RunReport {
  std::string experiment;
  std::string index_section;
  std::vector<fs::path> files;
  std::vector<std::string> notes;  // figures not drawn: said once the report is in place (a failed one says one line)
};

RunReport ReportRun(const fs::path& dir, const StagedFolder& stage, const std::vector<report::Format>& formats,
                    bool plots) {
  const store::Store store = store::Store::Open(runner::StorePath(dir), store::OpenMode::kReadOnly);
  const report::Report tables = report::BuildReport(store);
  RunReport run{tables.experiment, fmt::format("## {}\n\nTables:", tables.experiment), {}};
  for (const fs::path& file : report::WriteReport(tables, stage.files(), formats)) {
    run.files.push_back(stage.Final(file));
    run.index_section += fmt::format(" [{}]({})", file.extension().string().substr(1), file.filename().string());
  }
  run.index_section += "\n\n";
  if (!plots) {
    run.index_section += "Plots: not drawn (--no-plots).\n\n";
    return run;
  }
  // The figures of this experiment in a folder of their own beside the tables; their Markdown
  // links are relative to the output folder, where index.md is.
  const plots::ReportPlots figures =
      plots::WriteReportPlots(store, stage.files() / (tables.experiment + "-plots"), {}, &tables);
  for (const plots::PlotFile& plot : figures.plots) run.files.push_back(stage.Final(plot.png));
  for (const plots::SkippedPlot& skipped : figures.skipped)
    run.notes.push_back(fmt::format("eqbench report: plot {} skipped: {}", skipped.name, skipped.reason));
  run.index_section += figures.markdown + "\n";
  return run;
}

// index.md of an output folder: this report's experiments, then those of earlier reports into the
// same folder (their table files as found there), so that it lists every table in the folder.
std::string IndexText(const std::vector<RunReport>& runs, const fs::path& out) {
  std::string text = "# eqbench reports\n\nEvery column and test is explained in docs/reports.md.\n\n";
  std::map<std::string, std::vector<fs::path>> earlier = report::ReportFilesIn(out);
  for (const RunReport& run : runs) {
    text += run.index_section;
    // Files of this experiment in formats this report did not write, from an earlier one.
    std::string older;
    for (const fs::path& file : earlier[run.experiment])
      if (std::find(run.files.begin(), run.files.end(), file) == run.files.end())
        older += fmt::format(" [{}]({})", file.extension().string().substr(1), file.filename().string());
    if (!older.empty()) text += "Tables of an earlier report:" + older + "\n\n";
    earlier.erase(run.experiment);
  }
  for (const auto& [experiment, files] : earlier) {
    text += fmt::format("## {}\n\nTables (an earlier report):", experiment);
    for (const fs::path& file : files)
      text += fmt::format(" [{}]({})", file.extension().string().substr(1), file.filename().string());
    text += "\n\n";
    const std::string plots_index = experiment + "-plots/index.md";
    if (fs::exists(out / plots_index)) text += fmt::format("Plots: [{}]({})\n\n", plots_index, plots_index);
  }
  return text;
}

void Report(const ReportFlags& flags) {
  const std::vector<report::Format> formats = ParseFormats(flags.formats);
  // Several runs of one experiment into one folder would overwrite each other's files.
  std::map<fs::path, std::map<std::string, std::string>> experiments_in;
  std::vector<fs::path> outs;  // in the order of the DIRs
  std::map<fs::path, std::vector<std::string>> dirs_of;
  for (const std::string& dir : flags.dirs) {
    const fs::path out = flags.out.empty() ? fs::path(dir) / "tables" : fs::path(flags.out);
    if (!fs::is_directory(dir)) throw InputError(dir, "not a folder (give a run folder of eqbench run)");
    if (!fs::exists(runner::StorePath(dir))) throw InputError(dir, "no results.db: not a run folder");
    const store::Store store = store::Store::Open(runner::StorePath(dir), store::OpenMode::kReadOnly);
    const std::string name = store.Run() ? store.Run()->experiment_name : "";
    const auto [it, added] = experiments_in[out].emplace(name, dir);
    if (!added)
      throw InputError(dir, fmt::format("holds experiment '{}' as {} does: both reports would be written to {}", name,
                                        it->second, out.string()));
    if (dirs_of[out].empty()) outs.push_back(out);
    dirs_of[out].push_back(dir);
  }
  // Everything is built before anything is moved into place.
  std::vector<std::unique_ptr<StagedFolder>> stages;
  std::vector<std::vector<RunReport>> runs_of;
  for (const fs::path& out : outs) {
    stages.push_back(std::make_unique<StagedFolder>(out));
    std::vector<RunReport>& runs = runs_of.emplace_back();
    for (const std::string& dir : dirs_of[out])
      runs.push_back(ReportRun(dir, *stages.back(), formats, !flags.no_plots));
    WriteFileAtomically(stages.back()->files() / "index.md", IndexText(runs, out));
  }
  for (std::size_t i = 0; i < stages.size(); ++i) {
    stages[i]->Commit();
    for (const RunReport& run : runs_of[i]) {
      for (const std::string& note : run.notes) fmt::print(stderr, "{}\n", note);
      for (const fs::path& file : run.files) fmt::print("{}\n", file.string());
    }
    fmt::print("{}\n", (stages[i]->out() / "index.md").string());
  }
}

}  // namespace

void AddReportCommand(CLI::App& app) {
  auto* command = app.add_subcommand("report", "Comparison tables (and figures) of stored runs");
  auto flags = std::make_shared<ReportFlags>();
  command->add_option("DIR", flags->dirs, "Run folders (of eqbench run, or merged shards)")->required();
  command->add_option("--format", flags->formats, "Comma-separated formats: md, tex, csv, json")
      ->default_val("md,tex,csv,json");
  command->add_option("--out", flags->out, "Folder for the tables, figures and index.md (default: DIR/tables)");
  command->add_flag("--no-plots", flags->no_plots, "Write the tables only");
  command->callback([flags] { Report(*flags); });
}

}  // namespace eqbench::cli
