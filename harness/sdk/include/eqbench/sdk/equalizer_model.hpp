// What a parameter vector does to a waveform, for methods that model the link instead of
// searching it (zero forcing, MMSE: what PyBERT-style tools do). The harness implements it with the
// trial's real equalizers, so a model-based plugin never re-implements the CTLE or the tap map.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace eqbench::sdk {

class EqualizerModel {
 public:
  virtual ~EqualizerModel() = default;

  // How many leading parameters drive the linear front end (the CTLE): 0 for "dfe4", 4 for
  // "ctle-dfe4". The DFE taps follow them.
  virtual std::size_t front_end_params() const = 0;
  // How many symbol-spaced DFE taps follow; tap i (0-based) cancels the (i+1)-th post-cursor.
  virtual std::size_t dfe_taps() const = 0;

  // The linear front end set by `front_end01` (front_end_params() values in [0,1]) applied to any
  // waveform sampled like the task's window; the identity copy when there is no front end. Throws
  // std::invalid_argument for a wrong count, a value outside [0,1] or in.size() != out.size().
  virtual void ApplyFrontEnd(std::span<const double> front_end01, std::span<const float> in, std::span<float> out) = 0;

  // The normalized taps (dfe_taps() values, clipped to [0,1]) whose feedback weights are
  // `weights_v` volts on this task's window after the front end `front_end01`: the DFE subtracts
  // F_k = sum_i w_i b_(k-i) from symbol k, decisions b = +1 or -1 (docs/physics.md, section 3.1).
  // Throws std::invalid_argument for wrong counts or non-finite weights.
  virtual std::vector<double> DfeTapsFor(std::span<const double> front_end01, std::span<const double> weights_v) = 0;
};

}  // namespace eqbench::sdk
