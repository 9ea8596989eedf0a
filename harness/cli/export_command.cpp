// eqbench export DIR --format iohprofiler: a stored run's anytime traces in a format other tools
// read (harness/report/iohprofiler.hpp).
#include <filesystem>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "commands.hpp"
#include "eqbench/report/iohprofiler.hpp"
#include "eqbench/runner/runner.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::cli {

namespace fs = std::filesystem;

namespace {

struct ExportFlags {
  std::string dir;
  std::string format;
  std::string out;  // empty: DIR/<format>
};

void Export(const ExportFlags& flags) {
  if (flags.format != "iohprofiler")
    throw InputError("--format", fmt::format("'{}' is not an export format (iohprofiler)", flags.format));
  if (!fs::is_directory(flags.dir)) throw InputError(flags.dir, "not a folder (give a run folder of eqbench run)");
  if (!fs::exists(runner::StorePath(flags.dir))) throw InputError(flags.dir, "no results.db: not a run folder");
  const store::Store store = store::Store::Open(runner::StorePath(flags.dir), store::OpenMode::kReadOnly);
  const fs::path out = flags.out.empty() ? fs::path(flags.dir) / flags.format : fs::path(flags.out);
  const report::ExportSummary summary = report::WriteIohProfiler(store, out);
  for (const std::string& line : summary.left_out) fmt::print(stderr, "eqbench export: not exported: {}\n", line);
  fmt::print("{}: {} algorithms × {} functions, {} runs\n", summary.index.parent_path().string(), summary.algorithms,
             summary.functions, summary.runs);
}

}  // namespace

void AddExportCommand(CLI::App& app) {
  auto* command = app.add_subcommand("export", "A stored run's anytime traces for other tools (IOHanalyzer)");
  auto flags = std::make_shared<ExportFlags>();
  command->add_option("DIR", flags->dir, "Run folder (of eqbench run, or merged shards)")->required();
  command
      ->add_option("--format", flags->format,
                   "iohprofiler: every search trial's per-window best-so-far trace as IOHprofiler data, one "
                   "function per equalizer and unit, instances = windows, runs = seeds")
      ->required();
  command->add_option("--out", flags->out, "Folder to write (new, empty or an earlier export; default: DIR/<format>)");
  command->callback([flags] { Export(*flags); });
}

}  // namespace eqbench::cli
