// The report figures (report_plots.hpp): reads the run, builds each figure's script and data, runs
// gnuplot on it (its own process group, with a timeout), and writes index.md.
#include "eqbench/plots/report_plots.hpp"

#include <unistd.h>

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <system_error>
#include <thread>

#include "deployment_figures.hpp"
#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "eqbench/experiments/stored_experiment.hpp"
#include "eqbench/process/worker_process.hpp"
#include "report_figures.hpp"
#include "return_distribution_figure.hpp"

namespace eqbench::plots {

namespace fs = std::filesystem;

namespace {

constexpr auto kPollInterval = std::chrono::milliseconds(20);

// The last value a provenance key had over the sessions, or empty.
std::string ProvenanceValue(const std::vector<store::SessionRecord>& sessions, const std::string& key) {
  std::string value;
  for (const store::SessionRecord& session : sessions) {
    const auto it = session.provenance.find(key);
    if (it != session.provenance.end()) value = it->second;
  }
  return value;
}

// The dataset of the eye figures: the one the options name (its problems are the user's to fix),
// else the one the provenance names (gone or changed: the eye figures are skipped, and say why).
struct EyeDataset {
  std::optional<Dataset> dataset;
  std::string missing;
};

EyeDataset FindEyeDataset(const ReportPlotOptions& options, const std::vector<store::SessionRecord>& sessions,
                          const fs::path& store_path) {
  const std::string checksum = ProvenanceValue(sessions, "dataset_checksum");
  const auto checked = [&](Dataset dataset) -> EyeDataset {
    if (!checksum.empty() && dataset.manifest().Checksum() != checksum)
      return {std::nullopt, fmt::format("{}: not the dataset the run used (checksum {}, the store's {})",
                                        dataset.dir().string(), dataset.manifest().Checksum(), checksum)};
    return {std::move(dataset), {}};
  };
  if (!options.dataset.empty()) {
    EyeDataset found = checked(Dataset::Load(options.dataset));
    if (!found.dataset) throw InputError("", found.missing);  // the message names the folder
    return found;
  }
  const std::string recorded = ProvenanceValue(sessions, "dataset");
  if (recorded.empty())
    return {std::nullopt,
            fmt::format("{}: the provenance names no dataset folder, and the eye figures need the one the run used",
                        store_path.string())};
  try {
    return checked(Dataset::Load(recorded));
  } catch (const InputError& error) {
    return {std::nullopt, fmt::format("{} (the eye figures need the dataset the run used)", error.what())};
  }
}

// The gnuplot program to run, or why there is none.
struct Gnuplot {
  fs::path program;
  std::string missing;
};

bool IsExecutableFile(const fs::path& path) {
  std::error_code error;
  return fs::is_regular_file(path, error) && access(path.c_str(), X_OK) == 0;
}

Gnuplot FindGnuplot(const fs::path& program) {
  if (program.string().find('/') != std::string::npos) {
    if (IsExecutableFile(program)) return {fs::absolute(program), {}};
    return {{}, fmt::format("gnuplot program {} is not an executable file", program.string())};
  }
  const char* path = std::getenv("PATH");
  std::string_view folders = path == nullptr ? "" : path;
  while (true) {
    const std::size_t colon = folders.find(':');
    const std::string_view folder = folders.substr(0, colon);
    const fs::path candidate = fs::path(folder.empty() ? "." : std::string(folder)) / program;
    if (IsExecutableFile(candidate)) return {fs::absolute(candidate), {}};
    if (colon == std::string_view::npos) break;
    folders.remove_prefix(colon + 1);
  }
  return {{},
          fmt::format("{} not found on PATH (Debian: apt-get install gnuplot-nox); the scripts and data are "
                      "written, run them later",
                      program.string())};
}

void RemoveQuietly(const fs::path& path) {
  std::error_code ignored;
  fs::remove(path, ignored);
}

bool StartsWith(const fs::path& file, std::string_view prefix) {
  std::ifstream in(file, std::ios::binary);
  std::string head(prefix.size(), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  return in.gcount() == static_cast<std::streamsize>(prefix.size()) && head == prefix;
}

bool HoldsSvg(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return text.find("<svg") != std::string::npos && text.find("</svg>") != std::string::npos;
}

// Runs gnuplot on out_dir/NAME.gp, writing under temporary names that are renamed into place only
// when both files are complete; on any failure neither NAME.png nor NAME.svg remains. Returns the
// reason of a failure, or nothing.
std::optional<std::string> Draw(const Gnuplot& gnuplot, const fs::path& out_dir, const std::string& name,
                                double timeout_s) {
  const std::string stem = "." + name + ".partial";
  const fs::path png = out_dir / (name + ".png"), svg = out_dir / (name + ".svg");
  const fs::path partial_png = out_dir / (stem + ".png"), partial_svg = out_dir / (stem + ".svg");
  const fs::path log = out_dir / ("." + name + ".gnuplot.log");
  const auto clean = [&](bool failed) {
    for (const fs::path& file : {partial_png, partial_svg, log}) RemoveQuietly(file);
    if (failed)
      for (const fs::path& file : {png, svg}) RemoveQuietly(file);
  };
  clean(false);
  std::optional<std::string> problem;
  try {
    const std::vector<std::string> arguments = {
        "-e", fmt::format("cd {}; output_stem = {}", GnuplotQuote(out_dir.string()), GnuplotQuote(stem)),
        (out_dir / (name + ".gp")).string()};
    process::WorkerProcess drawing =
        process::WorkerProcess::Start(gnuplot.program, arguments, log, std::chrono::duration<double>(timeout_s));
    std::optional<process::WorkerExit> exit;
    while (!(exit = drawing.Poll())) std::this_thread::sleep_for(kPollInterval);
    if (!exit->exited || exit->status != 0) {
      const std::string said = process::LastLogLine(log);
      problem = fmt::format("gnuplot {}{}", exit->Describe(timeout_s), said.empty() ? "" : ": " + said);
    } else if (!StartsWith(partial_png, "\x89PNG\r\n\x1a\n")) {
      problem = "gnuplot wrote no PNG";
    } else if (!HoldsSvg(partial_svg)) {
      problem = "gnuplot wrote no complete SVG";
    } else {
      fs::rename(partial_png, png);
      fs::rename(partial_svg, svg);
    }
  } catch (const std::exception& error) {
    problem = fmt::format("cannot run {}: {}", gnuplot.program.string(), error.what());
  }
  clean(problem.has_value());
  return problem;
}

void WriteFigureFiles(const fs::path& out_dir, const Figure& figure) {
  for (const auto& [file, contents] : figure.data) WriteFileAtomically(out_dir / file, contents);
  WriteFileAtomically(out_dir / (figure.name + ".gp"), figure.script);
}

PlotFile PlotFileOf(const fs::path& out_dir, const Figure& figure) {
  PlotFile plot{.name = figure.name,
                .title = figure.title,
                .caption = figure.caption,
                .script = out_dir / (figure.name + ".gp"),
                .data = {},
                .png = {},
                .svg = {}};
  for (const auto& [file, contents] : figure.data) plot.data.push_back(out_dir / file);
  return plot;
}

// The "Plots" section; `prefix` is prepended to every file name (the folder seen from the page).
std::string Markdown(const ReportPlots& plots, const std::string& source, const std::string& prefix) {
  std::string text = fmt::format(
      "## Plots\n\nFigures of {}, drawn by gnuplot from the scripts beside them: edit a script or its data "
      "and run `gnuplot NAME.gp` in {} to redraw it. Every figure is also written as SVG.\n",
      source, prefix.empty() ? std::string("this folder") : "`" + prefix + "`");
  for (const PlotFile& plot : plots.plots) {
    text += fmt::format("\n### {}\n\n![{}]({}{})\n\n{}\n\n[SVG]({}{}) · [script]({}{})", plot.title, plot.title, prefix,
                        plot.png.filename().string(), plot.caption, prefix, plot.svg.filename().string(), prefix,
                        plot.script.filename().string());
    for (const fs::path& data : plot.data)
      text += fmt::format(" · [{}]({}{})", data.filename().string(), prefix, data.filename().string());
    text += "\n";
  }
  if (!plots.skipped.empty()) {
    text += "\n### Not drawn\n\n";
    for (const SkippedPlot& skipped : plots.skipped) text += fmt::format("- `{}`: {}\n", skipped.name, skipped.reason);
  }
  return text;
}

}  // namespace

FigureWriter::FigureWriter(const fs::path& out_dir, const ReportPlotOptions& options)
    : timeout_s_(options.gnuplot_timeout_s) {
  std::error_code created;
  fs::create_directories(out_dir, created);
  if (created) throw InputError(out_dir.string(), "cannot create the plots folder: " + created.message());
  folder_ = fs::absolute(out_dir).lexically_normal();
  const Gnuplot gnuplot = FindGnuplot(options.gnuplot);
  gnuplot_ = gnuplot.program;
  gnuplot_missing_ = gnuplot.missing;
}

void FigureWriter::Skip(SkippedPlot skipped) { plots_.skipped.push_back(std::move(skipped)); }

void FigureWriter::Add(FigureOrSkip built) {
  if (!built.figure) {
    Skip(std::move(built.skipped));
    return;
  }
  const Figure& figure = *built.figure;
  WriteFigureFiles(folder_, figure);
  const std::optional<std::string> problem =
      gnuplot_.empty() ? std::optional(gnuplot_missing_) : Draw({gnuplot_, {}}, folder_, figure.name, timeout_s_);
  if (problem) {
    // Draw removed them; with no gnuplot at all, the pictures of an earlier report would be stale.
    for (const char* extension : {".png", ".svg"}) RemoveQuietly(folder_ / (figure.name + extension));
    Skip({figure.name, *problem});
    return;
  }
  PlotFile plot = PlotFileOf(folder_, figure);
  plot.png = folder_ / (figure.name + ".png");
  plot.svg = folder_ / (figure.name + ".svg");
  plots_.plots.push_back(std::move(plot));
}

ReportPlots FigureWriter::Finish(const std::string& heading, const std::string& source) {
  plots_.index = folder_ / "index.md";
  WriteFileAtomically(plots_.index, "# " + heading + ": plots\n\n" + Markdown(plots_, source, ""));
  plots_.markdown = Markdown(plots_, source, folder_.filename().string() + "/");
  return plots_;
}

bool ReportPlotOptions::IsValid(std::string* error) const {
  const auto fail = [&](std::string message) {
    if (error != nullptr) *error = std::move(message);
    return false;
  };
  if (gnuplot.empty()) return fail("gnuplot: must name a program");
  if (!(gnuplot_timeout_s > 0.0) || !std::isfinite(gnuplot_timeout_s))
    return fail(fmt::format("gnuplot_timeout_s: {} is not a positive number of seconds", gnuplot_timeout_s));
  if (!(tail_alpha > 0.0 && tail_alpha <= 1.0)) return fail(fmt::format("tail_alpha: {} is not in (0, 1]", tail_alpha));
  if (histogram_bins < 1 || histogram_bins > 10000)
    return fail(fmt::format("histogram_bins: {} is not in 1..10000", histogram_bins));
  if (eye_window && (eye_window->first < 1 || eye_window->second < 0))
    return fail(fmt::format("eye_window: unit {} offset {} (units count from 1, offsets from 0)", eye_window->first,
                            eye_window->second));
  return true;
}

namespace {

// The deployment tables of the report (none without [evaluators.deployment]).
std::vector<report::DeploymentTable> StoredDeployment(const store::Store& store,
                                                      const experiments::Experiment& experiment) {
  std::map<std::string, store::TrialRecord> trials;
  for (store::TrialRecord& trial : store.Trials()) trials.emplace(trial.run_id, std::move(trial));
  return report::BuildDeployment(experiment, experiments::BuildRunMatrix(experiment), trials, store);
}

// A table's name in file names: its id without the experiment ("dfe4", "dfe4-robustness").
std::string TableSuffix(const report::Table& table, const std::string& experiment) {
  std::string suffix = table.id.starts_with(experiment + "-") ? table.id.substr(experiment.size() + 1) : table.id;
  return suffix == experiment ? table.equalizer : suffix;
}

}  // namespace

ReportPlots WriteReportPlots(const store::Store& store, const fs::path& out_dir, const ReportPlotOptions& options,
                             const report::Report* tables) {
  std::string invalid;
  if (!options.IsValid(&invalid)) throw InputError("report plots", invalid);
  const std::optional<store::RunRecord> run = store.Run();
  if (!run) throw InputError(store.path().string(), "holds no run yet");
  const std::vector<store::SessionRecord> sessions = store.Sessions();
  const EyeDataset eye_dataset = FindEyeDataset(options, sessions, store.path());
  // The experiment's dataset folder is the one loaded for the eyes: not loaded and checked twice.
  const auto shape = [&](const fs::path& dir) {
    std::error_code error;
    if (eye_dataset.dataset && fs::equivalent(dir, eye_dataset.dataset->dir(), error))
      return experiments::ShapeOf(*eye_dataset.dataset);
    return experiments::ShapeOf(Dataset::Load(dir));
  };
  const experiments::Experiment experiment = experiments::StoredExperiment(*run, sessions, shape);
  StoredRun stored;
  stored.experiment_name = experiment.name;
  stored.store_path = store.path();
  stored.window_length = experiment.windows.length;

  FigureWriter writer(out_dir, options);
  for (const std::string& name : experiment.equalizers) {
    const EqualizerRun equalizer = ReadEqualizerRun(store, experiment, name, options);
    if (equalizer.series.empty()) {
      writer.Skip({equalizer.equalizer, "no ok trial with this equalizer"});
      continue;
    }
    if (eye_dataset.dataset) {
      writer.Add(EyeFigure(equalizer, stored, *eye_dataset.dataset, options));
    } else {
      writer.Skip({"eye_" + equalizer.equalizer, eye_dataset.missing});
    }
    writer.Add(DistributionFigure(equalizer, stored, options));
    writer.Add(ConvergenceFigure(equalizer, stored, options));
    writer.Add(ParamsFigure(equalizer, stored, options));
    writer.Add(RiskReturnFigure(equalizer, stored, options));
    if (FigureOrSkip returns = ReturnDistributionFigure(equalizer, stored); returns.figure)
      writer.Add(std::move(returns));
  }
  std::optional<report::Report> built;
  if (tables == nullptr) tables = &built.emplace(report::BuildReport(store));
  for (const report::Table& table : tables->tables) {
    const std::string suffix = TableSuffix(table, experiment.name);
    writer.Add(FixedBudgetFigure(table, suffix, stored));
    writer.Add(RuntimeProfilesFigure(table, suffix, stored));
  }
  for (const report::DeploymentTable& table : StoredDeployment(store, experiment))
    writer.Add(DeploymentFigure(table, stored));
  return writer.Finish(experiment.name, fmt::format("experiment `{}`", experiment.name));
}

}  // namespace eqbench::plots
