#include "eqbench/runner/eye_objective.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "eqbench/sdk/metrics.hpp"

namespace eqbench::runner {

EyeObjective::EyeObjective(std::span<const float> window_v, std::string_view equalizer,
                           const eye::EyeOptions& eye_options, std::size_t budget)
    : EyeObjective(std::make_unique<equalizers::WindowEqualizer>(window_v, equalizer, eye_options), eye_options,
                   budget) {}

EyeObjective::EyeObjective(std::unique_ptr<equalizers::WindowEqualizer> equalizer, const eye::EyeOptions& eye_options,
                           std::size_t budget)
    : sdk::Objective(static_cast<std::size_t>(equalizer->num_params()), budget),
      equalizer_(std::move(equalizer)),
      analyzer_(eye_options) {}

void EyeObjective::EvaluateBatch(std::span<const double> points_row_major, std::span<double> values,
                                 std::span<double> /*uncertainty*/) {
  const std::size_t d = dim();
  for (std::size_t i = 0; i < values.size(); ++i) {
    try {
      values[i] = analyzer_.Analyze(equalizer_->Apply(points_row_major.subspan(i * d, d))).window_area_mv_ps;
    } catch (const std::exception&) {
      values[i] = std::numeric_limits<double>::quiet_NaN();
    }
    const double best = best_so_far_.empty() ? std::numeric_limits<double>::quiet_NaN() : best_so_far_.back();
    best_so_far_.push_back(std::isfinite(values[i]) && !(values[i] <= best) ? values[i] : best);
  }
}

std::vector<store::TracePoint> TraceSteps(std::span<const double> best_area_mv_ps) {
  std::vector<store::TracePoint> steps;
  for (std::size_t k = 0; k < best_area_mv_ps.size(); ++k)
    if (std::isfinite(best_area_mv_ps[k]) && (steps.empty() || best_area_mv_ps[k] > steps.back().best_area_mv_ps))
      steps.push_back({.evaluation = static_cast<std::int64_t>(k + 1), .best_area_mv_ps = best_area_mv_ps[k]});
  return steps;
}

void BestSoFarCurve::AddWindow(double raw_area_mv_ps, std::span<const double> best_area_mv_ps) {
  const auto improvement = [&](double area) { return eye::ImprovementPercent(raw_area_mv_ps, area); };
  if (best_area_mv_ps.empty() || !improvement(raw_area_mv_ps)) return;  // raw area below the floor: no percentage
  if (sum_.size() < best_area_mv_ps.size()) {
    for (auto* steps : {&sum_, &ended_sum_}) steps->resize(best_area_mv_ps.size(), 0.0);
    for (auto* steps : {&count_, &ended_count_}) steps->resize(best_area_mv_ps.size(), 0);
  }
  for (std::size_t k = 0; k < best_area_mv_ps.size(); ++k) {
    if (std::isnan(best_area_mv_ps[k])) continue;
    sum_[k] += *improvement(best_area_mv_ps[k]);
    ++count_[k];
  }
  const std::size_t last = best_area_mv_ps.size() - 1;
  if (std::isnan(best_area_mv_ps[last])) return;
  ended_sum_[last] += *improvement(best_area_mv_ps[last]);
  ++ended_count_[last];
}

std::vector<store::CurvePoint> BestSoFarCurve::Points() const {
  std::vector<store::CurvePoint> points;
  double carried_sum = 0.0;  // traces that ended before the step keep their last value
  std::size_t carried_count = 0;
  for (std::size_t k = 0; k < sum_.size(); ++k) {
    if (count_[k] + carried_count > 0)
      points.push_back({.step = static_cast<std::int64_t>(k + 1),
                        .metric = std::string(sdk::metrics::kBestSoFarImprovement),
                        .value = (sum_[k] + carried_sum) / static_cast<double>(count_[k] + carried_count)});
    carried_sum += ended_sum_[k];
    carried_count += ended_count_[k];
  }
  return points;
}

}  // namespace eqbench::runner
