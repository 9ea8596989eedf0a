// The latent proxy as the objective an optimizer maximizes (docs/latent.md, "The latent
// objective"): a parameter vector's value comes from the latent statistics of the equalized
// window under M Monte-Carlo-dropout passes, its uncertainty is sigma_unc, and the raw window's
// statistics are the task's state [latent mean, latent spread] for learning methods.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "eqbench/eye/eye.hpp"
#include "eqbench/latent/geometry.hpp"
#include "eqbench/latent/latent_model.hpp"
#include "eqbench/latent/reward.hpp"
#include "eqbench/runner/eye_objective.hpp"
#include "eqbench/sdk/objective.hpp"

namespace eqbench::runner {

struct LatentObjectiveOptions {
  latent::Reward reward = latent::Reward::kDistanceUncertainty;  // eqbench/latent/reward.hpp
  latent::Distance distance = latent::Distance::kSw2;            // D; the paper: SW2 with L = 50 projections
  std::size_t mc_samples = 100;                                  // M
  double lambda_unc = 0.1;                                       // the uncertainty penalty of kDistanceUncertainty

  bool IsValid(std::string* error) const;
};

// What every window of a trial shares: the model (loaded once per trial) and its anchor distance.
class LatentEvaluator {
 public:
  // Throws std::invalid_argument for invalid options or a model whose geometry is not usable.
  LatentEvaluator(latent::LatentModel model, const LatentObjectiveOptions& options);

  const latent::LatentModel& model() const { return model_; }
  const latent::AnchorDistance& distance() const { return distance_; }
  const LatentObjectiveOptions& options() const { return options_; }

  // The distance D of each window of `stats` to the anchor.
  std::vector<double> Distances(const latent::McStats& stats) const;

 private:
  latent::LatentModel model_;
  latent::AnchorDistance distance_;
  LatentObjectiveOptions options_;
};

// The MC-dropout statistics of one raw window, as the state [mean, spread] of a task.
struct LatentState {
  std::vector<float> values;  // 2l: the latent mean, then the spread diag(Sigma)^{1/2}
  double sigma_unc = 0.0;
  double distance = 0.0;  // D(mean, anchor)
};

// Objective "latent" on one raw window. The M dropout masks are drawn once per window from
// `mask_seed` and shared by every candidate (common random numbers): within a window the value
// is a deterministic function of the parameters. A batch of candidates is equalized into one
// matrix and encoded with one matrix product per layer.
class LatentObjective final : public sdk::Objective {
 public:
  // `window_v` and `evaluator` must outlive the objective. Throws std::invalid_argument for a
  // window the equalizer refuses or of another length than the model's.
  LatentObjective(std::span<const float> window_v, std::string_view equalizer, const eye::EyeOptions& eye_options,
                  const LatentEvaluator& evaluator, std::uint64_t mask_seed, std::size_t budget);

  bool has_uncertainty() const override { return true; }
  // The raw window's statistics (the task's state).
  const LatentState& raw_state() const { return raw_; }

 protected:
  // A candidate the equalizer cannot handle scores NaN (with NaN uncertainty).
  void EvaluateBatch(std::span<const double> points_row_major, std::span<double> values,
                     std::span<double> uncertainty) override;

 private:
  equalizers::WindowEqualizer equalizer_;
  const LatentEvaluator& evaluator_;
  latent::McDropout dropout_;
  LatentState raw_;
  std::vector<float> batch_;  // equalized candidates, row-major
};

// The raw window's state without an objective (training tasks of an eye-objective trial).
LatentState ComputeLatentState(const LatentEvaluator& evaluator, std::span<const float> window_v,
                               std::uint64_t mask_seed);

}  // namespace eqbench::runner
