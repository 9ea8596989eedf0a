// What the search plugins' tests share: a smooth objective with a known optimum, and one call that
// loads a plugin from the build tree, creates it with options and optimizes one task.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "eqbench/sdk/objective.hpp"
#include "eqbench/sdk/optimizer.hpp"
#include "eqbench/sdk/options.hpp"

namespace eqbench::search_test {

// scale (1 - sum_k (x_k - optimum_k)^2) on [0,1]^d: maximum `scale` at `optimum`, positive near it
// like an eye area. Records every point evaluated and the size of every batch.
class ShiftedQuadratic final : public sdk::Objective {
 public:
  ShiftedQuadratic(std::vector<double> optimum, std::size_t budget, double scale);
  const std::vector<double>& optimum() const { return optimum_; }
  const std::vector<std::size_t>& batch_sizes() const { return batch_sizes_; }
  const std::vector<double>& points() const { return points_; }
  double DistanceToOptimum(std::span<const double> point) const;

 protected:
  void EvaluateBatch(std::span<const double> points_row_major, std::span<double> values,
                     std::span<double> uncertainty) override;

 private:
  std::vector<double> optimum_;
  double scale_;
  std::vector<std::size_t> batch_sizes_;
  std::vector<double> points_;
};

// An optimum off the centre and off the grid points a search might favour: 0.2 ... 0.8, shifted.
std::vector<double> OffCentreOptimum(std::size_t dim);

struct SearchRun {
  sdk::OptimizeResult result;
  double distance_to_optimum = 0.0;      // of the answer
  std::vector<std::size_t> batch_sizes;  // every batch the objective saw, in order
  std::vector<double> points;            // every point evaluated, in order, row-major
};

// Loads `plugin` from the build tree's plugin folder, creates it with `options` and optimizes the
// shifted quadratic around `optimum` (times `scale`) with `budget` evaluations and task RNG seed `seed`.
SearchRun RunSearch(const std::string& plugin, const sdk::OptionValues& options, const std::vector<double>& optimum,
                    std::size_t budget, std::uint64_t seed, double scale = 1.0);

// Runs `plugin` twice with task seed `seed` and once with `seed + 1` (gtest expectations): the same
// seed must give the same answer, evaluation count and evaluated points, the other seed other points.
void ExpectSameRunForSameSeed(const std::string& plugin, const sdk::OptionValues& options, std::size_t dim,
                              std::size_t budget, std::uint64_t seed);

// The one-line message with which creating `plugin` with `options` fails ("" when it succeeds).
std::string CreationError(const std::string& plugin, const sdk::OptionValues& options);

}  // namespace eqbench::search_test
