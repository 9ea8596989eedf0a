// Inside the signal-integrity figures (si_plots.hpp): one builder per kind of figure.
#pragma once

#include "eqbench/plots/si_plots.hpp"
#include "report_figures.hpp"

namespace eqbench::plots {

FigureOrSkip ChannelFigure(const UnitChannelPlot& plot, const StoredRun& stored);
// Throws InputError for a window the eye refuses.
FigureOrSkip BathtubFigure(const BathtubPlot& plot, const StoredRun& stored);

}  // namespace eqbench::plots
