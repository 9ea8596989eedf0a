// The signal-integrity figures of `data info --plots` and `eye-report` (si_plot_commands.hpp).
#include "si_plot_commands.hpp"

#include <fmt/format.h>

#include "eqbench/datasets/input_error.hpp"

namespace eqbench::cli {

std::optional<std::filesystem::path> ChannelFlag(const std::string& channel) {
  if (channel.empty()) return std::nullopt;
  if (!std::filesystem::is_regular_file(channel)) throw InputError("--channel", channel + " is not a file");
  return std::filesystem::path(channel);
}

void WriteAndListSiPlots(const plots::SiPlots& plots, const std::filesystem::path& out_dir, std::FILE* listing) {
  const plots::ReportPlots written = plots::WriteSiPlots(plots, out_dir);
  for (const plots::PlotFile& plot : written.plots) fmt::print(listing, "wrote {}\n", plot.png.string());
  for (const plots::SkippedPlot& skipped : written.skipped)
    fmt::print(listing, "not drawn: {}: {}\n", skipped.name, skipped.reason);
}

void WriteDatasetChannelPlots(const Dataset& dataset, const std::filesystem::path& out_dir,
                              const std::optional<std::filesystem::path>& channel, std::FILE* listing) {
  plots::SiPlots plots{.source = dataset.dir(),
                       .command = "eqbench data info --plots",
                       .heading = fmt::format("Channels of {}", dataset.dir().filename().string()),
                       .channels = {},
                       .skipped = {},
                       .bathtub = std::nullopt};
  for (const UnitInfo& unit : dataset.manifest().units)
    plots.channels.push_back(plots::UnitChannelPlotOf(dataset, unit.unit, channel));
  WriteAndListSiPlots(plots, out_dir, listing);
}

}  // namespace eqbench::cli
