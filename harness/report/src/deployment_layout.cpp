#include "deployment_layout.hpp"

#include <fmt/format.h>

#include "eqbench/sdk/text.hpp"

namespace eqbench::report::internal {

namespace {

using nlohmann::json;

// The paper's Table IX and deployment figures (its "Deployment Classification Analysis"): printed
// beside ours as a labelled reference, never as ours.
struct PaperQuartile {
  const char* label;
  const char* sigma_range;
  double mean;
  double expected;
  double calibration_error;
};
constexpr PaperQuartile kPaperTable9[] = {{"Q1", "0–0.015", 42.8, 42.3, 1.2},
                                          {"Q2", "0.015–0.020", 39.7, 39.2, 1.3},
                                          {"Q3", "0.020–0.025", 35.4, 35.9, 1.4},
                                          {"Q4", ">0.025", 28.9, 29.7, 2.7}};
struct PaperShares {
  const char* equalizer;
  double high, moderate, validation;  // % of configurations
};
constexpr PaperShares kPaperShares[] = {{"dfe4", 58.3, 27.4, 14.3}, {"ctle-dfe4", 62.5, 24.8, 12.7}};
constexpr const char* kPaperCorrelation = "r = −0.47 (p < 0.001)";

std::string Count(std::size_t n, std::size_t total) {
  return total == 0 ? Missing()
                    : fmt::format("{} ({:.1f}%)", n, 100.0 * static_cast<double>(n) / static_cast<double>(total));
}

json Optional(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

Grid CalibrationGrid(const DeploymentTable& table) {
  Grid grid;
  grid.title = "Table IX: uncertainty calibration, " + table.equalizer;
  grid.caption =
      "Each method's test configurations (one test window with the parameters the method chose) split into quartiles "
      "of σ_unc, the MC-dropout uncertainty of the equalized window under the trial's latent model. Mean: the mean "
      "true-eye improvement (%) of the quartile's windows; Expected: the mean of the proxy's expected improvement "
      "100·(D_raw − D_eq)/D_raw (%), D the latent distance to the anchor; Calib. error: 100·|Mean − Expected| / "
      "|Expected| (%), the paper's convention (its Q1: |42.8 − 42.3| / 42.3 = 1.2%). The proxy's improvement is of "
      "a latent distance, not of an eye area: a large calibration error says the two scales differ.";
  grid.headers = {"Method", "Quartile", "n", "σ_unc range", "Mean (%)", "Expected (%)", "Calib. error (%)"};
  grid.numeric = {false, false, true, false, true, true, true};
  for (const DeploymentRow& row : table.rows) {
    if (row.quartiles.empty()) {
      grid.notes.push_back(
          fmt::format("{}: {} configurations, fewer than 4: no quartiles.", row.label, row.points.size()));
      continue;
    }
    for (const CalibrationQuartile& q : row.quartiles)
      grid.rows.push_back({{row.label},
                           {q.label},
                           {std::to_string(q.n)},
                           {fmt::format("{:.4f}–{:.4f}", q.sigma_low, q.sigma_high)},
                           {Fixed(q.mean_true, 1)},
                           {Fixed(q.mean_expected, 1)},
                           {Fixed(q.calibration_error_pct, 1)}});
  }
  return grid;
}

Grid PaperCalibrationGrid() {
  Grid grid;
  grid.title = "Reference: the paper's Table IX (DR-IB-A2C; not ours)";
  grid.headers = {"Quartile", "σ_unc range", "Mean (%)", "Expected (%)", "Calib. error (%)"};
  grid.numeric = {false, false, true, true, true};
  for (const PaperQuartile& q : kPaperTable9)
    grid.rows.push_back(
        {{q.label}, {q.sigma_range}, {Fixed(q.mean, 1)}, {Fixed(q.expected, 1)}, {Fixed(q.calibration_error, 1)}});
  return grid;
}

Grid ClassificationGrid(const DeploymentTable& table) {
  const DeploymentThresholds& t = table.thresholds;
  Grid grid;
  grid.title = "Deployment classification, " + table.equalizer;
  grid.caption = fmt::format(
      "High Reliability: CVaR_0.05 ≥ {0}% and σ_unc < {1}; Moderate Confidence: CVaR_0.1 ≥ {0}% and {1} ≤ σ_unc < "
      "{2}; Validation Required: every other configuration (also one whose re-draws had no scorable eye). CVaR_α is "
      "the lower-tail CVaR (fractional tail) of the true-eye improvements of the configuration's parameters on {3} "
      "seeded re-draws of its window (per-UI random timing delay and additive Gaussian noise; docs/reports.md). r: "
      "Pearson correlation of σ_unc and CVaR_0.1 over the configurations, with its two-sided p. Promise check: of the "
      "High Reliability configurations, those whose worst re-draw is below {0}%.",
      sdk::NumberText(t.threshold_pct), sdk::NumberText(t.high_sigma), sdk::NumberText(t.moderate_sigma), table.draws);
  grid.headers = {"Method",
                  "Configurations",
                  "High Reliability",
                  "Moderate Confidence",
                  "Validation Required",
                  "r (σ_unc, CVaR_0.1)",
                  "p",
                  "High with worst < threshold"};
  grid.numeric = {false, true, true, true, true, true, true, true};
  for (const DeploymentRow& row : table.rows) {
    const std::size_t n = row.points.size();
    const std::size_t high = row.counts[0];
    grid.rows.push_back({{row.label},
                         {std::to_string(n)},
                         {Count(row.counts[0], n)},
                         {Count(row.counts[1], n)},
                         {Count(row.counts[2], n)},
                         {Fixed(row.pearson_r, 3)},
                         {row.pearson_p ? PValue(*row.pearson_p) : Missing()},
                         {high == 0 ? "— (no High Reliability)" : Count(row.high_worst_below, high)}});
    if (!row.pearson_note.empty()) grid.notes.push_back(row.label + ": " + row.pearson_note + ".");
  }
  for (const PaperShares& p : kPaperShares)
    if (table.equalizer == p.equalizer)
      grid.rows.push_back({{"paper, DR-IB-A2C (reference, not ours)"},
                           {Missing()},
                           {Fixed(p.high, 1) + "%"},
                           {Fixed(p.moderate, 1) + "%"},
                           {Fixed(p.validation, 1) + "%"},
                           {kPaperCorrelation},
                           {Missing()},
                           {Missing()}});
  grid.notes.insert(grid.notes.end(), table.notes.begin(), table.notes.end());
  return grid;
}

}  // namespace

std::vector<Grid> DeploymentLayout(const DeploymentTable& table) {
  return {CalibrationGrid(table), PaperCalibrationGrid(), ClassificationGrid(table)};
}

json DeploymentJson(const std::vector<DeploymentTable>& tables) {
  json list = json::array();
  for (const DeploymentTable& table : tables) {
    json rows = json::array();
    for (const DeploymentRow& row : table.rows) {
      json quartiles = json::array();
      for (const CalibrationQuartile& q : row.quartiles)
        quartiles.push_back({{"quartile", q.label},
                             {"n", q.n},
                             {"sigma_low", q.sigma_low},
                             {"sigma_high", q.sigma_high},
                             {"mean_true", Optional(q.mean_true)},
                             {"mean_expected", Optional(q.mean_expected)},
                             {"calibration_error_pct", Optional(q.calibration_error_pct)}});
      rows.push_back({{"method", row.label},
                      {"configurations", row.points.size()},
                      {"high_reliability", row.counts[0]},
                      {"moderate_confidence", row.counts[1]},
                      {"validation_required", row.counts[2]},
                      {"pearson_n", row.pearson_n},
                      {"pearson_r", Optional(row.pearson_r)},
                      {"pearson_p", Optional(row.pearson_p)},
                      {"high_worst_below_threshold", row.high_worst_below},
                      {"quartiles", quartiles}});
    }
    list.push_back({{"id", table.id},
                    {"equalizer", table.equalizer},
                    {"objective", table.objective},
                    {"draws", table.draws},
                    {"threshold_pct", table.thresholds.threshold_pct},
                    {"high_sigma", table.thresholds.high_sigma},
                    {"moderate_sigma", table.thresholds.moderate_sigma},
                    {"rows", rows},
                    {"notes", table.notes}});
  }
  return list;
}

}  // namespace eqbench::report::internal
