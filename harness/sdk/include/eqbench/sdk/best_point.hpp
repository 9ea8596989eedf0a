// The best point seen so far, what every search method returns, and the batched evaluation loop
// of the methods that generate their points a batch at a time.
#pragma once

#include <algorithm>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "eqbench/sdk/objective.hpp"
#include "eqbench/sdk/optimizer.hpp"

namespace eqbench::sdk {

class BestPoint {
 public:
  // Starts at the centre of the box with value -infinity (found() false).
  explicit BestPoint(std::size_t dim) : point_(dim, 0.5) {}

  // Considers the first `count` points of a row-major batch and their values. NaN never wins; on a
  // tie the earlier point stays, so the answer does not depend on how points were batched.
  void Update(std::span<const double> points_row_major, std::span<const double> values, std::size_t count) {
    const std::size_t dim = point_.size();
    for (std::size_t i = 0; i < count; ++i) {
      if (!(values[i] > value_)) continue;
      value_ = values[i];
      point_.assign(points_row_major.begin() + static_cast<std::ptrdiff_t>(i * dim),
                    points_row_major.begin() + static_cast<std::ptrdiff_t>((i + 1) * dim));
      found_ = true;
    }
  }

  bool found() const { return found_; }
  double value() const { return value_; }
  const std::vector<double>& point() const { return point_; }

  // The answer of a search that stopped for `status`: the best point, or a failure when no
  // evaluated point had a value (all NaN).
  OptimizeResult Answer(Status status, std::string message) const {
    if (!found_)
      return {.params = {}, .status = Status::kFailed, .evaluations = 0, .message = "no evaluated point had a value"};
    return {.params = point_, .status = status, .evaluations = 0, .message = std::move(message)};
  }

 private:
  std::vector<double> point_;
  double value_ = -std::numeric_limits<double>::infinity();
  bool found_ = false;
};

// Evaluates up to `total` points, at most `batch` per objective call: fill(points_row_major) writes
// each batch's points (points_row_major.size() / dim() of them), and `best` keeps the best one.
// Stops early when the budget runs out; returns how many points were evaluated.
template <typename Fill>
std::size_t EvaluateInBatches(Objective& objective, std::size_t total, std::size_t batch, BestPoint& best,
                              Fill&& fill) {
  std::vector<double> points;
  std::vector<double> values;
  std::size_t evaluated = 0;
  while (evaluated < total) {
    const std::size_t count = std::min(batch, total - evaluated);
    points.resize(count * objective.dim());
    values.resize(count);
    fill(std::span<double>(points));
    const std::size_t done = objective.Evaluate(points, values);
    best.Update(points, values, done);
    evaluated += done;
    if (done < count) break;
  }
  return evaluated;
}

}  // namespace eqbench::sdk
