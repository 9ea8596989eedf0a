// The true eye as the objective an optimizer maximizes: one raw window, one equalizer, and the
// window area (mV·ps) of the equalized window as the value of a parameter vector.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "eqbench/equalizers/window_equalizer.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/sdk/objective.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::runner {

// Objective "eye": the value of a point is the true eye window area of the equalized window, in
// mV·ps (maximized). The base class counts evaluations and stops at the budget.
class EyeObjective final : public sdk::Objective {
 public:
  // Throws what WindowEqualizer's constructor throws; `budget` >= 1.
  EyeObjective(std::span<const float> window_v, std::string_view equalizer, const eye::EyeOptions& eye_options,
               std::size_t budget);

  // The convergence trace: entry k is the largest finite value among the first k + 1 evaluations
  // (NaN while there is none), one entry per evaluation so far.
  const std::vector<double>& best_so_far() const { return best_so_far_; }

 protected:
  // A point the equalizer or the eye cannot handle (it cannot happen for points in the box)
  // scores NaN rather than throwing through the optimizer's code.
  void EvaluateBatch(std::span<const double> points_row_major, std::span<double> values,
                     std::span<double> uncertainty) override;

 private:
  EyeObjective(std::unique_ptr<equalizers::WindowEqualizer> equalizer, const eye::EyeOptions& eye_options,
               std::size_t budget);

  std::unique_ptr<equalizers::WindowEqualizer> equalizer_;
  eye::EyeAnalyzer analyzer_;
  std::vector<double> best_so_far_;
};

// The steps of a best-so-far trace (EyeObjective::best_so_far()): one point per evaluation at which
// the best value rose, the window's stored anytime curve (store::WindowRecord::best_so_far).
std::vector<store::TracePoint> TraceSteps(std::span<const double> best_area_mv_ps);

// The curve of every trial scored with the eye objective (sdk::metrics::kBestSoFarImprovement).
class BestSoFarCurve {
 public:
  // Adds one window's EyeObjective::best_so_far() trace, with the raw window's area.
  void AddWindow(double raw_area_mv_ps, std::span<const double> best_area_mv_ps);
  // One point per evaluation count 1..the longest trace, where some window has a value.
  std::vector<store::CurvePoint> Points() const;

 private:
  std::vector<double> sum_;  // per step: improvements of the windows whose trace reaches it
  std::vector<std::size_t> count_;
  std::vector<double> ended_sum_;  // per step: last improvements of the traces ending there
  std::vector<std::size_t> ended_count_;
};

}  // namespace eqbench::runner
