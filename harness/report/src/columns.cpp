#include "columns.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

#include "eqbench/stats/descriptive.hpp"

namespace eqbench::report::internal {

namespace {

// The fraction of the way from the untrained to the best validation value that counts as converged.
constexpr double kConvergedFraction = 0.95;

struct Kind {
  const char* header;
  const char* definition;
};

// Every kind of experiments::ReportColumnKinds(), with its header and definition.
const std::map<std::string, Kind>& Kinds() {
  static const std::map<std::string, Kind> kinds = {
      {"mean", {"Mean (%)", "Mean (%): mean window-area improvement over every scored window"}},
      {"worst10", {"Worst-10% (%)", "Worst-10% (%): lower-tail CVaR at α = 0.1 of the per-window improvements"}},
      {"worst5", {"Worst-5% (%)", "Worst-5% (%): lower-tail CVaR at α = 0.05"}},
      {"worst1", {"Worst-1% (%)", "Worst-1% (%): lower-tail CVaR at α = 0.01 (with fewer than 100 windows it "
                                  "is the worst window)"}},
      {"std", {"Std (%)", "Std (%): sample SD of the per-window improvements"}},
      {"sharpe", {"Sharpe", "Sharpe: mean over sample SD of the per-window improvements"}},
      {"time_us", {"Time (µs)", "Time (µs): mean optimization time per window"}},
      {"train_mean", {"Train units (%)", "Train units (%): mean improvement of the windows of units the trial's split "
                                         "fits on"}},
      {"heldout_mean", {"Held-out (%)", "Held-out (%): mean improvement of the windows of the other units"}},
      {"gap", {"Gap (pp)", "Gap (pp): train-units mean minus held-out mean"}},
      {"epochs_to_95", {"Epochs to 95%", "Epochs to 95%: per trial, the first epoch whose validation mean improvement "
                                         "(the plugin's validation windows, objective units) reaches 95% of the way "
                                         "from the untrained answer to the best epoch; mean over trials"}},
      {"reward_variance", {"Reward var.", "Reward var.: per trial, the sample variance over epochs of the epoch's mean "
                                          "training reward (standardized by the Fit's calibration, so comparable "
                                          "across objectives); mean over trials"}},
      {"convergence_rate", {"Conv. rate", "Conv. rate: Epochs to 95% over that of the reference row (above 1: slower)"}},
      {"kl_q_p", {"KL(Q‖P)", "KL(Q‖P): the policy's KL divergence to the PAC-Bayes prior at the last epoch"}},
      {"return_kl", {"Return KL", "Return KL: at the last epoch, KL(empirical ‖ predicted) of the rewards of the epoch's "
                                  "episodes against the critic's return distribution at the same states and actions, "
                                  "pooled histograms (dr-ib-a2c, docs/learning_plugins.md)"}},
      {"fgsm_improvement", {"FGSM (obj.)", "FGSM (obj.): validation mean improvement (objective units) of the fitted "
                                           "policy when each state is moved by ε = 0.01 (standardized units) along the "
                                           "sign of the gradient that lowers the critic's risk value"}},
      {"fgsm_clean_improvement", {"Clean (obj.)", "Clean (obj.): the same validation windows without the perturbation"}},
      {"lipschitz_bound", {"Lipschitz", "Lipschitz: product of the policy layers' spectral norms at the last epoch"}},
      {"certified_radius", {"Cert. radius", "Cert. radius: state perturbation (L2, standardized units) within which the "
                                            "answer provably moves by at most 0.01 per parameter, 0.01 / Lipschitz "
                                            "bound; only with spectral normalization"}},
  };
  return kinds;
}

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
double LastValue(const std::vector<store::CurvePoint>& curve, const std::string& metric) {
  std::int64_t step = std::numeric_limits<std::int64_t>::min();
  double value = std::numeric_limits<double>::quiet_NaN();
  for (const store::CurvePoint& p : curve)
    if (p.metric == metric && p.step >= step) {
      step = p.step;
      value = p.value;
    }
  return value;
}

std::vector<double> Series(const std::vector<store::CurvePoint>& curve, const std::string& metric, std::int64_t from) {
  std::vector<std::pair<std::int64_t, double>> points;
  for (const store::CurvePoint& p : curve)
    if (p.metric == metric && p.step >= from && std::isfinite(p.value)) points.emplace_back(p.step, p.value);
  std::sort(points.begin(), points.end());
  std::vector<double> values;
  for (const auto& point : points) values.push_back(point.second);
  return values;
}

double RewardVariance(const std::vector<store::CurvePoint>& curve) {
  const std::vector<double> rewards = Series(curve, kRewardMetric, 1);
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

// The curve metric behind each last-epoch kind.
const std::map<std::string, std::string>& LastEpochMetrics() {
  static const std::map<std::string, std::string> metrics = {
      {"kl_q_p", "kl_q_p"},
      {"return_kl", "return_kl"},
      {"fgsm_improvement", "fgsm_improvement"},
      {"fgsm_clean_improvement", "fgsm_clean_improvement"},
      {"lipschitz_bound", "policy_lipschitz_bound"},
      {"certified_radius", "certified_radius"}};
  return metrics;
}

}  // namespace

int ColumnDecimals(const std::string& kind) {
  if (kind == "epochs_to_95") return 1;
  if (kind == "certified_radius") return 4;
  if (kind == "reward_variance" || kind == "kl_q_p" || kind == "return_kl" || kind.starts_with("fgsm") ||
      kind == "lipschitz_bound")
    return 3;
  return 2;  // percentages, Sharpe, ratios
}

std::string ColumnHeader(const experiments::ReportColumn& column) {
  const std::string header = Kinds().at(column.kind).header;
  return column.split.empty() ? header : fmt::format("{} [{}]", header, column.split);
}

std::string ColumnDefinition(const std::string& kind) { return Kinds().at(kind).definition; }

std::optional<double> EpochsTo95(const std::vector<store::CurvePoint>& curve) {
  std::vector<std::pair<std::int64_t, double>> points;
  for (const store::CurvePoint& p : curve)
    if (p.metric == kValidationMetric && std::isfinite(p.value)) points.emplace_back(p.step, p.value);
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
    const std::optional<double> train = MeanOf(Improvements(row, split, [](const ScoredWindow& w) { return w.in_sample; }));
    const std::optional<double> held = MeanOf(Improvements(row, split, [](const ScoredWindow& w) { return !w.in_sample; }));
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
  if (const auto metric = LastEpochMetrics().find(kind); metric != LastEpochMetrics().end())
    return TrialMean(row, split, [&](const std::vector<store::CurvePoint>& curve) { return LastValue(curve, metric->second); });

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
