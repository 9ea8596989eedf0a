#include "columns.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "eqbench/experiments/report_column_kinds.hpp"
#include "eqbench/sdk/metrics.hpp"
#include "eqbench/stats/descriptive.hpp"

namespace eqbench::report::internal {

namespace {

// The fraction of the way from the untrained to the best validation value that counts as converged.
constexpr double kConvergedFraction = 0.95;

// The row's scored improvements in `split` (every split when empty) that `keep` accepts.
std::vector<double> Improvements(const RowData& row, std::optional<std::size_t> split,
                                 const std::function<bool(const ScoredWindow&)>& keep) {
  std::vector<double> values;
  for (const ScoredWindow& w : row.windows)
    if (w.improvement && (!split || w.split == *split) && keep(w)) values.push_back(*w.improvement);
  return values;
}

std::optional<double> MeanOf(const std::vector<double>& values) {
  if (values.empty()) return std::nullopt;
  return stats::Mean(values);
}

// The value of `metric` at the trial's last step, or NaN.
double LastValue(const std::vector<store::CurvePoint>& curve, std::string_view metric) {
  std::int64_t step = std::numeric_limits<std::int64_t>::min();
  double value = std::numeric_limits<double>::quiet_NaN();
  for (const store::CurvePoint& p : curve)
    if (p.metric == metric && p.step >= step) {
      step = p.step;
      value = p.value;
    }
  return value;
}

std::vector<double> Series(const std::vector<store::CurvePoint>& curve, std::string_view metric, std::int64_t from) {
  std::vector<std::pair<std::int64_t, double>> points;
  for (const store::CurvePoint& p : curve)
    if (p.metric == metric && p.step >= from && std::isfinite(p.value)) points.emplace_back(p.step, p.value);
  std::sort(points.begin(), points.end());
  std::vector<double> values;
  for (const auto& point : points) values.push_back(point.second);
  return values;
}

double RewardVariance(const std::vector<store::CurvePoint>& curve) {
  const std::vector<double> rewards = Series(curve, sdk::metrics::kMeanReward, 1);
  return rewards.size() >= 2 ? std::pow(stats::SampleStd(rewards), 2) : std::numeric_limits<double>::quiet_NaN();
}

// The mean over the trials (of `split`) of a per-trial figure; trials without one are left out.
std::optional<double> TrialMean(const RowData& row, std::optional<std::size_t> split,
                                const std::function<double(const std::vector<store::CurvePoint>&)>& figure) {
  std::vector<double> values;
  for (const TrialCurve& trial : row.trials) {
    if (split && trial.split != *split) continue;
    const double value = figure(trial.curve);
    if (std::isfinite(value)) values.push_back(value);
  }
  return MeanOf(values);
}

std::optional<double> MeanEpochsTo95(const RowData& row, std::optional<std::size_t> split) {
  return TrialMean(row, split, [](const std::vector<store::CurvePoint>& curve) {
    return EpochsTo95(curve).value_or(std::numeric_limits<double>::quiet_NaN());
  });
}

// Every kind reaching the report passed the experiment reader's check against the same table.
const experiments::ReportColumnKind& KindOf(const std::string& kind) {
  const experiments::ReportColumnKind* found = experiments::FindReportColumnKind(kind);
  if (found == nullptr) throw std::logic_error("report column kind '" + kind + "' is not in the registry");
  return *found;
}

}  // namespace

int ColumnDecimals(const std::string& kind) { return KindOf(kind).decimals; }

std::string ColumnHeader(const experiments::ReportColumn& column) {
  const std::string_view header = KindOf(column.kind).header;
  return column.split.empty() ? std::string(header) : fmt::format("{} [{}]", header, column.split);
}

std::string ColumnDefinition(const std::string& kind) {
  const experiments::ReportColumnKind& k = KindOf(kind);
  return fmt::format("{}: {}", k.header, k.definition);
}

std::optional<double> EpochsTo95(const std::vector<store::CurvePoint>& curve) {
  std::vector<std::pair<std::int64_t, double>> points;
  for (const store::CurvePoint& p : curve)
    if (p.metric == sdk::metrics::kValidationMeanImprovement && std::isfinite(p.value))
      points.emplace_back(p.step, p.value);
  std::sort(points.begin(), points.end());
  if (points.size() < 2 || points.front().first != 0) return std::nullopt;
  const double untrained = points.front().second;
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < points.size(); ++i) best = std::max(best, points[i].second);
  if (!(best > untrained)) return std::nullopt;
  const double target = untrained + kConvergedFraction * (best - untrained);
  for (std::size_t i = 1; i < points.size(); ++i)
    if (points[i].second >= target) return static_cast<double>(points[i].first);
  return std::nullopt;  // unreachable: the best epoch reaches it
}

std::optional<double> ColumnValue(const std::string& kind, std::optional<std::size_t> split, const RowData& row,
                                  const RowData* relative) {
  const auto all = [](const ScoredWindow&) { return true; };
  if (kind == "train_mean" || kind == "heldout_mean" || kind == "gap") {
    const std::optional<double> train =
        MeanOf(Improvements(row, split, [](const ScoredWindow& w) { return w.in_sample; }));
    const std::optional<double> held =
        MeanOf(Improvements(row, split, [](const ScoredWindow& w) { return !w.in_sample; }));
    if (kind == "train_mean") return train;
    if (kind == "heldout_mean") return held;
    if (train && held) return *train - *held;
    return std::nullopt;
  }
  if (kind == "time_us") {
    std::vector<double> times;
    for (const ScoredWindow& w : row.windows)
      if (!split || w.split == *split) times.push_back(w.time_us);
    return MeanOf(times);
  }
  if (kind == "epochs_to_95") return MeanEpochsTo95(row, split);
  if (kind == "convergence_rate") {
    if (relative == nullptr) return std::nullopt;
    const std::optional<double> own = MeanEpochsTo95(row, split), theirs = MeanEpochsTo95(*relative, split);
    if (own && theirs && *theirs > 0.0) return *own / *theirs;
    return std::nullopt;
  }
  if (kind == "reward_variance") return TrialMean(row, split, RewardVariance);
  // Every other kind read off a training curve is that curve's last-epoch value.
  if (const std::string_view metric = KindOf(kind).metric; !metric.empty())
    return TrialMean(row, split, [&](const std::vector<store::CurvePoint>& curve) { return LastValue(curve, metric); });

  const std::vector<double> values = Improvements(row, split, all);
  if (values.empty()) return std::nullopt;
  if (kind == "mean") return stats::Mean(values);
  if (kind == "worst10") return stats::LowerTailCvar(values, 0.1);
  if (kind == "worst5") return stats::LowerTailCvar(values, 0.05);
  if (kind == "worst1") return stats::LowerTailCvar(values, 0.01);
  if (values.size() < 2) return std::nullopt;
  if (kind == "std") return stats::SampleStd(values);
  if (kind == "sharpe") return stats::SharpeRatio(values);
  throw std::logic_error("report column kind '" + kind + "' has no computation");
}

}  // namespace eqbench::report::internal
