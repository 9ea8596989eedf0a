// eqbench encoder evaluate | table | sweep, added to the `encoder` command by AddLatentCommands.
#pragma once

#include <cstddef>

#include <CLI/CLI.hpp>

#include "encoder_metrics.hpp"

namespace eqbench::cli {

void AddEncoderCommands(CLI::App& encoder);
void AddEncoderSweepCommand(CLI::App& encoder);  // encoder_sweep.cpp

// The options of MeasureEncoder as flags (--windows-per-unit, --mc-samples, --fidelity-*), and
// their check (InputError naming the flag).
void AddMetricsOptions(CLI::App* command, EncoderMetricsOptions& options);
void CheckMetricsOptions(const EncoderMetricsOptions& options);

// --mc-samples in [2, latent::kMaxMcDropoutPasses], else InputError naming the flag and the range.
void CheckMcSamples(std::size_t passes);

}  // namespace eqbench::cli
