// eqbench encoder evaluate | table | sweep, added to the `encoder` command by AddLatentCommands.
#pragma once

#include <CLI/CLI.hpp>

#include "encoder_metrics.hpp"

namespace eqbench::cli {

void AddEncoderCommands(CLI::App& encoder);
void AddEncoderSweepCommand(CLI::App& encoder);  // encoder_sweep.cpp

// The options of MeasureEncoder as flags (--windows-per-unit, --mc-samples, --fidelity-*), and
// their check (InputError naming the flag).
void AddMetricsOptions(CLI::App* command, EncoderMetricsOptions& options);
void CheckMetricsOptions(const EncoderMetricsOptions& options);

}  // namespace eqbench::cli
