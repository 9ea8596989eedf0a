// What the encoder's first layer sees of a window (docs/latent.md, "Input"): the samples
// themselves (the paper), the samples sorted, or the eye's per-column envelopes folded on the
// recovered clock and centred on the eye. Computed in plain C++ (no LibTorch) by every user of a
// model: training, the deterministic and the MC-dropout encodings.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "eqbench/eye/eye.hpp"
#include "eqbench/latent/encoder_config.hpp"

namespace eqbench::latent {

// The eye options the envelope input folds with: the labeler's (the dataset's dt and UI, 1 ps
// grid, the 35 ps x 80 mV mask), so that the features hold what the label is computed from.
eye::EyeOptions EnvelopeEyeOptions(double dt_ps, double ui_ps);

class InputFeatures {
 public:
  // Throws std::invalid_argument for a time base the eye refuses (envelopes only).
  InputFeatures(InputTransform input, std::size_t input_length, double dt_ps, double ui_ps);

  InputTransform input() const { return input_; }
  std::size_t input_length() const { return input_length_; }
  // Features per window: input_length for raw and sorted, 2N for the envelopes (N = ceil(UI / 1 ps)).
  std::size_t width() const { return width_; }

  // The features of a whole number of windows of input_length samples, row-major count x width.
  // Envelopes, per window: with U_j, L_j the eye's column bounds (docs/physics.md §4.1), c its
  // centre column and y_c its centre voltage, feature k < N is U_{(c - N/2 + k) mod N} - y_c and
  // feature N + k is y_c - L_{(c - N/2 + k) mod N}, in volts: the lower envelope of the upper
  // level and the upper envelope of the lower level across one UI, the eye centre at k = N/2.
  std::vector<float> Compute(std::span<const float> windows) const;

 private:
  InputTransform input_;
  std::size_t input_length_;
  eye::EyeOptions eye_options_;
  std::size_t width_;
};

}  // namespace eqbench::latent
