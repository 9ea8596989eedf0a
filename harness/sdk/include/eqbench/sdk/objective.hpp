// The function an optimizer maximizes: normalized equalizer parameters in [0,1]^d → a score
// (larger is better), evaluated in batches under a budget of evaluations.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>

#include "eqbench/sdk/text.hpp"

namespace eqbench::sdk {

class Objective {
 public:
  // Every parameter lies in [kLowerBound, kUpperBound]: the equalizer maps it to its physical range.
  static constexpr double kLowerBound = 0.0;
  static constexpr double kUpperBound = 1.0;

  // `dim` >= 1 parameters, at most `budget` >= 1 evaluations.
  Objective(std::size_t dim, std::size_t budget) : dim_(dim), budget_(budget) {
    if (dim == 0) throw std::invalid_argument("Objective: dim must be at least 1");
    if (budget == 0) throw std::invalid_argument("Objective: budget must be at least 1 evaluation");
  }
  virtual ~Objective() = default;
  Objective(const Objective&) = delete;
  Objective& operator=(const Objective&) = delete;

  std::size_t dim() const { return dim_; }
  std::size_t budget() const { return budget_; }
  std::size_t evaluations() const { return evaluations_; }
  std::size_t remaining() const { return budget_ - evaluations_; }
  bool budget_spent() const { return evaluations_ == budget_; }
  // Whether Evaluate reports an uncertainty (a standard deviation of the value) with each value.
  virtual bool has_uncertainty() const { return false; }

  // Evaluates values.size() points stored row-major in `points_row_major` (dim() numbers per point,
  // each in [0, 1]) and writes their values, to be MAXIMIZED. When fewer evaluations remain than
  // points are given, it evaluates the first remaining() points and leaves the other values as they
  // were; it returns how many points it evaluated (0 once the budget is spent).
  //
  // Pass as many points per call as the method allows: a batch costs far less than its points one
  // by one (the latent proxy does one matrix product per batch instead of one memory-bound product
  // per point). `uncertainty`, when not empty, has one entry per point and receives the standard
  // deviation of each value, NaN where the evaluator has none (has_uncertainty() is false).
  //
  // Throws std::invalid_argument for mismatched sizes or a point outside the box: a bug in the
  // calling optimizer, which the SDK reports as a failed optimization.
  std::size_t Evaluate(std::span<const double> points_row_major, std::span<double> values,
                       std::span<double> uncertainty = {}) {
    if (points_row_major.size() != values.size() * dim_)
      throw std::invalid_argument("Objective::Evaluate: " + std::to_string(points_row_major.size()) +
                                  " coordinates for " + std::to_string(values.size()) + " values of dimension " +
                                  std::to_string(dim_));
    if (!uncertainty.empty() && uncertainty.size() != values.size())
      throw std::invalid_argument("Objective::Evaluate: " + std::to_string(uncertainty.size()) + " uncertainties for " +
                                  std::to_string(values.size()) + " values");
    const std::size_t count = values.size() < remaining() ? values.size() : remaining();
    for (std::size_t i = 0; i < count * dim_; ++i) {
      const double x = points_row_major[i];
      if (!(x >= kLowerBound && x <= kUpperBound))
        throw std::invalid_argument("Objective::Evaluate: point " + std::to_string(i / dim_) + ", parameter " +
                                    std::to_string(i % dim_) + " = " + NumberText(x) + " is outside [0, 1]");
    }
    if (count == 0) return 0;
    const std::span<double> evaluated_uncertainty = uncertainty.empty() ? uncertainty : uncertainty.first(count);
    if (!has_uncertainty())
      for (double& u : evaluated_uncertainty) u = std::numeric_limits<double>::quiet_NaN();
    evaluations_ += count;  // counted first: an evaluator that reports nothing still spent them
    EvaluateBatch(points_row_major.first(count * dim_), values.first(count),
                  has_uncertainty() ? evaluated_uncertainty : std::span<double>());
    return count;
  }

  // One point: its value, or nullopt once the budget is spent. For methods that are sequential by
  // nature (a local search, a library's callback); everything else should batch.
  std::optional<double> EvaluateOne(std::span<const double> point) {
    double value = 0.0;
    if (Evaluate(point, std::span(&value, 1)) == 0) return std::nullopt;
    return value;
  }

 protected:
  // Writes the value of every point (and its uncertainty when `uncertainty` is not empty); the
  // points are within the box and the budget. Must not throw: it runs inside the plugin's code,
  // possibly under a C library's callback that an exception cannot cross.
  virtual void EvaluateBatch(std::span<const double> points_row_major, std::span<double> values,
                             std::span<double> uncertainty) = 0;

 private:
  std::size_t dim_;
  std::size_t budget_;
  std::size_t evaluations_ = 0;
};

}  // namespace eqbench::sdk
