#include "search_test_support.hpp"

#include <cmath>
#include <exception>

#include <gtest/gtest.h>

#include "eqbench/plugin_host/plugin_host.hpp"
#include "eqbench/sdk/rng.hpp"
#include "eqbench/sdk/task.hpp"

namespace eqbench::search_test {

ShiftedQuadratic::ShiftedQuadratic(std::vector<double> optimum, std::size_t budget, double scale)
    : sdk::Objective(optimum.size(), budget), optimum_(std::move(optimum)), scale_(scale) {}

double ShiftedQuadratic::DistanceToOptimum(std::span<const double> point) const {
  double squared = 0.0;
  for (std::size_t k = 0; k < optimum_.size(); ++k) squared += (point[k] - optimum_[k]) * (point[k] - optimum_[k]);
  return std::sqrt(squared);
}

void ShiftedQuadratic::EvaluateBatch(std::span<const double> points_row_major, std::span<double> values,
                                     std::span<double> /*uncertainty: none*/) {
  batch_sizes_.push_back(values.size());
  points_.insert(points_.end(), points_row_major.begin(), points_row_major.end());
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double distance = DistanceToOptimum(points_row_major.subspan(i * dim(), dim()));
    values[i] = scale_ * (1.0 - distance * distance);
  }
}

std::vector<double> OffCentreOptimum(std::size_t dim) {
  std::vector<double> optimum(dim);
  for (std::size_t k = 0; k < dim; ++k)
    optimum[k] = 0.2 + 0.6 * static_cast<double>((3 * k) % dim) / static_cast<double>(dim - 1) + 0.013;
  return optimum;
}

namespace {

const plugin_host::PluginHost& Host() {
  static const plugin_host::PluginHost host({EQBENCH_PLUGIN_DIR});
  return host;
}

}  // namespace

SearchRun RunSearch(const std::string& plugin, const sdk::OptionValues& options, const std::vector<double>& optimum,
                    std::size_t budget, std::uint64_t seed, double scale) {
  plugin_host::HostedOptimizer optimizer = Host().Create(plugin, options);
  ShiftedQuadratic objective(optimum, budget, scale);
  sdk::Rng rng(seed);
  sdk::Task task{.window_v = {}, .dt_ps = 10.0, .ui_ps = 156.25, .state = {}, .objective = objective, .rng = rng};
  SearchRun run{.result = optimizer.Optimize(task),
                .distance_to_optimum = 0.0,
                .batch_sizes = objective.batch_sizes(),
                .points = objective.points()};
  if (run.result.params.size() == optimum.size())
    run.distance_to_optimum = objective.DistanceToOptimum(run.result.params);
  return run;
}

void ExpectSameRunForSameSeed(const std::string& plugin, const sdk::OptionValues& options, std::size_t dim,
                              std::size_t budget, std::uint64_t seed) {
  const std::vector<double> optimum = OffCentreOptimum(dim);
  const SearchRun first = RunSearch(plugin, options, optimum, budget, seed);
  const SearchRun second = RunSearch(plugin, options, optimum, budget, seed);
  ASSERT_NE(first.result.status, sdk::Status::kFailed) << first.result.message;
  EXPECT_EQ(first.result.params, second.result.params);
  EXPECT_EQ(first.result.evaluations, second.result.evaluations);
  EXPECT_EQ(first.points, second.points);
  EXPECT_NE(first.points, RunSearch(plugin, options, optimum, budget, seed + 1).points);
}

std::string CreationError(const std::string& plugin, const sdk::OptionValues& options) {
  try {
    Host().Create(plugin, options);
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

}  // namespace eqbench::search_test
