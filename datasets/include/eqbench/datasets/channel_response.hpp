// A unit's channel as the generator drives it (docs/physics.md §5): the transfer from the driver's
// source to the receiver ball, and the received pulse of one transmitted UI. The signal-integrity
// figures (`eqbench data info --plots`, `eqbench eye-report`) draw these.
#pragma once

#include <complex>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <vector>

#include "eqbench/datasets/generator.hpp"
#include "eqbench/datasets/signal.hpp"
#include "eqbench/datasets/touchstone.hpp"

namespace eqbench {

// The channel of one unit: its drawn parameters (the synthetic line, the transmitter's edges) and,
// for a unit generated on a Touchstone file, that file's through response, which then replaces the
// synthetic line behind a matched 50-ohm source and load (V_rx = H V_s / 2, as the generator does).
class UnitChannel {
 public:
  // The synthetic channel of `params`.
  explicit UnitChannel(const ChannelParams& params);
  // The channel of a unit generated on `touchstone` (read here; InputError as ReadTouchstone)
  // through `through` (nullopt: auto, as GeneratorThroughPath).
  UnitChannel(const ChannelParams& params, const std::filesystem::path& touchstone,
              std::optional<ThroughPath> through = std::nullopt);

  const ChannelParams& params() const { return params_; }
  bool is_touchstone() const { return touchstone_.has_value(); }
  // The Touchstone data and its through (Sdd21 for 4 ports, S21 for 2), at the file's frequencies.
  const std::optional<TouchstoneData>& touchstone() const { return touchstone_; }
  const std::vector<std::complex<double>>& through() const { return through_; }

  // The receiver voltage over the driver's Thevenin source voltage on the FFT grid
  // f_k = k / (n_fft dt), k = 0 .. n_fft / 2: EvaluateChannel's receiver for the synthetic model,
  // half the through (band-limited and extrapolated to DC as docs/physics.md §2.3 says) for a file.
  // n_fft even, 4 .. 2^22. Throws InputError for a file that cannot be sampled so.
  std::vector<std::complex<double>> ReceiverTransfer(double dt_ps, std::size_t n_fft) const;

 private:
  ChannelParams params_;
  std::optional<TouchstoneData> touchstone_;
  std::vector<std::complex<double>> through_;
};

// The received pulse: the receiver's response, in volts above its resting level, to one UI of
// pull-down drive of amplitude `swing_v` with the unit's raised-cosine edges (params.edge_ps), the
// pulse that a lone 0 bit among 1s sends (docs/physics.md §1.1: v_s = VDDQ - V_tx (1 - b)).
struct PulseResponse {
  double dt_ps = 0.0;     // spacing of v
  std::vector<double> v;  // v[n] at time n dt from the start of the pulse's first edge
  double ui_ps = 0.0;
  double peak_ps = 0.0;  // the main cursor: the time of the largest |v|
  double peak_v = 0.0;
  double dc_gain = 0.0;  // |H_rx(0)|: the pulse's area is swing x dc_gain x UI

  // v at `t_ps` (linear between samples, 0 outside the record).
  double At(double t_ps) const;
  // The cursor k UIs after the main one (k < 0: a pre-cursor), v(peak + k UI).
  double Cursor(int k) const { return At(peak_ps + k * ui_ps); }
};

// Simulates the pulse on a grid of dt_ps (1 ps for the figures) over n_fft samples (the channel's
// memory must fit in n_fft dt / 2; 2^17 ps = 131 ns by default). Throws std::invalid_argument for
// a non-positive dt, UI or swing, and InputError as ReceiverTransfer.
PulseResponse SimulatePulseResponse(const UnitChannel& channel, double swing_v, double ui_ps = kDdr5UiPs,
                                    double dt_ps = 1.0, std::size_t n_fft = std::size_t{1} << 17);

}  // namespace eqbench
