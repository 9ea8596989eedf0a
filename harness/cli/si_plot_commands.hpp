// The signal-integrity figures of the data and eye commands (harness/plots/si_plots.hpp):
// `data info --plots` draws every unit's channel, `eye-report` its unit's channel and the bathtubs.
#pragma once

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "eqbench/datasets/dataset.hpp"
#include "eqbench/plots/si_plots.hpp"

namespace eqbench::cli {

// --channel: where the Touchstone file of a dataset generated on one is (its manifest keeps the
// name only); empty for none.
std::optional<std::filesystem::path> ChannelFlag(const std::string& channel);

// Every unit's channel figure into `out_dir`; an error for a unit that cannot be drawn (the
// user asked for them). Prints what was written.
void WriteDatasetChannelPlots(const Dataset& dataset, const std::filesystem::path& out_dir,
                              const std::optional<std::filesystem::path>& channel, std::FILE* listing);

// Writes `plots` into out_dir and prints to `listing` one line per figure drawn or skipped.
void WriteAndListSiPlots(const plots::SiPlots& plots, const std::filesystem::path& out_dir, std::FILE* listing);

}  // namespace eqbench::cli
