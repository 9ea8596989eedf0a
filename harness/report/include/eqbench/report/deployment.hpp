// The report's uncertainty calibration (the paper's Table IX) and deployment classification
// (docs/reports.md, "Deployment classification"), from the deployment rows the runner stores for
// the test windows of cells with a latent model ([evaluators.deployment]). A "configuration" is
// one test window with the parameters a method chose for it.
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "eqbench/experiments/experiment.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::report {

enum class DeploymentClass { kHighReliability, kModerateConfidence, kValidationRequired };
inline constexpr std::size_t kDeploymentClasses = 3;
// "High Reliability", "Moderate Confidence", "Validation Required".
std::string_view ToString(DeploymentClass c);

struct DeploymentThresholds {
  double threshold_pct = 36.0;
  double high_sigma = 0.02;
  double moderate_sigma = 0.024;
};

// High Reliability: CVaR_0.05 >= threshold and sigma < high_sigma; Moderate Confidence:
// CVaR_0.1 >= threshold and high_sigma <= sigma < moderate_sigma; Validation Required otherwise
// (also when no draw could be scored, so no CVaR exists).
DeploymentClass Classify(double sigma_unc, const std::optional<double>& cvar05, const std::optional<double>& cvar10,
                         const DeploymentThresholds& thresholds);

// One configuration: the stored deployment row joined with its window's true-eye improvement.
struct DeploymentPoint {
  double sigma_unc = 0.0;
  std::optional<double> true_improvement;      // % of the clean window (window_result)
  std::optional<double> expected_improvement;  // % from the proxy
  std::optional<double> cvar05;
  std::optional<double> cvar10;
  std::optional<double> worst;
  DeploymentClass cls = DeploymentClass::kValidationRequired;
};

// One quartile of the configurations ordered by sigma_unc (Table IX).
struct CalibrationQuartile {
  std::string label;  // "Q1" .. "Q4"
  std::size_t n = 0;
  double sigma_low = 0.0;
  double sigma_high = 0.0;
  std::optional<double> mean_true;              // %
  std::optional<double> mean_expected;          // %
  std::optional<double> calibration_error_pct;  // 100 |mean_true - mean_expected| / |mean_expected|
};

// Splits `points` (any order) into four quartiles of sigma_unc: sorted ascending, quartile q holds
// positions [floor(q n / 4), floor((q + 1) n / 4)). Points without both improvements are left out
// of the means (not of the split). Empty for fewer than 4 points.
std::vector<CalibrationQuartile> CalibrationQuartiles(std::vector<DeploymentPoint> points);

// One method row of a deployment table.
struct DeploymentRow {
  std::string label;
  std::vector<DeploymentPoint> points;
  std::array<std::size_t, kDeploymentClasses> counts{};  // by DeploymentClass
  std::vector<CalibrationQuartile> quartiles;
  std::size_t pearson_n = 0;         // configurations with a CVaR_0.1
  std::optional<double> pearson_r;   // sigma_unc vs CVaR_0.1
  std::optional<double> pearson_p;   // two-sided
  std::string pearson_note;          // why there is no r
  std::size_t high_worst_below = 0;  // High Reliability configurations whose worst draw is below the threshold
};

// The deployment analysis of one equalizer and objective of the experiment.
struct DeploymentTable {
  std::string id;  // "<experiment>-<equalizer>[-<objective>]-deployment"
  std::string title;
  std::string equalizer;
  std::string objective;
  DeploymentThresholds thresholds;
  std::size_t draws = 0;
  std::vector<DeploymentRow> rows;  // method rows with deployment rows, in the experiment's order
  std::vector<std::string> notes;   // empty classes, the sigma scale, rows without deployment rows
};

// The deployment tables of a stored run: none when the experiment has no [evaluators.deployment].
std::vector<DeploymentTable> BuildDeployment(const experiments::Experiment& experiment,
                                             const std::vector<experiments::RunCell>& cells,
                                             const std::map<std::string, store::TrialRecord>& trials,
                                             const store::Store& store);

}  // namespace eqbench::report
