// Host-side stand-ins shared by the SDK and loader tests.
#pragma once

#include <cstddef>
#include <span>
#include <stdexcept>
#include <string_view>

#include "eqbench/sdk/optimizer.hpp"

namespace eqbench::sdk::testing {

// Every point scores 1.
class ConstantObjective final : public Objective {
 public:
  using Objective::Objective;

 protected:
  void EvaluateBatch(std::span<const double>, std::span<double> values, std::span<double>) override {
    for (double& v : values) v = 1.0;
  }
};

// A training set for optimizers that must not draw from it.
class NoTrainingSet final : public TrainingSet {
 public:
  std::size_t units() const override { return 0; }
  std::size_t windows() const override { return 0; }
  Rng& rng() override { throw std::logic_error("NoTrainingSet has no stream"); }
  Task& SampleTask(Rng&) override { throw std::logic_error("NoTrainingSet has no tasks"); }
  std::size_t validation_windows() const override { return 0; }
  Task& ValidationTask(std::size_t, Rng&) override {
    throw std::logic_error("NoTrainingSet has no validation windows");
  }
};

class SilentProgress final : public Progress {
 public:
  void Report(double, std::string_view) override {}
};

}  // namespace eqbench::sdk::testing
