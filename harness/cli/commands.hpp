// The subcommands of build/bin/eqbench, grouped by what they work on.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/eye/eye.hpp"

namespace eqbench::cli {

void AddDataCommands(CLI::App& app);    // data generate | info | window
void AddEyeCommands(CLI::App& app);     // eye, equalize, eye-report
void AddListCommand(CLI::App& app);     // list: plugins and evaluators
void AddStatsCommands(CLI::App& app);   // stats paired
void AddRunCommands(CLI::App& app);     // run, status, merge (and the internal worker)
void AddReportCommand(CLI::App& app);   // report: tables and figures of stored runs
void AddExportCommand(CLI::App& app);   // export: anytime traces for IOHanalyzer
void AddLatentCommands(CLI::App& app);  // encoder train, latent
void AddBenchCommand(CLI::App& app);    // bench: timing studies (docs/timing.md)

// Thrown by a command that has said what happened and must end with a status other than 0 or 2
// (an interrupted run: 128 + the signal; a worker that could not run its trial).
struct ExitStatus {
  int code;
};

// A field of an options struct and the flag that sets it.
struct FieldFlag {
  std::string_view field;
  std::string_view flag;
};

// An IsValid message that begins with a field's name ("latent_dim: 2000 is not in [1, 1024]") as
// an InputError naming the field's flag instead ("--latent-dim: 2000 is not in [1, 1024]"); a
// message about no listed field keeps `where`.
InputError FieldError(const std::string& message, std::span<const FieldFlag> flags, const std::string& where);

// Refuses a waveform output file whose extension eqbench does not write (.npy, .csv, .txt), naming
// the flag; commands call it before any work.
void CheckWaveformOutput(const std::string& flag, const std::string& path);

// The eye's default options on a record's time base.
inline eye::EyeOptions EyeTiming(double dt_ps, double ui_ps) {
  eye::EyeOptions options;
  options.dt_ps = dt_ps;
  options.ui_ps = ui_ps;
  return options;
}

}  // namespace eqbench::cli
