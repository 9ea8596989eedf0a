// The return distribution figure (docs/reports.md, "Plots"): return_distribution_<equalizer>, per
// series that recorded it (dr-ib-a2c after Fit), the critic's predicted return quantiles of one
// training state against the empirical quantiles of the rewards its policy's actions got there.
#pragma once

#include <string_view>

#include "report_figures.hpp"

namespace eqbench::plots {

// The curves this figure reads ("return_quantile_<i>", "empirical_return_quantile_<i>",
// eqbench/sdk/metrics.hpp): the convergence figure leaves them out (one point each, not a curve
// over training).
bool IsReturnDistributionMetric(std::string_view metric);

FigureOrSkip ReturnDistributionFigure(const EqualizerRun& run, const StoredRun& stored);

}  // namespace eqbench::plots
