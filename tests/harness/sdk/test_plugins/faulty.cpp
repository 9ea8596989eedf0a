// Test-only: a plugin that misbehaves on request (option `fault`), to check that every fault
// becomes a message or a failed result, never a crash or an exception in the host.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "eqbench/sdk/plugin.hpp"

namespace faulty {

eqbench::sdk::OptionsSchema Schema() {
  return {eqbench::sdk::StringOption("fault", "none",
                                     {"none", "throw_in_constructor", "throw_in_fit", "throw_in_optimize",
                                      "throw_non_standard", "point_outside_box", "nan", "wrong_length", "out_of_range"},
                                     "how to misbehave")};
}

class Faulty final : public eqbench::sdk::Optimizer {
 public:
  explicit Faulty(const eqbench::sdk::Options& options) : fault_(options.GetString("fault")) {
    if (fault_ == "throw_in_constructor")
      throw std::invalid_argument("faulty: refused in the constructor\nsecond line");
  }

  void Fit(eqbench::sdk::TrainingSet& /*training*/, eqbench::sdk::Progress& /*progress*/) override {
    if (fault_ == "throw_in_fit") throw std::runtime_error("faulty: refused to fit");
  }

  eqbench::sdk::OptimizeResult Optimize(eqbench::sdk::Task& task) override {
    const std::size_t dim = task.objective.dim();
    std::vector<double> centre(dim, 0.5);
    task.objective.EvaluateOne(centre);  // one evaluation, so the count is visible in every case
    if (fault_ == "throw_in_optimize") throw std::runtime_error("faulty: refused to optimize");
    if (fault_ == "throw_non_standard") throw 42;
    if (fault_ == "point_outside_box") {
      std::vector<double> outside(dim, 1.5);
      task.objective.EvaluateOne(outside);
    }
    std::vector<double> params = centre;
    if (fault_ == "nan") params[0] = std::numeric_limits<double>::quiet_NaN();
    if (fault_ == "wrong_length") params.pop_back();
    if (fault_ == "out_of_range") params[dim - 1] = -0.25;
    return {.params = params, .status = eqbench::sdk::Status::kConverged, .evaluations = 0, .message = "the centre"};
  }

 private:
  std::string fault_;
};

}  // namespace faulty

EQBENCH_PLUGIN(faulty::Faulty, "faulty", "0.0.1", "Test-only: misbehaves as its option fault says", faulty::Schema)
