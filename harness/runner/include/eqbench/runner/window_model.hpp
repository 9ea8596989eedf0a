// The SDK's EqualizerModel for one raw window, built on the trial's real equalizers: model-based
// plugins apply the true CTLE to their own waveforms and get the true tap map.
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include "eqbench/equalizers/equalizer.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/sdk/equalizer_model.hpp"

namespace eqbench::runner {

class WindowEqualizerModel final : public sdk::EqualizerModel {
 public:
  // `window_v` must outlive this object. Throws std::invalid_argument for an unknown equalizer.
  WindowEqualizerModel(std::span<const float> window_v, std::string_view equalizer, const eye::EyeOptions& eye_options);

  std::size_t front_end_params() const override { return has_ctle_ ? equalizers::Ctle::kParamNames.size() : 0; }
  std::size_t dfe_taps() const override { return equalizers::Dfe4::kParamNames.size(); }
  void ApplyFrontEnd(std::span<const double> front_end01, std::span<const float> in, std::span<float> out) override;
  std::vector<double> DfeTapsFor(std::span<const double> front_end01, std::span<const double> weights_v) override;

 private:
  std::span<const float> window_;
  bool has_ctle_;
  equalizers::Ctle ctle_;
  equalizers::Dfe4 dfe_;
  std::vector<float> front_end_out_;
};

}  // namespace eqbench::runner
