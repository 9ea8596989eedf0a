// eqbench report DIR...: the comparison tables of stored runs (harness/report) and their figures
// (harness/plots), with an index.md that links the tables and shows the figures.
#include <filesystem>
#include <map>
#include <memory>
#include <string>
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

// One run folder's tables, figures and its section of the index.
std::string ReportRun(const fs::path& dir, const fs::path& out, const std::vector<report::Format>& formats,
                      bool plots) {
  const fs::path path = runner::StorePath(dir);
  if (!fs::is_directory(dir)) throw InputError(dir.string(), "not a folder (give a run folder of eqbench run)");
  if (!fs::exists(path)) throw InputError(dir.string(), "no results.db: not a run folder");
  const store::Store store = store::Store::Open(path, store::OpenMode::kReadOnly);
  const report::Report tables = report::BuildReport(store);
  std::string index = fmt::format("## {}\n\nTables:", tables.experiment);
  for (const fs::path& file : report::WriteReport(tables, out, formats)) {
    fmt::print("{}\n", file.string());
    index += fmt::format(" [{}]({})", file.extension().string().substr(1), file.filename().string());
  }
  index += "\n\n";
  if (!plots) return index + "Plots: not drawn (--no-plots).\n\n";
  // The figures of this experiment in a folder of their own beside the tables; their Markdown
  // links are relative to `out`, where index.md is.
  const plots::ReportPlots figures = plots::WriteReportPlots(store, out / (tables.experiment + "-plots"));
  for (const plots::PlotFile& plot : figures.plots) fmt::print("{}\n", plot.png.string());
  for (const plots::SkippedPlot& skipped : figures.skipped)
    fmt::print(stderr, "eqbench report: plot {} skipped: {}\n", skipped.name, skipped.reason);
  return index + figures.markdown + "\n";
}

void Report(const ReportFlags& flags) {
  const std::vector<report::Format> formats = ParseFormats(flags.formats);
  // Several runs of one experiment into one folder would overwrite each other's files.
  std::map<fs::path, std::map<std::string, std::string>> experiments_in;
  std::map<fs::path, std::string> indexes;
  for (const std::string& dir : flags.dirs) {
    const fs::path out = flags.out.empty() ? fs::path(dir) / "tables" : fs::path(flags.out);
    if (fs::exists(runner::StorePath(dir))) {
      const store::Store store = store::Store::Open(runner::StorePath(dir), store::OpenMode::kReadOnly);
      const std::string name = store.Run() ? store.Run()->experiment_name : "";
      const auto [it, added] = experiments_in[out].emplace(name, dir);
      if (!added)
        throw InputError(dir, fmt::format("holds experiment '{}' as {} does: both reports would be written to {}",
                                          name, it->second, out.string()));
    }
    indexes[out] += ReportRun(dir, out, formats, !flags.no_plots);
  }
  for (const auto& [out, sections] : indexes) {
    const fs::path index = out / "index.md";
    WriteFileAtomically(index, "# eqbench reports\n\nEvery column and test is explained in docs/reports.md.\n\n" +
                                   sections);
    fmt::print("{}\n", index.string());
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
