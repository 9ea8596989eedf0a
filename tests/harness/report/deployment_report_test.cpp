// The deployment report: classes and quartiles on hand-made numbers, and BuildReport on a store
// written by hand with deployment rows (Table IX, counts, Pearson r, the promise check, the notes
// that say a class is empty) in every format.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../experiment_file.hpp"
#include "eqbench/experiments/experiment.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "eqbench/report/deployment.hpp"
#include "eqbench/report/report.hpp"
#include "eqbench/stats/correlation.hpp"
#include "eqbench/store/store.hpp"
#include "stored_trials.hpp"

namespace eqbench::report {
namespace {

namespace fs = std::filesystem;

TEST(DeploymentClassTest, ThePapersCriteriaOnHandMadeNumbers) {
  const DeploymentThresholds t;  // 36 %, 0.02, 0.024
  EXPECT_EQ(Classify(0.019, 36.0, 37.0, t), DeploymentClass::kHighReliability);
  EXPECT_EQ(Classify(0.019, 35.9, 40.0, t),
            DeploymentClass::kValidationRequired);  // CVaR_0.05 short; sigma too low for Moderate
  EXPECT_EQ(Classify(0.020, 50.0, 36.0, t), DeploymentClass::kModerateConfidence);  // sigma at the High cut-off
  EXPECT_EQ(Classify(0.0239, 20.0, 36.5, t), DeploymentClass::kModerateConfidence);
  EXPECT_EQ(Classify(0.024, 50.0, 50.0, t), DeploymentClass::kValidationRequired);
  EXPECT_EQ(Classify(0.022, 50.0, 35.0, t), DeploymentClass::kValidationRequired);
  EXPECT_EQ(Classify(0.001, std::nullopt, std::nullopt, t), DeploymentClass::kValidationRequired);  // no scored draw
  const DeploymentThresholds lax{.threshold_pct = 10.0, .high_sigma = 0.5, .moderate_sigma = 0.6};
  EXPECT_EQ(Classify(0.4, 11.0, 12.0, lax), DeploymentClass::kHighReliability);
}

DeploymentPoint Point(double sigma, std::optional<double> truth, std::optional<double> expected) {
  DeploymentPoint p;
  p.sigma_unc = sigma;
  p.true_improvement = truth;
  p.expected_improvement = expected;
  return p;
}

TEST(DeploymentClassTest, QuartilesAndCalibrationErrorOnHandMadeNumbers) {
  // Ten points in shuffled order: quartiles of 2, 3, 2, 3 (positions floor(q n / 4)).
  std::vector<DeploymentPoint> points;
  for (int i : {7, 2, 9, 0, 4, 1, 8, 3, 6, 5})
    points.push_back(Point(0.01 * (i + 1), 40.0 - i, i == 4 ? std::nullopt : std::optional(20.0 - i)));
  const std::vector<CalibrationQuartile> q = CalibrationQuartiles(points);
  ASSERT_EQ(q.size(), 4u);
  EXPECT_EQ(q[0].n, 2u);
  EXPECT_EQ(q[1].n, 3u);
  EXPECT_EQ(q[2].n, 2u);
  EXPECT_EQ(q[3].n, 3u);
  EXPECT_DOUBLE_EQ(q[0].sigma_low, 0.01);
  EXPECT_DOUBLE_EQ(q[0].sigma_high, 0.02);
  EXPECT_DOUBLE_EQ(q[3].sigma_high, 0.10);
  // Q1: i = 0, 1: true 39.5, expected 19.5; error 100 * 20 / 19.5.
  EXPECT_DOUBLE_EQ(*q[0].mean_true, 39.5);
  EXPECT_DOUBLE_EQ(*q[0].mean_expected, 19.5);
  EXPECT_NEAR(*q[0].calibration_error_pct, 100.0 * 20.0 / 19.5, 1e-12);
  // Q2: i = 2, 3, 4 with i = 4 lacking its expected value: the means use i = 2, 3.
  EXPECT_DOUBLE_EQ(*q[1].mean_true, 37.5);
  EXPECT_DOUBLE_EQ(*q[1].mean_expected, 17.5);
  // The paper's Q1 (42.8 vs 42.3) gives its 1.2 %.
  const std::vector<DeploymentPoint> paper(4, Point(0.01, 42.8, 42.3));
  EXPECT_NEAR(*CalibrationQuartiles(paper)[0].calibration_error_pct, 1.18, 0.005);
  EXPECT_TRUE(CalibrationQuartiles(std::vector<DeploymentPoint>(3, Point(0.01, 1.0, 1.0))).empty());
}

const std::string kExperiment = eqbench::testing::ExperimentFile("deploy")
                                    .Baseline("A")
                                    .Generated(8, 200000)
                                    .Windows(10)
                                    .Split("held-out", {1, 2, 3, 4, 5, 6}, {7, 8})
                                    .Objective("latent:ib")
                                    .Table(R"([evaluators.latent]
train = { ib = "ib" }
[evaluators.deployment]
draws = 16
threshold_pct = 30
)")
                                    .Method("a_plugin", "A")
                                    .Method("b_plugin", "B")
                                    .Text();

// Window k of unit u in row A: sigma 0.001 (k + 1), CVaR_0.05 = 25 + k, so k >= 5 is High
// Reliability (>= 30 % and sigma < 0.02); of those the worst draw is below 30 % for k = 5 only. Row B is
// never High: sigma 0.03 + 0.001 k (Validation Required throughout).
store::DeploymentRecord Row(const std::string& label, int unit, int k) {
  store::DeploymentRecord d;
  d.unit = unit;
  d.offset = 10000LL * k;
  const bool a = label == "A";
  d.sigma_unc = a ? 0.001 * (k + 1) : 0.03 + 0.001 * k;
  d.expected_improvement_percent = 10.0 + k;
  d.draws = 16;
  d.scored_draws = 16;
  d.cvar05_percent = 25.0 + k + (unit == 8 ? 0.5 : 0.0);
  d.cvar10_percent = *d.cvar05_percent + 1.0;
  d.worst_percent = *d.cvar05_percent - (k == 5 ? 1.0 : 0.0);
  d.mean_percent = *d.cvar05_percent + 5.0;
  return d;
}

void WriteRun(const fs::path& db) {
  StoredRun run = BeginStoredRun(db, kExperiment, "deploy.toml", {{"plugin.a_plugin", "1"}, {"plugin.b_plugin", "1"}});
  for (const experiments::RunCell& cell : run.cells) {
    std::vector<store::WindowRecord> windows;
    std::vector<store::DeploymentRecord> rows;
    for (int unit : {7, 8})
      for (int k = 0; k < 10; ++k) {
        windows.push_back(ScoredWindow(unit, 10000LL * k, 30.0 + k));
        rows.push_back(Row(cell.row.label, unit, k));
      }
    run.store.WriteTrial(OkTrial(run, cell), windows, {}, rows);
  }
}

TEST(DeploymentReportTest, BuildsTableNineTheClassesAndTheCheckFromTheStore) {
  const StoreDir dir;
  WriteRun(dir.db());
  const store::Store store = store::Store::Open(dir.db(), store::OpenMode::kReadOnly);
  const Report report = BuildReport(store, ReportOptions{.bootstrap_resamples = 100});
  ASSERT_EQ(report.deployment.size(), 1u);
  const DeploymentTable& table = report.deployment.front();
  EXPECT_EQ(table.draws, 16u);
  EXPECT_DOUBLE_EQ(table.thresholds.threshold_pct, 30.0);
  ASSERT_EQ(table.rows.size(), 2u);
  const DeploymentRow& a = table.rows[0];
  EXPECT_EQ(a.points.size(), 20u);
  EXPECT_EQ(a.counts[0], 10u);  // k = 5..9 on both units
  EXPECT_EQ(a.counts[1], 0u);
  EXPECT_EQ(a.counts[2], 10u);
  EXPECT_EQ(a.high_worst_below, 2u);  // k = 5: worst 29 (unit 7) and 29.5 (unit 8), below 30
  ASSERT_EQ(a.quartiles.size(), 4u);
  EXPECT_EQ(a.quartiles[0].n, 5u);
  // Q1 of A: sigma 0.001, 0.001, 0.002, 0.002, 0.003 -> k = 0, 0, 1, 1, 2.
  EXPECT_DOUBLE_EQ(*a.quartiles[0].mean_true, 30.0 + (0 + 0 + 1 + 1 + 2) / 5.0);
  EXPECT_DOUBLE_EQ(*a.quartiles[0].mean_expected, 10.0 + (0 + 0 + 1 + 1 + 2) / 5.0);
  std::vector<double> sigma;
  std::vector<double> cvar;
  for (const DeploymentPoint& p : a.points) {
    sigma.push_back(p.sigma_unc);
    cvar.push_back(*p.cvar10);
  }
  const stats::PearsonResult r = stats::Pearson(sigma, cvar);
  EXPECT_DOUBLE_EQ(*a.pearson_r, r.r);
  EXPECT_DOUBLE_EQ(*a.pearson_p, r.p);
  EXPECT_EQ(table.rows[1].counts[2], 20u);
  // No configuration of either row is Moderate Confidence: the report says so.
  bool said = false;
  for (const std::string& note : table.notes) said = said || note == "No configuration is Moderate Confidence.";
  EXPECT_TRUE(said);

  const std::string markdown = RenderMarkdown(report);
  EXPECT_NE(markdown.find("Table IX: uncertainty calibration, dfe4"), std::string::npos);
  EXPECT_NE(markdown.find("Reference: the paper's Table IX"), std::string::npos);
  EXPECT_NE(markdown.find("| A | 20 | 10 (50.0%) | 0 (0.0%) | 10 (50.0%) |"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("No configuration is Moderate Confidence."), std::string::npos);
  EXPECT_NE(markdown.find("paper, DR-IB-A2C (reference, not ours) | — | 58.3%"), std::string::npos);
  const std::string latex = RenderLatex(report);
  EXPECT_NE(latex.find("Deployment classification"), std::string::npos);
  EXPECT_EQ(latex.find("σ"), std::string::npos);  // pdflatex's default input does not know it
  EXPECT_NE(latex.find("$\\sigma$\\_unc"), std::string::npos);
  const nlohmann::json json = nlohmann::json::parse(RenderJson(report));
  ASSERT_EQ(json.at("deployment").size(), 1u);
  EXPECT_EQ(json.at("deployment")[0].at("rows")[0].at("high_reliability"), 10);
  EXPECT_EQ(json.at("deployment")[0].at("rows")[0].at("high_worst_below_threshold"), 2);
}

}  // namespace
}  // namespace eqbench::report
