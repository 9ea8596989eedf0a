// A unit's channel as the generator drives it: the receiver transfer on an FFT grid and the
// received pulse of one UI (docs/physics.md §5).
#include "eqbench/datasets/channel_response.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "eqbench/datasets/input_error.hpp"
#include "real_fft.hpp"

namespace eqbench {

UnitChannel::UnitChannel(const ChannelParams& params) : params_(params) {}

UnitChannel::UnitChannel(const ChannelParams& params, const std::filesystem::path& touchstone,
                         std::optional<ThroughPath> through)
    : params_(params), touchstone_(ReadTouchstone(touchstone)) {
  through_ = ThroughResponse(*touchstone_, ChooseThroughPath(*touchstone_, through));
}

std::vector<std::complex<double>> UnitChannel::ReceiverTransfer(double dt_ps, std::size_t n_fft) const {
  if (!(dt_ps > 0.0) || n_fft < 4 || n_fft % 2 != 0 || n_fft > (std::size_t{1} << 22))
    throw std::invalid_argument(fmt::format("receiver transfer on {} points every {} ps", n_fft, dt_ps));
  std::vector<std::complex<double>> transfer(n_fft / 2 + 1);
  if (!touchstone_) {
    const double df_hz = 1.0 / (static_cast<double>(n_fft) * dt_ps * 1e-12);
    for (std::size_t k = 0; k < transfer.size(); ++k)
      transfer[k] = EvaluateChannel(params_, static_cast<double>(k) * df_hz).receiver;
    return transfer;
  }
  // As the generator does (generator.cpp, TouchstoneTransfer): the through's impulse response on the
  // file's own record length, then its spectrum on this grid.
  const ImpulseResponse impulse = ToImpulseResponse(
      touchstone_->freq_hz, through_, dt_ps, ImpulseFftSize(touchstone_->freq_hz, dt_ps), n_fft / 2, touchstone_->name);
  RealFft fft(n_fft);
  std::fill(fft.real().begin(), fft.real().end(), 0.0);
  std::copy(impulse.taps.begin(), impulse.taps.end(), fft.real().begin());
  fft.Forward();
  for (std::size_t k = 0; k < transfer.size(); ++k) transfer[k] = kTouchstoneSourceGain * fft.spectrum()[k];
  return transfer;
}

double PulseResponse::At(double t_ps) const {
  const double position = t_ps / dt_ps;
  if (!(position >= 0.0) || position > static_cast<double>(v.size() - 1)) return 0.0;
  const auto below = std::min(static_cast<std::size_t>(position), v.size() - 2);
  const double fraction = position - static_cast<double>(below);
  return v[below] + fraction * (v[below + 1] - v[below]);
}

PulseResponse SimulatePulseResponse(const UnitChannel& channel, double swing_v, double ui_ps, double dt_ps,
                                    std::size_t n_fft) {
  if (!(swing_v > 0.0) || !(ui_ps > 0.0) || !(dt_ps > 0.0))
    throw std::invalid_argument(fmt::format("pulse of {} V over a UI of {} ps every {} ps", swing_v, ui_ps, dt_ps));
  const std::vector<std::complex<double>> transfer = channel.ReceiverTransfer(dt_ps, n_fft);
  // One UI of drive, its first edge centred half an edge after t = 0 so that it starts there.
  const double edge_ps = channel.params().edge_ps;
  RealFft fft(n_fft);
  for (std::size_t n = 0; n < n_fft; ++n) {
    const double t = static_cast<double>(n) * dt_ps - 0.5 * edge_ps;
    fft.real()[n] = RaisedCosineEdge(t, edge_ps) - RaisedCosineEdge(t - ui_ps, edge_ps);
  }
  fft.Forward();
  for (std::size_t k = 0; k < fft.bins(); ++k) fft.spectrum()[k] *= swing_v * transfer[k];
  fft.Inverse();

  PulseResponse pulse{
      .dt_ps = dt_ps, .v = {}, .ui_ps = ui_ps, .peak_ps = 0.0, .peak_v = 0.0, .dc_gain = std::abs(transfer[0])};
  // The second half of the record stands for negative times (the product is circular): a causal
  // channel that settles within half the record leaves it at zero, so it is not kept.
  pulse.v.assign(fft.real().begin(), fft.real().begin() + static_cast<std::ptrdiff_t>(n_fft / 2));
  const auto peak =
      std::max_element(pulse.v.begin(), pulse.v.end(), [](double a, double b) { return std::abs(a) < std::abs(b); });
  pulse.peak_ps = static_cast<double>(peak - pulse.v.begin()) * dt_ps;
  pulse.peak_v = *peak;
  return pulse;
}

}  // namespace eqbench
