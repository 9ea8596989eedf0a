// Per-window deployment scoring (docs/reports.md, "Deployment classification"). For a test window
// w and the parameters p a method chose for it:
//   - sigma_unc of the equalized window E(w; p) under the trial's latent model (M MC-dropout
//     passes, the masks of the window's latent objective) and the proxy's expected improvement
//     100 (D(w) - D(E(w; p))) / D(w), with D the trial's latent distance to the anchor;
//   - K re-draws w_k of the same window: w with a per-UI random timing delay (rms jitter_ps,
//     linear between UI boundaries) and additive white Gaussian noise (rms noise_v), each seeded
//     from the window's stream, and the true-eye improvement of the same p on each:
//     100 (A(E(w_k; p)) - A(w_k)) / A(w_k). CVaR_0.05, CVaR_0.1 (fractional lower tail), the worst
//     and the mean of these K values are stored.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "eqbench/datasets/random.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/runner/latent_objective.hpp"
#include "eqbench/runner/trial.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::runner {

// The two risk levels of the deployment classes.
inline constexpr double kDeploymentAlphaHigh = 0.05;      // High Reliability: CVaR_0.05
inline constexpr double kDeploymentAlphaModerate = 0.10;  // Moderate Confidence: CVaR_0.1

// How one re-draw perturbs a window.
struct Perturbation {
  double noise_v = 0.0;    // rms of the additive white Gaussian noise
  double jitter_ps = 0.0;  // rms of the delay drawn at every UI boundary
};

// Writes into `out` the window re-drawn with `perturbation`: x(t + tau(t)) + n(t), tau drawn
// N(0, jitter^2) at every UI boundary (boundaries at multiples of ui_ps from the first sample) and
// linear in between, x linearly interpolated (clamped at the ends), n ~ N(0, noise^2) per sample.
void RedrawWindow(std::span<const float> window_v, double dt_ps, double ui_ps, const Perturbation& perturbation,
                  Rng& rng, std::vector<float>& out);

// The lower-tail statistics of the draws' improvements (the undefined ones already left out).
struct DrawSummary {
  std::optional<double> cvar05;
  std::optional<double> cvar10;
  std::optional<double> worst;
  std::optional<double> mean;
};
DrawSummary SummarizeDraws(std::span<const double> improvements_percent);

// Scores the windows of one trial. The dataset's units give the default noise and jitter.
class DeploymentScorer {
 public:
  DeploymentScorer(const TrialDeployment& settings, const Dataset& dataset, const LatentEvaluator& latent,
                   std::string equalizer, const eye::EyeOptions& eye_options);

  // The perturbation of the windows of `unit` (1-based).
  Perturbation PerturbationOf(int unit) const;

  // The row of the window of `unit` at `offset`, answered with `params01`. `mask_seed` is the
  // seed of its MC-dropout masks; `window_stream` the window's random stream (the draws derive
  // their seeds from it). Throws what the equalizer or the model throws.
  store::DeploymentRecord Score(std::span<const float> window_v, int unit, std::int64_t offset,
                                std::span<const double> params01, std::uint64_t mask_seed, std::uint64_t window_stream);

 private:
  TrialDeployment settings_;
  const Dataset& dataset_;
  const LatentEvaluator& latent_;
  std::string equalizer_;
  eye::EyeOptions eye_options_;
  eye::EyeAnalyzer truth_;
  std::vector<float> redrawn_;
};

}  // namespace eqbench::runner
