// The deployment and risk-return figures (docs/reports.md, "Plots"):
//   deployment_<equalizer>  the paper's deployment figure: (a) every test configuration at
//                           (sigma_unc, CVaR_0.05) coloured by its class, the class boundaries
//                           drawn; (b) the share of each class per method;
//   risk_return_<equalizer> one point per method row at (Worst-10%, Mean) of its windows.
#pragma once

#include <vector>

#include "eqbench/report/deployment.hpp"
#include "report_figures.hpp"

namespace eqbench::plots {

FigureOrSkip DeploymentFigure(const report::DeploymentTable& table, const StoredRun& stored);
FigureOrSkip RiskReturnFigure(const EqualizerRun& run, const StoredRun& stored, const ReportPlotOptions& options);

}  // namespace eqbench::plots
