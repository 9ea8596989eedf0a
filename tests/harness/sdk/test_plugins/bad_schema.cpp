// Test-only: a plugin whose options schema is invalid (a default outside its own range).
#include "eqbench/sdk/plugin.hpp"

namespace bad_schema {

eqbench::sdk::OptionsSchema Schema() {
  return {eqbench::sdk::IntOption("levels", 1, 2, 64, "grid values per parameter")};
}

class Centre final : public eqbench::sdk::Optimizer {
 public:
  explicit Centre(const eqbench::sdk::Options& /*options*/) {}
  eqbench::sdk::OptimizeResult Optimize(eqbench::sdk::Task& task) override {
    return {.params = std::vector<double>(task.objective.dim(), 0.5),
            .status = eqbench::sdk::Status::kConverged,
            .evaluations = 0,
            .message = "the centre"};
  }
};

}  // namespace bad_schema

EQBENCH_PLUGIN(bad_schema::Centre, "bad_schema", "0.0.1", "Test-only: an invalid options schema", bad_schema::Schema)
