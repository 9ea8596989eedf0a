// Full-factorial grid search, the paper's grid-search baseline: `levels` evenly spaced values per
// parameter, l / (levels - 1) for l = 0 .. levels - 1 (an odd count includes the centre 0.5), and
// every combination of them, evaluated `batch` points per objective call; the answer is the best
// grid point.
//
// Order: when the levels^d grid points fit in the budget, all of them in lexicographic order (the
// first parameter varies slowest) and the status is kConverged. When they do not, as many distinct
// grid points as the budget allows, drawn uniformly at random with the task's stream (a truncated
// lexicographic sweep would only cover the corner where the first parameter is 0), and the status
// is kBudgetSpent.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "eqbench/sdk/fields.hpp"
#include "eqbench/sdk/plugin.hpp"

namespace eqbench::plugins {

// Hyperparameters.
struct GridSearchConfig {
  std::uint32_t levels = 5;
  std::size_t batch = 256;
};

const sdk::FieldTable<GridSearchConfig>& GridSearchFields() {
  using C = GridSearchConfig;
  constexpr sdk::OptionOrigin kOurs = sdk::OptionOrigin::kOurs;
  static const auto fields = sdk::FieldTable<C>()
                                 .Int(&C::levels, "levels", 2, 1001, kOurs,
                                      "grid values per parameter, evenly spaced over [0, 1] including both ends")
                                 .Int(&C::batch, "batch", 1, 1'000'000, kOurs,
                                      "points per objective call (a batch costs less than its points one by one)");
  return fields;
}

sdk::OptionsSchema GridSearchSchema() { return GridSearchFields().Schema(); }

// levels^dim, or nullopt when it exceeds 2^64 - 1 (far beyond any budget).
std::optional<std::uint64_t> GridSize(std::uint64_t levels, std::size_t dim) {
  std::uint64_t size = 1;
  for (std::size_t k = 0; k < dim; ++k) {
    if (size > std::numeric_limits<std::uint64_t>::max() / levels) return std::nullopt;
    size *= levels;
  }
  return size;
}

class GridSearch final : public sdk::Optimizer {
 public:
  explicit GridSearch(const sdk::Options& options) : config_(GridSearchFields().Read(options)) {}

  sdk::OptimizeResult Optimize(sdk::Task& task) override {
    sdk::Objective& objective = task.objective;
    const std::size_t dim = objective.dim();
    const std::optional<std::uint64_t> grid_size = GridSize(config_.levels, dim);
    const bool whole_grid = grid_size && *grid_size <= objective.remaining();
    const std::size_t total = whole_grid ? static_cast<std::size_t>(*grid_size) : objective.remaining();

    std::vector<std::uint32_t> level(dim, 0);  // the next grid point, as a level per parameter
    std::set<std::vector<std::uint32_t>> drawn;
    sdk::BestPoint best(dim);
    sdk::EvaluateInBatches(objective, total, config_.batch, best, [&](std::span<double> points) {
      for (std::size_t i = 0; i < points.size() / dim; ++i) {
        if (!whole_grid) DrawUnvisited(level, drawn, task.rng);
        for (std::size_t k = 0; k < dim; ++k)
          points[i * dim + k] = static_cast<double>(level[k]) / (config_.levels - 1);
        if (whole_grid) NextInLexicographicOrder(level);
      }
    });
    const std::string grid = std::to_string(config_.levels) + "^" + std::to_string(dim) + "-point grid";
    if (whole_grid) return best.Answer(sdk::Status::kConverged, "best of the whole " + grid);
    return best.Answer(sdk::Status::kBudgetSpent,
                       "best of " + std::to_string(total) + " random points of the " + grid + " (the budget)");
  }

 private:
  // The odometer step: the last parameter varies fastest (after the last point it wraps to the first).
  void NextInLexicographicOrder(std::vector<std::uint32_t>& level) const {
    for (std::size_t k = level.size(); k-- > 0;) {
      if (++level[k] < config_.levels) return;
      level[k] = 0;
    }
  }

  // A grid point not drawn before, uniformly among those (rejection: the grid is larger than the
  // budget, so unvisited points always remain).
  void DrawUnvisited(std::vector<std::uint32_t>& level, std::set<std::vector<std::uint32_t>>& drawn,
                     sdk::Rng& rng) const {
    do {
      for (std::uint32_t& l : level) l = static_cast<std::uint32_t>(rng.UniformInt(config_.levels));
    } while (!drawn.insert(level).second);
  }

  const GridSearchConfig config_;
};

}  // namespace eqbench::plugins

EQBENCH_PLUGIN(eqbench::plugins::GridSearch, "grid", "1.0.0",
               "Full-factorial grid search: every combination of evenly spaced values of the parameters",
               eqbench::plugins::GridSearchSchema)
