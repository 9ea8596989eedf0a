#include "eqbench/runner/deployment.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>

#include "eqbench/runner/eye_objective.hpp"
#include "eqbench/stats/descriptive.hpp"

namespace eqbench::runner {

namespace {

// Millivolts and picoseconds of the generator's manifest, in the units of a perturbation.
constexpr double kVoltsPerMillivolt = 1e-3;

}  // namespace

void RedrawWindow(std::span<const float> window_v, double dt_ps, double ui_ps, const Perturbation& perturbation,
                  Rng& rng, std::vector<float>& out) {
  const std::size_t n = window_v.size();
  out.resize(n);
  // One delay per UI boundary: knots 0..ceil(span / UI), the last one past the final sample.
  const double span_ps = dt_ps * static_cast<double>(n == 0 ? 0 : n - 1);
  const std::size_t knots = static_cast<std::size_t>(std::ceil(span_ps / ui_ps)) + 2;
  std::vector<double> delay_ps(knots);
  for (double& tau : delay_ps) tau = perturbation.jitter_ps * rng.Normal();
  for (std::size_t i = 0; i < n; ++i) {
    const double t_ps = dt_ps * static_cast<double>(i);
    const double ui = t_ps / ui_ps;
    const std::size_t k = static_cast<std::size_t>(ui);
    const double frac_ui = ui - static_cast<double>(k);
    const double tau = delay_ps[k] + frac_ui * (delay_ps[k + 1] - delay_ps[k]);
    // The sample at t + tau, linearly interpolated, clamped to the window.
    const double position = std::clamp((t_ps + tau) / dt_ps, 0.0, static_cast<double>(n - 1));
    const std::size_t j = std::min(static_cast<std::size_t>(position), n - 1);
    const double frac = position - static_cast<double>(j);
    const double next = j + 1 < n ? window_v[j + 1] : window_v[j];
    out[i] = static_cast<float>(window_v[j] + frac * (next - window_v[j]) + perturbation.noise_v * rng.Normal());
  }
}

DrawSummary SummarizeDraws(std::span<const double> improvements_percent) {
  DrawSummary summary;
  if (improvements_percent.empty()) return summary;
  summary.cvar05 = stats::LowerTailCvar(improvements_percent, kDeploymentAlphaHigh);
  summary.cvar10 = stats::LowerTailCvar(improvements_percent, kDeploymentAlphaModerate);
  summary.worst = *std::min_element(improvements_percent.begin(), improvements_percent.end());
  summary.mean = std::accumulate(improvements_percent.begin(), improvements_percent.end(), 0.0) /
                 static_cast<double>(improvements_percent.size());
  return summary;
}

DeploymentScorer::DeploymentScorer(const TrialDeployment& settings, const Dataset& dataset,
                                   const LatentEvaluator& latent, std::string equalizer,
                                   const eye::EyeOptions& eye_options)
    : settings_(settings),
      dataset_(dataset),
      latent_(latent),
      equalizer_(std::move(equalizer)),
      eye_options_(eye_options),
      truth_(eye_options) {
  if (settings_.draws < 2)
    throw std::invalid_argument(fmt::format("deployment draws: {}, at least 2", settings_.draws));
}

Perturbation DeploymentScorer::PerturbationOf(int unit) const {
  const std::optional<ChannelParams>& params = dataset_.manifest().units.at(static_cast<std::size_t>(unit - 1)).params;
  if (!params && !(settings_.noise_v && settings_.jitter_ps))
    throw std::invalid_argument(
        fmt::format("unit {} is an imported capture with no generator noise or jitter: set "
                    "[evaluators.deployment] noise_v and jitter_ps",
                    unit));
  return {.noise_v = settings_.noise_v ? *settings_.noise_v : kVoltsPerMillivolt * params->noise_mv,
          .jitter_ps = settings_.jitter_ps ? *settings_.jitter_ps : params->rj_ps};
}

store::DeploymentRecord DeploymentScorer::Score(std::span<const float> window_v, int unit, std::int64_t offset,
                                                std::span<const double> params01, std::uint64_t mask_seed,
                                                std::uint64_t window_stream) {
  store::DeploymentRecord row{.unit = unit, .offset = offset, .draws = static_cast<std::int64_t>(settings_.draws)};
  // The proxy's view of the answer, with the masks the window's latent objective used.
  equalizers::WindowEqualizer equalizer(window_v, equalizer_, eye_options_);
  const std::span<const float> equalized = equalizer.Apply(params01);
  const LatentState raw_state = ComputeLatentState(latent_, window_v, mask_seed);
  const LatentState equalized_state = ComputeLatentState(latent_, equalized, mask_seed);
  row.sigma_unc = equalized_state.sigma_unc;
  if (raw_state.distance > 0.0 && std::isfinite(raw_state.distance) && std::isfinite(equalized_state.distance))
    row.expected_improvement_percent = 100.0 * (raw_state.distance - equalized_state.distance) / raw_state.distance;

  const Perturbation perturbation = PerturbationOf(unit);
  std::vector<double> improvements;
  for (std::size_t k = 0; k < settings_.draws; ++k) {
    Rng rng(eqbench::StreamSeed(window_stream, k, "deployment-draw"));
    RedrawWindow(window_v, eye_options_.dt_ps, eye_options_.ui_ps, perturbation, rng, redrawn_);
    equalizers::WindowEqualizer redrawn_equalizer(redrawn_, equalizer_, eye_options_);
    const double raw_area = truth_.Analyze(redrawn_).window_area_mv_ps;
    const double equalized_area = truth_.Analyze(redrawn_equalizer.Apply(params01)).window_area_mv_ps;
    if (const std::optional<double> improvement = eye::ImprovementPercent(raw_area, equalized_area))
      improvements.push_back(*improvement);
  }
  row.scored_draws = static_cast<std::int64_t>(improvements.size());
  const DrawSummary summary = SummarizeDraws(improvements);
  row.cvar05_percent = summary.cvar05;
  row.cvar10_percent = summary.cvar10;
  row.worst_percent = summary.worst;
  row.mean_percent = summary.mean;
  return row;
}

}  // namespace eqbench::runner
