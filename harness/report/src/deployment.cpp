// BuildDeployment: the stored deployment rows of every ok trial, joined with the trial's window
// results, classified, split into sigma_unc quartiles and correlated (docs/reports.md).
#include "eqbench/report/deployment.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "eqbench/stats/correlation.hpp"

namespace eqbench::report {

namespace {

// Below this |mean expected improvement| (percentage points) a relative calibration error is
// meaningless: the quartile's error is left empty.
constexpr double kMinExpectedForRelativeError = 1e-9;

std::optional<double> MeanOf(const std::vector<double>& values) {
  if (values.empty()) return std::nullopt;
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

void Correlate(DeploymentRow& row) {
  std::vector<double> sigma;
  std::vector<double> cvar;
  for (const DeploymentPoint& p : row.points) {
    if (!p.cvar10) continue;
    sigma.push_back(p.sigma_unc);
    cvar.push_back(*p.cvar10);
  }
  row.pearson_n = sigma.size();
  try {
    const stats::PearsonResult r = stats::Pearson(sigma, cvar);
    row.pearson_r = r.r;
    row.pearson_p = r.p;
  } catch (const std::invalid_argument& e) {
    row.pearson_note = fmt::format("no Pearson r over {} configurations: {}", sigma.size(), e.what());
  }
}

}  // namespace

std::string_view ToString(DeploymentClass c) {
  switch (c) {
    case DeploymentClass::kHighReliability: return "High Reliability";
    case DeploymentClass::kModerateConfidence: return "Moderate Confidence";
    case DeploymentClass::kValidationRequired: return "Validation Required";
  }
  return "?";
}

DeploymentClass Classify(double sigma_unc, const std::optional<double>& cvar05, const std::optional<double>& cvar10,
                         const DeploymentThresholds& t) {
  if (cvar05 && *cvar05 >= t.threshold_pct && sigma_unc < t.high_sigma) return DeploymentClass::kHighReliability;
  if (cvar10 && *cvar10 >= t.threshold_pct && sigma_unc >= t.high_sigma && sigma_unc < t.moderate_sigma)
    return DeploymentClass::kModerateConfidence;
  return DeploymentClass::kValidationRequired;
}

std::vector<CalibrationQuartile> CalibrationQuartiles(std::vector<DeploymentPoint> points) {
  std::vector<CalibrationQuartile> quartiles;
  const std::size_t n = points.size();
  if (n < 4) return quartiles;
  std::stable_sort(points.begin(), points.end(),
                   [](const DeploymentPoint& a, const DeploymentPoint& b) { return a.sigma_unc < b.sigma_unc; });
  for (std::size_t q = 0; q < 4; ++q) {
    const std::size_t first = q * n / 4;
    const std::size_t last = (q + 1) * n / 4;
    CalibrationQuartile quartile;
    quartile.label = fmt::format("Q{}", q + 1);
    quartile.n = last - first;
    quartile.sigma_low = points[first].sigma_unc;
    quartile.sigma_high = points[last - 1].sigma_unc;
    std::vector<double> truth;
    std::vector<double> expected;
    for (std::size_t i = first; i < last; ++i) {
      if (!points[i].true_improvement || !points[i].expected_improvement) continue;
      truth.push_back(*points[i].true_improvement);
      expected.push_back(*points[i].expected_improvement);
    }
    quartile.mean_true = MeanOf(truth);
    quartile.mean_expected = MeanOf(expected);
    if (quartile.mean_true && quartile.mean_expected &&
        std::abs(*quartile.mean_expected) > kMinExpectedForRelativeError)
      quartile.calibration_error_pct =
          100.0 * std::abs(*quartile.mean_true - *quartile.mean_expected) / std::abs(*quartile.mean_expected);
    quartiles.push_back(std::move(quartile));
  }
  return quartiles;
}

std::vector<DeploymentTable> BuildDeployment(const experiments::Experiment& experiment,
                                             const std::vector<experiments::RunCell>& cells,
                                             const std::map<std::string, store::TrialRecord>& trials,
                                             const store::Store& store) {
  std::vector<DeploymentTable> tables;
  if (!experiment.deployment) return tables;
  const experiments::DeploymentSettings& settings = *experiment.deployment;
  const DeploymentThresholds thresholds{settings.threshold_pct, settings.high_sigma, settings.moderate_sigma};
  const bool several_objectives = experiment.objectives.size() > 1;

  for (const std::string& objective : experiment.objectives) {
    if (experiment.latent.ModelOfCell(objective) == nullptr) continue;  // no sigma_unc for its cells
    for (const std::string& equalizer : experiment.equalizers) {
      DeploymentTable table;
      table.id =
          fmt::format("{}-{}{}-deployment", experiment.name, equalizer, several_objectives ? "-" + objective : "");
      table.title = fmt::format("Uncertainty calibration and deployment classification, {}{}", equalizer,
                                several_objectives ? " (objective " + objective + ")" : "");
      table.equalizer = equalizer;
      table.objective = objective;
      table.thresholds = thresholds;
      table.draws = static_cast<std::size_t>(settings.draws);
      std::vector<std::string> without;
      for (const experiments::MethodRow& method : experiment.Rows()) {
        DeploymentRow row;
        row.label = method.label;
        for (const experiments::RunCell& cell : cells) {
          if (cell.row.label != method.label || cell.equalizer != equalizer || cell.objective != objective) continue;
          const auto found = trials.find(cell.run_id);
          if (found == trials.end() || found->second.status != store::TrialStatus::kOk) continue;
          std::map<std::pair<int, std::int64_t>, std::optional<double>> improvement;
          for (const store::WindowRecord& w : store.WindowResults(cell.run_id))
            improvement[{w.unit, w.offset}] = w.improvement_percent;
          for (const store::DeploymentRecord& d : store.Deployment(cell.run_id)) {
            DeploymentPoint p;
            p.sigma_unc = d.sigma_unc;
            p.expected_improvement = d.expected_improvement_percent;
            p.cvar05 = d.cvar05_percent;
            p.cvar10 = d.cvar10_percent;
            p.worst = d.worst_percent;
            if (const auto w = improvement.find({d.unit, d.offset}); w != improvement.end())
              p.true_improvement = w->second;
            p.cls = Classify(p.sigma_unc, p.cvar05, p.cvar10, thresholds);
            ++row.counts[static_cast<std::size_t>(p.cls)];
            if (p.cls == DeploymentClass::kHighReliability && (!p.worst || *p.worst < thresholds.threshold_pct))
              ++row.high_worst_below;
            row.points.push_back(p);
          }
        }
        if (row.points.empty()) {
          without.push_back(method.label);
          continue;
        }
        row.quartiles = CalibrationQuartiles(row.points);
        Correlate(row);
        table.rows.push_back(std::move(row));
      }
      if (!without.empty())
        table.notes.push_back(fmt::format("Without deployment rows (not run, failed, or no latent model): {}.",
                                          fmt::format("{}", fmt::join(without, ", "))));
      // A class no configuration reached is said, not hidden: our sigma_unc scale is the tiny
      // encoder's, not the paper's.
      for (std::size_t c = 0; c < kDeploymentClasses; ++c) {
        std::size_t total = 0;
        for (const DeploymentRow& row : table.rows) total += row.counts[c];
        if (total == 0 && !table.rows.empty())
          table.notes.push_back(fmt::format("No configuration is {}.", ToString(static_cast<DeploymentClass>(c))));
      }
      if (!table.rows.empty()) {
        double lo = table.rows.front().points.front().sigma_unc;
        double hi = lo;
        for (const DeploymentRow& row : table.rows)
          for (const DeploymentPoint& p : row.points) {
            lo = std::min(lo, p.sigma_unc);
            hi = std::max(hi, p.sigma_unc);
          }
        table.notes.push_back(fmt::format(
            "Our sigma_unc ranges over [{:.4g}, {:.4g}]; the class cut-offs ({} and {}) are the paper's, set for its "
            "encoder's scale, which ours need not share{}.",
            lo, hi, thresholds.high_sigma, thresholds.moderate_sigma,
            hi < thresholds.high_sigma        ? ": every configuration is below the High Reliability cut-off"
            : lo >= thresholds.moderate_sigma ? ": every configuration is above the Moderate Confidence cut-off"
                                              : ""));
      }
      tables.push_back(std::move(table));
    }
  }
  return tables;
}

}  // namespace eqbench::report
