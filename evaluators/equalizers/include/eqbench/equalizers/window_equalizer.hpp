// An equalizer bound to one raw window, on an eye's time base: what the eye objective, the latent
// objective, the deployment check, the report's eye figures and the Python module apply.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "eqbench/equalizers/equalizer.hpp"
#include "eqbench/eye/eye.hpp"

namespace eqbench::equalizers {

// The equalizer options matching an eye time base (sample spacing and UI of the dataset).
DfeOptions DfeOptionsFor(const eye::EyeOptions& eye_options);
CtleOptions CtleOptionsFor(const eye::EyeOptions& eye_options);

// DFE-4's decision timing depends only on the raw window, so it is measured once here instead of
// once per parameter vector; CTLE+DFE-4 measures it on its CTLE's output (which it keeps between
// calls with the same CTLE parameters).
class WindowEqualizer {
 public:
  // `window_v` must outlive this object. Throws std::invalid_argument for an unknown equalizer
  // or a window the equalizer refuses (shorter than two UIs, non-finite samples).
  WindowEqualizer(std::span<const float> window_v, std::string_view equalizer, const eye::EyeOptions& eye_options);

  int num_params() const { return equalizer_->num_params(); }
  std::span<const float> raw() const { return window_; }
  // The equalized window for `params01` (valid until the next call). Throws what Equalizer::Apply throws.
  std::span<const float> Apply(std::span<const double> params01);

 private:
  std::span<const float> window_;
  std::unique_ptr<Equalizer> equalizer_;
  std::optional<DecisionTiming> dfe_timing_;  // set when the equalizer is DFE-4
  std::vector<float> equalized_;
};

}  // namespace eqbench::equalizers
