// The deployment and risk-return figures' data and scripts, from hand-made tables and series.
#include "deployment_figures.hpp"
#include "return_distribution_figure.hpp"

#include <gtest/gtest.h>

#include <set>

#include <sstream>
#include <string>
#include <vector>

#include "eqbench/sdk/metrics.hpp"
#include "eqbench/stats/descriptive.hpp"

namespace eqbench::plots {
namespace {

const std::string& DataOf(const Figure& figure, const std::string& file) {
  for (const auto& [name, contents] : figure.data)
    if (name == file) return contents;
  static const std::string none;
  ADD_FAILURE() << "no data file " << file;
  return none;
}

// Data lines (not comments, not blank) of one gnuplot index block.
std::vector<std::string> Block(const std::string& data, int index) {
  std::vector<std::string> lines;
  std::istringstream in(data);
  std::string line;
  int block = 0;
  int blank = 0;
  while (std::getline(in, line)) {
    if (line.empty()) {
      if (++blank == 2) ++block;
      continue;
    }
    blank = 0;
    if (line[0] != '#' && block == index) lines.push_back(line);
  }
  return lines;
}

report::DeploymentPoint Point(double sigma, std::optional<double> cvar05, report::DeploymentClass cls) {
  report::DeploymentPoint p;
  p.sigma_unc = sigma;
  p.cvar05 = cvar05;
  p.cvar10 = cvar05;
  p.worst = cvar05;
  p.cls = cls;
  return p;
}

TEST(DeploymentFigureTest, EveryConfigurationIsDrawnInItsClassAndTheSharesAddUp) {
  using C = report::DeploymentClass;
  report::DeploymentTable table;
  table.equalizer = "dfe4";
  table.objective = "latent";
  table.draws = 16;
  report::DeploymentRow a;
  a.label = "A";
  a.points = {Point(0.01, 40.0, C::kHighReliability), Point(0.021, 38.0, C::kModerateConfidence),
              Point(0.05, 10.0, C::kValidationRequired), Point(0.06, std::nullopt, C::kValidationRequired)};
  a.counts = {1, 1, 2};
  report::DeploymentRow b;
  b.label = "B";
  b.points = {Point(0.03, 20.0, C::kValidationRequired)};
  b.counts = {0, 0, 1};
  table.rows = {a, b};
  const FigureOrSkip built = DeploymentFigure(table, StoredRun{});
  ASSERT_TRUE(built.figure) << built.skipped.reason;
  const Figure& figure = *built.figure;
  EXPECT_EQ(figure.name, "deployment_dfe4");
  const std::string& points = DataOf(figure, "deployment_dfe4.dat");
  // Each block ends with a NaN line (so an empty class keeps its key entry).
  EXPECT_EQ(Block(points, 0), (std::vector<std::string>{"0.01 40 40 40 0", "NaN NaN NaN NaN -1"}));
  EXPECT_EQ(Block(points, 1), (std::vector<std::string>{"0.021 38 38 38 0", "NaN NaN NaN NaN -1"}));
  EXPECT_EQ(Block(points, 2), (std::vector<std::string>{"0.05 10 10 10 0", "0.03 20 20 20 1", "NaN NaN NaN NaN -1"}));
  const std::vector<std::string> classes = Block(DataOf(figure, "deployment_dfe4_classes.dat"), 0);
  EXPECT_EQ(classes, (std::vector<std::string>{"0 0 1 0.25 \"A\"", "0 1 1 0.25 \"A\"", "0 2 2 0.5 \"A\"",
                                               "1 0 0 0 \"B\"", "1 1 0 0 \"B\"", "1 2 1 1 \"B\""}));
  EXPECT_NE(figure.caption.find("1 configurations had no scored re-draw"), std::string::npos) << figure.caption;
  EXPECT_NE(figure.script.find("set arrow 2 from first 0.02"), std::string::npos);   // the High sigma cut-off
  EXPECT_NE(figure.script.find("set arrow 3 from first 0.024"), std::string::npos);  // the Moderate one
  EXPECT_NE(figure.script.find("graph 0, first 36 to"), std::string::npos);          // the threshold
  EXPECT_FALSE(DeploymentFigure(report::DeploymentTable{}, StoredRun{}).figure.has_value());
}

TEST(DeploymentFigureTest, RiskReturnHasOnePointPerRowAtItsMeanAndWorstTen) {
  EqualizerRun run;
  run.equalizer = "dfe4";
  Series a;
  a.label = "A";
  for (int i = 0; i < 20; ++i) a.improvements.push_back(30.0 + i);
  Series lonely;
  lonely.label = "one window";
  lonely.improvements = {5.0};
  run.series = {a, lonely};
  const FigureOrSkip built = RiskReturnFigure(run, StoredRun{}, ReportPlotOptions{});
  ASSERT_TRUE(built.figure);
  // Rows are named by their marker in the key, not by labels beside the points (which overlap).
  EXPECT_EQ(built.figure->script.find("with labels"), std::string::npos);
  EXPECT_NE(built.figure->script.find("with points " + StyleOf(0).Line() + " ps 1.8 lw 1.5 title \"A\""),
            std::string::npos)
      << built.figure->script;
  const std::vector<std::string> rows = Block(DataOf(*built.figure, "risk_return_dfe4.dat"), 0);
  ASSERT_EQ(rows.size(), 1u);  // a row needs two windows
  EXPECT_EQ(rows[0], "0 20 " + NumberText(stats::Mean(a.improvements)) + " " +
                         NumberText(stats::LowerTailCvar(a.improvements, 0.1)) + " " +
                         NumberText(stats::SampleStd(a.improvements)) + " \"A\"");
  run.series = {lonely};
  EXPECT_FALSE(RiskReturnFigure(run, StoredRun{}, ReportPlotOptions{}).figure.has_value());
}

TEST(DeploymentFigureTest, ReturnDistributionDrawsTheFirstCompleteRecordPerSeries) {
  const std::string predicted(sdk::metrics::kReturnQuantilePrefix);
  const std::string empirical(sdk::metrics::kEmpiricalReturnQuantilePrefix);
  EXPECT_TRUE(IsReturnDistributionMetric(predicted + "3"));
  EXPECT_TRUE(IsReturnDistributionMetric(empirical + "51"));
  EXPECT_FALSE(IsReturnDistributionMetric(sdk::metrics::kReturnKl));
  EXPECT_FALSE(IsReturnDistributionMetric(predicted));
  EXPECT_FALSE(IsReturnDistributionMetric(predicted + "2x"));
  EqualizerRun run;
  run.equalizer = "dfe4";
  Series learner;
  learner.label = "DR";
  std::vector<store::CurvePoint> curve = {{.step = 9, .metric = std::string(sdk::metrics::kActorLoss), .value = 1.0}};
  for (int i = 1; i <= 2; ++i) {
    curve.push_back({.step = 9, .metric = predicted + std::to_string(i), .value = 0.5 * i});
    curve.push_back({.step = 9, .metric = empirical + std::to_string(i), .value = 0.25 * i});
  }
  std::vector<store::CurvePoint> incomplete = {{.step = 9, .metric = predicted + "1", .value = 7.0}};
  learner.curves = {incomplete, curve, curve};
  Series search;
  search.label = "PSO";
  search.curves = {{{.step = 1, .metric = std::string(sdk::metrics::kBestSoFarImprovement), .value = 3.0}}};
  run.series = {search, learner};
  const FigureOrSkip built = ReturnDistributionFigure(run, StoredRun{});
  ASSERT_TRUE(built.figure) << built.skipped.reason;
  EXPECT_EQ(Block(DataOf(*built.figure, "return_distribution_dfe4.dat"), 0),
            (std::vector<std::string>{"1 0.25 0.5 0.25", "2 0.75 1 0.5"}));
  EXPECT_TRUE(Block(DataOf(*built.figure, "return_distribution_dfe4.dat"), 1).empty());  // one trial per series
  run.series = {search};
  EXPECT_FALSE(ReturnDistributionFigure(run, StoredRun{}).figure.has_value());
}

TEST(SeriesStyleTest, SixteenRowsDifferInColourAndMarkerAndInGreyscale) {
  std::set<std::pair<std::string, int>> colour_marker;
  std::set<std::pair<int, int>> marker_dash;  // what is left in greyscale besides lightness
  for (std::size_t k = 0; k < 16; ++k) {
    const SeriesStyle style = StyleOf(k);
    colour_marker.emplace(style.colour, style.point_type);
    marker_dash.emplace(style.point_type, style.dash_type);
    EXPECT_EQ(SeriesColour(k), style.colour);
  }
  EXPECT_EQ(colour_marker.size(), 16u);
  EXPECT_EQ(marker_dash.size(), 16u);
  EXPECT_NE(StyleOf(0).colour, StyleOf(8).colour) << "row 9 does not repeat row 1's colour";
}

TEST(ConvergenceFigureTest, OneShotMetricsArePointsAndTitlesAreWords) {
  EqualizerRun run;
  run.equalizer = "dfe4";
  Series learner;
  learner.label = "A2C";
  // Two trials: a curve over three epochs, and a value each trial records once, at its last epoch.
  const std::string validation(sdk::metrics::kValidationMeanImprovement), radius(sdk::metrics::kCertifiedRadius);
  learner.curves = {{{.step = 1, .metric = validation, .value = 1.0},
                     {.step = 2, .metric = validation, .value = 2.0},
                     {.step = 2, .metric = radius, .value = 0.5}},
                    {{.step = 1, .metric = validation, .value = 3.0},
                     {.step = 2, .metric = validation, .value = 4.0},
                     {.step = 5, .metric = radius, .value = 0.7}}};
  Series search;
  search.label = "PSO";
  search.curves = {{{.step = 1, .metric = std::string(sdk::metrics::kBestSoFarImprovement), .value = 3.0}}};
  run.series = {search, learner};
  const FigureOrSkip built = ConvergenceFigure(run, StoredRun{}, ReportPlotOptions{});
  ASSERT_TRUE(built.figure) << built.skipped.reason;
  const std::string& data = DataOf(*built.figure, "convergence_dfe4.dat");
  // The validation curve first, then the one-shot radius as one line (position 1 among the rows that
  // have it, mean, min, max, n).
  EXPECT_EQ(Block(data, 0), (std::vector<std::string>{"1 2 1 3 2", "2 3 2 4 2"}));
  EXPECT_EQ(Block(data, 1), (std::vector<std::string>{"1 0.6 0.5 0.7 2"}));
  EXPECT_TRUE(Block(data, 2).empty()) << "the search's best-so-far curve belongs to the fixed-budget figure";
  const std::string& script = built.figure->script;
  EXPECT_NE(script.find("index 1 using 1:2:3:4 with yerrorbars"), std::string::npos) << script;
  EXPECT_NE(script.find("\"Certified radius (once per trial)\""), std::string::npos);
  EXPECT_NE(script.find("\"Validation: mean gain over the centre parameters\""), std::string::npos);
  EXPECT_NE(script.find("set xtics 1\n"), std::string::npos) << "whole epochs on a short run's axis";
  EXPECT_NE(script.find("\"training epoch\""), std::string::npos);
  EXPECT_EQ(script.find(validation), std::string::npos) << "no snake_case in the figure";
  EXPECT_EQ(script.find("title \"PSO\""), std::string::npos) << "a row without a training curve has no key entry";
  run.series = {search};
  EXPECT_FALSE(ConvergenceFigure(run, StoredRun{}, ReportPlotOptions{}).figure.has_value());
}

}  // namespace
}  // namespace eqbench::plots
