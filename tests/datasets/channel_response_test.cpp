// A unit's channel as the figures draw it: the received pulse of known channels (a matched lossless
// line, a Touchstone delay line), the area theorem on a lossy synthetic unit, and the transfer of a
// file unit against the generator's convention (V_rx = H V_s / 2).
#include "eqbench/datasets/channel_response.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <numeric>
#include <random>
#include <string>

#include <fmt/format.h>

#include "eqbench/datasets/generator.hpp"
#include "eqbench/datasets/signal.hpp"

namespace eqbench {
namespace {

namespace fs = std::filesystem;

constexpr double kSwingV = 0.6;
constexpr double kPsPerInch = 84.7253;  // 1/c

// A lossless line matched at both ends with no stub load: V_rx = V_s / 2 delayed by the flight time.
ChannelParams MatchedLosslessLine() {
  ChannelParams p;
  p.driver_ohm = p.board_z0_ohm = p.dimm_z0_ohm = p.odt_ohm = 40.0;
  p.nontarget_odt_ohm = 1e12;  // the other rank absent
  p.stub_length_in = 0.0;
  p.rx_cap_pf = 0.0;
  p.tan_delta = 0.0;
  p.skin_db_per_in = 0.0;
  p.edge_ps = 30.0;
  return p;
}

double Area(const PulseResponse& pulse) { return pulse.dt_ps * std::accumulate(pulse.v.begin(), pulse.v.end(), 0.0); }

TEST(ChannelResponseTest, MatchedLosslessLineReturnsHalfThePulseDelayedByTheFlightTime) {
  const ChannelParams p = MatchedLosslessLine();
  const PulseResponse pulse = SimulatePulseResponse(UnitChannel(p), kSwingV);
  const double flight_ps = (p.board_length_in + p.dimm_length_in) * kPsPerInch * std::sqrt(p.eps_eff);
  EXPECT_NEAR(pulse.dc_gain, 0.5, 1e-9) << "the other rank's 1e12 ohm";
  EXPECT_NEAR(pulse.peak_v, 0.5 * kSwingV, 1e-3 * kSwingV);
  // The flat top lasts UI - edge; its middle is half a UI after the pulse's middle edge time.
  const double middle_ps = flight_ps + 0.5 * p.edge_ps + 0.5 * kDdr5UiPs;
  EXPECT_NEAR(pulse.At(middle_ps), 0.5 * kSwingV, 1e-3 * kSwingV);
  EXPECT_NEAR(pulse.At(flight_ps - 5.0), 0.0, 1e-3 * kSwingV) << "nothing before the flight time";
  EXPECT_NEAR(pulse.At(flight_ps + kDdr5UiPs + p.edge_ps + 5.0), 0.0, 1e-3 * kSwingV) << "no ISI on a matched line";
  EXPECT_GT(pulse.peak_ps, flight_ps + p.edge_ps - 1.0);
  EXPECT_LT(pulse.peak_ps, flight_ps + kDdr5UiPs + 1.0);
  EXPECT_NEAR(Area(pulse), 0.5 * kSwingV * kDdr5UiPs, 1e-4 * kSwingV * kDdr5UiPs);
}

TEST(ChannelResponseTest, LossyUnitsKeepTheAreaTheoremAndSpreadThePulse) {
  for (int unit = 1; unit <= 3; ++unit) {
    SCOPED_TRACE(unit);
    const ChannelParams p = DrawChannelParams(7, unit, ProcessCorner::kNominal);
    const PulseResponse pulse = SimulatePulseResponse(UnitChannel(p), kSwingV);
    const double dc = std::abs(EvaluateChannel(p, 0.0).receiver);
    EXPECT_NEAR(pulse.dc_gain, dc, 1e-12);
    // The area of the received pulse is the transmitted area times the DC gain, but for the slow
    // tail of the skin effect beyond the 65 ns kept (about 0.1 %).
    EXPECT_NEAR(Area(pulse), kSwingV * dc * kDdr5UiPs, 3e-3 * kSwingV * dc * kDdr5UiPs);
    // Loss and reflections: the main cursor is below the DC level, and some energy lands a UI later.
    EXPECT_LT(pulse.peak_v, kSwingV * dc);
    EXPECT_GT(pulse.peak_v, 0.5 * kSwingV * dc);
    EXPECT_GT(std::abs(pulse.Cursor(1)) + std::abs(pulse.Cursor(2)), 1e-3 * kSwingV);
    EXPECT_NEAR(pulse.Cursor(0), pulse.peak_v, 1e-12);
  }
}

// A 2-port delay line S21 = g e^{-j 2 pi f tau} written as Touchstone (RI, Hz).
fs::path WriteDelayLine(const fs::path& folder, double gain, double delay_ps) {
  fs::create_directories(folder);
  const fs::path file = folder / "delay.s2p";
  std::ofstream out(file);
  out << "# Hz S RI R 50\n";
  for (int k = 0; k <= 6000; ++k) {
    const double f = k * 10e6;
    const std::complex<double> s21 =
        gain * std::exp(std::complex<double>(0.0, -2.0 * std::numbers::pi * f * delay_ps * 1e-12));
    out << fmt::format("{} 0 0 {:.17g} {:.17g} {:.17g} {:.17g} 0 0\n", f, s21.real(), s21.imag(), s21.real(),
                       s21.imag());
  }
  return file;
}

TEST(ChannelResponseTest, TouchstoneUnitIsHalfItsThroughBehindMatchedEnds) {
  const fs::path folder =
      fs::temp_directory_path() / ("eqbench-channel-response-" + std::to_string(std::random_device{}()));
  const fs::path file = WriteDelayLine(folder, 0.8, 700.0);
  ChannelParams p = DrawChannelParams(1, 1, ProcessCorner::kNominal);
  const UnitChannel channel(p, file);
  fs::remove_all(folder);
  ASSERT_TRUE(channel.is_touchstone());
  ASSERT_EQ(channel.through().size(), 6001u);
  EXPECT_NEAR(std::abs(channel.through()[320]), 0.8, 1e-12) << "S21 at 3.2 GHz, as the file says";

  const std::vector<std::complex<double>> transfer = channel.ReceiverTransfer(10.0, 1 << 14);
  EXPECT_NEAR(std::abs(transfer[0]), kTouchstoneSourceGain * 0.8, 1e-5);
  const PulseResponse pulse = SimulatePulseResponse(channel, kSwingV);
  EXPECT_NEAR(pulse.dc_gain, 0.4, 2e-5);
  EXPECT_NEAR(pulse.At(700.0 + 0.5 * p.edge_ps + 0.5 * kDdr5UiPs), 0.4 * kSwingV, 2e-3 * kSwingV);
  EXPECT_NEAR(pulse.At(690.0 - p.edge_ps), 0.0, 2e-3 * kSwingV);
  EXPECT_NEAR(Area(pulse), 0.4 * kSwingV * kDdr5UiPs, 1e-3 * kSwingV * kDdr5UiPs);
}

TEST(ChannelResponseTest, RefusesWhatCannotBeSimulated) {
  const UnitChannel channel(ChannelParams{});
  EXPECT_THROW(SimulatePulseResponse(channel, 0.0), std::invalid_argument);
  EXPECT_THROW(SimulatePulseResponse(channel, kSwingV, -1.0), std::invalid_argument);
  EXPECT_THROW(channel.ReceiverTransfer(1.0, 3), std::invalid_argument);
}

}  // namespace
}  // namespace eqbench
