#include "eqbench/runner/window_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "eqbench/equalizers/window_equalizer.hpp"

namespace eqbench::runner {

WindowEqualizerModel::WindowEqualizerModel(std::span<const float> window_v, std::string_view equalizer,
                                           const eye::EyeOptions& eye_options)
    : window_(window_v),
      has_ctle_(equalizer == "ctle-dfe4"),
      ctle_(equalizers::CtleOptionsFor(eye_options)),
      dfe_(equalizers::DfeOptionsFor(eye_options)) {
  if (!has_ctle_ && equalizer != "dfe4")
    throw std::invalid_argument(fmt::format("equalizer model: unknown equalizer '{}' (dfe4, ctle-dfe4)", equalizer));
}

void WindowEqualizerModel::ApplyFrontEnd(std::span<const double> front_end01, std::span<const float> in,
                                         std::span<float> out) {
  if (front_end01.size() != front_end_params())
    throw std::invalid_argument(fmt::format("equalizer model: {} front-end values, the front end takes {}",
                                            front_end01.size(), front_end_params()));
  if (in.size() != out.size())
    throw std::invalid_argument(
        fmt::format("equalizer model: input of {} samples, output of {}", in.size(), out.size()));
  if (!has_ctle_) {
    std::copy(in.begin(), in.end(), out.begin());
    return;
  }
  ctle_.Apply(in, equalizers::Ctle::MapParams(front_end01), out);  // MapParams checks the range
}

std::vector<double> WindowEqualizerModel::DfeTapsFor(std::span<const double> front_end01,
                                                     std::span<const double> weights_v) {
  if (weights_v.size() != dfe_taps())
    throw std::invalid_argument(
        fmt::format("equalizer model: {} tap weights, the DFE has {}", weights_v.size(), dfe_taps()));
  front_end_out_.resize(window_.size());
  ApplyFrontEnd(front_end01, window_, front_end_out_);
  // The DFE scales its ranges by the swing of its own input (docs/physics.md, section 3.1); the
  // weights at t = 1 are the range half-widths W_i.
  const double swing_v = eye::ComputeLevels(front_end_out_).swing_v;
  const std::vector<double> all_ones(dfe_taps(), 1.0);
  const std::array<double, 4> half_width = dfe_.TapWeights(all_ones, swing_v);
  std::vector<double> taps(dfe_taps());
  for (std::size_t i = 0; i < taps.size(); ++i) {
    if (!std::isfinite(weights_v[i]))
      throw std::invalid_argument(fmt::format("equalizer model: tap weight {} is not finite", i));
    // w = (2t - 1) W; a zero range (a flat window) leaves the tap at no equalization.
    const double t = half_width[i] > 0.0 ? 0.5 * (weights_v[i] / half_width[i] + 1.0) : 0.5;
    taps[i] = std::clamp(t, 0.0, 1.0);
  }
  return taps;
}

}  // namespace eqbench::runner
