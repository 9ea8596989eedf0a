// The synthetic DDR5-6400 write channel. Read next to docs/physics.md §1: each function below is
// one of its equations. The process-corner table (the only tuning knobs) is at the top.
#include "eqbench/datasets/generator.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>

#include "eqbench/datasets/dataset.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/random.hpp"
#include "eqbench/datasets/touchstone.hpp"
#include "real_fft.hpp"

namespace eqbench {

namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

// ---- Process-corner distributions (uniform in [lo, hi]; see docs/datasets.md) ----------------
// The order of this table is the order of the draws: append new entries at the end only.
using P = ChannelParams;
const ChannelParamDistribution kDistributions[] = {
    {"vddq_v", &P::vddq_v, 1.1, 1.1, 1.1, 1.1, "V, supply of the POD terminations"},
    {"driver_ohm", &P::driver_ohm, 34.0, 40.0, 40.0, 48.0, "ohm, CPU driver output impedance"},
    {"odt_ohm", &P::odt_ohm, 40.0, 60.0, 40.0, 60.0, "ohm, target DRAM termination"},
    {"nontarget_odt_ohm", &P::nontarget_odt_ohm, 60.0, 120.0, 100.0, 180.0, "ohm, other rank's termination"},
    {"rx_cap_pf", &P::rx_cap_pf, 0.6, 0.9, 0.9, 1.2, "pF, DRAM input capacitance"},
    {"board_length_in", &P::board_length_in, 3.0, 5.0, 4.0, 5.5, "inch, motherboard trace"},
    {"board_z0_ohm", &P::board_z0_ohm, 38.0, 45.0, 34.0, 40.0, "ohm, motherboard trace impedance"},
    {"dimm_length_in", &P::dimm_length_in, 0.8, 1.5, 1.2, 1.8, "inch, DIMM trace to the T"},
    {"dimm_z0_ohm", &P::dimm_z0_ohm, 42.0, 50.0, 46.0, 54.0, "ohm, DIMM trace and stub impedance"},
    {"stub_length_in", &P::stub_length_in, 0.3, 0.5, 0.5, 0.7, "inch, stub to the other rank"},
    {"eps_eff", &P::eps_eff, 3.8, 4.2, 4.0, 4.4, "effective dielectric constant"},
    {"tan_delta", &P::tan_delta, 0.015, 0.022, 0.018, 0.024, "dielectric loss tangent"},
    {"skin_db_per_in", &P::skin_db_per_in, 0.06, 0.08, 0.07, 0.09, "dB/inch at 1 GHz, conductor loss"},
    {"edge_ps", &P::edge_ps, 30.0, 40.0, 35.0, 45.0, "ps, full raised-cosine edge"},
    {"rj_ps", &P::rj_ps, 1.0, 2.0, 1.5, 2.5, "ps rms, random jitter per edge"},
    {"clock_phase_ui", &P::clock_phase_ui, 0.0, 1.0, 0.0, 1.0, "UI, bit-clock phase at the first sample"},
    {"fext_a_ps", &P::fext_a_ps, 0.3, 1.0, 0.6, 1.5, "ps, far-end coupling of aggressor A"},
    {"fext_b_ps", &P::fext_b_ps, 0.3, 1.0, 0.6, 1.5, "ps, far-end coupling of aggressor B"},
    {"skew_a_ps", &P::skew_a_ps, -78.0, 78.0, -78.0, 78.0, "ps, aggressor A timing skew"},
    {"skew_b_ps", &P::skew_b_ps, -78.0, 78.0, -78.0, 78.0, "ps, aggressor B timing skew"},
    {"noise_mv", &P::noise_mv, 2.0, 3.0, 2.5, 3.5, "mV rms, random noise at the receiver"},
    {"supply_tone_mv", &P::supply_tone_mv, 25.0, 45.0, 25.0, 45.0, "mV, VDDQ ripple amplitude"},
    {"supply_tone_mhz", &P::supply_tone_mhz, 0.5, 2.0, 0.5, 2.0, "MHz, VDDQ ripple frequency"},
    {"supply_tone_phase", &P::supply_tone_phase, 0.0, 2.0 * kPi, 0.0, 2.0 * kPi, "rad, VDDQ ripple phase"},
    {"trained_mask_margin_mv", &P::trained_mask_margin_mv, 38.0, 42.0, 38.0, 42.0,
     "mV, drive-strength training target"},
};

// Samples simulated before the record starts and thrown away: longer than the channel's memory,
// so neither the start-up transient nor the FFT's circular wrap reaches the record.
constexpr std::size_t kWarmupSamples = 8192;
constexpr double kPsPerInchInVacuum = 84.7253;  // 1/c
constexpr double kNepersPerDb = 1.0 / 8.685889638065037;
constexpr double kLossReferenceHz = 1e9;  // skin_db_per_in and the dielectric delay are quoted at 1 GHz
// Drive-strength training (docs/physics.md §1.5).
constexpr double kMinTxSwingV = 0.1;  // the weakest drive the training may choose
constexpr int kTrainingWindows = 32;  // windows spread over the record
constexpr int kTrainingBisections = 30;

// ---- The channel: lossy lines and terminations as ABCD matrices (docs/physics.md §1.2) --------

// gamma * length of a lossy line at f: conductor (skin) loss in sqrt(j f), dielectric loss and
// delay through the constant-tan-delta power law (j f)^(1 - theta/pi). Both are causal.
Complex PropagationExponent(const ChannelParams& p, double length_in, double f_hz) {
  if (f_hz <= 0.0) return 0.0;
  const Complex jx(0.0, f_hz / kLossReferenceHz);
  const Complex skin = p.skin_db_per_in * kNepersPerDb * std::sqrt(2.0) * std::sqrt(jx);
  const double delay_s = kPsPerInchInVacuum * std::sqrt(p.eps_eff) * 1e-12;
  const double theta = std::atan(p.tan_delta);
  const Complex dielectric = Complex(0.0, 2.0 * kPi * f_hz * delay_s) * std::pow(jx, -theta / kPi);
  return length_in * (skin + dielectric);
}

struct Abcd {
  Complex a, b, c, d;
  Abcd operator*(const Abcd& o) const {
    return {a * o.a + b * o.c, a * o.b + b * o.d, c * o.a + d * o.c, c * o.b + d * o.d};
  }
};

Abcd LineSection(Complex gamma_length, double z0) {
  const Complex ch = std::cosh(gamma_length);
  const Complex sh = std::sinh(gamma_length);
  return {ch, z0 * sh, sh / z0, ch};
}

Complex InputImpedance(const Abcd& m, Complex load) { return (m.a * load + m.b) / (m.c * load + m.d); }

Complex TerminationImpedance(double ohms, double cap_pf, double f_hz) {
  const Complex y_cap(0.0, 2.0 * kPi * f_hz * cap_pf * 1e-12);
  return 1.0 / (1.0 / ohms + y_cap);
}

}  // namespace

// Driver (Thevenin, R_drv) -> board line -> DIMM line -> T: the target DRAM's ODT||C_in, and a
// stub to the other rank's ODT||C_in.
ChannelTransfer EvaluateChannel(const ChannelParams& p, double f_hz) {
  const double stub_z0 = p.dimm_z0_ohm;
  const Abcd stub = LineSection(PropagationExponent(p, p.stub_length_in, f_hz), stub_z0);
  const Complex stub_admittance =
      1.0 / InputImpedance(stub, TerminationImpedance(p.nontarget_odt_ohm, p.rx_cap_pf, f_hz));
  const Abcd path = LineSection(PropagationExponent(p, p.board_length_in, f_hz), p.board_z0_ohm) *
                    LineSection(PropagationExponent(p, p.dimm_length_in, f_hz), p.dimm_z0_ohm) *
                    Abcd{1.0, 0.0, stub_admittance, 1.0};
  const Complex load = TerminationImpedance(p.odt_ohm, p.rx_cap_pf, f_hz);
  const Complex z_in = InputImpedance(path, load);
  const Complex pin = z_in / (z_in + p.driver_ohm);
  // V_rx / V_pin through the cascade: V_pin = A V_rx + B I_rx with I_rx = V_rx / load.
  const Complex receiver = pin * load / (path.a * load + path.b);
  return {receiver, pin};
}

namespace {

// ---- The transmitter: NRZ with raised-cosine edges and random jitter (§1.1) -------------------

// Normalized NRZ levels b(t) in {0, 1} with finite edges, sampled at n * dt for n < length.
// Bit k occupies [(k + phase) UI, (k + 1 + phase) UI) shifted by skew; each transition is
// centred on its nominal time plus Gaussian jitter.
std::vector<double> NrzWaveform(Rng& rng, std::size_t length, double dt_ps, double ui_ps, double phase_ui,
                                double skew_ps, double edge_ps, double rj_ps) {
  const auto bit_count = static_cast<std::size_t>(std::ceil(length * dt_ps / ui_ps)) + 3;
  std::vector<double> level(bit_count);
  std::vector<double> transition_ps(bit_count);  // transition_ps[k]: between bit k-1 and bit k
  for (std::size_t k = 0; k < bit_count; ++k) {
    level[k] = rng.Bit() ? 1.0 : 0.0;
    transition_ps[k] = (static_cast<double>(k) + phase_ui - 1.0) * ui_ps + skew_ps + rj_ps * rng.Normal();
  }
  const double half_edge = 0.5 * edge_ps;
  std::vector<double> wave(length);
  std::size_t next = 1;  // the first transition whose edge has not ended
  for (std::size_t n = 0; n < length; ++n) {
    const double t = static_cast<double>(n) * dt_ps;
    while (next < bit_count && transition_ps[next] + half_edge <= t) ++next;
    double v = level[next - 1];
    if (next < bit_count) v += (level[next] - level[next - 1]) * RaisedCosineEdge(t - transition_ps[next], edge_ps);
    wave[n] = v;
  }
  return wave;
}

std::size_t FftSizeFor(std::size_t samples) {
  std::size_t n = 1;
  while (n < samples) n <<= 1;
  return n;
}

// The receiver and driver-pin transfer functions on the FFT grid f_k = k / (N dt).
struct GridTransfer {
  std::vector<Complex> receiver;
  std::vector<Complex> driver_pin;
};

GridTransfer SyntheticTransfer(const ChannelParams& p, RealFft& fft, double dt_ps) {
  GridTransfer grid{std::vector<Complex>(fft.bins()), std::vector<Complex>(fft.bins())};
  const double df_hz = 1.0 / (static_cast<double>(fft.size()) * dt_ps * 1e-12);
  for (std::size_t k = 0; k < fft.bins(); ++k) {
    const ChannelTransfer t = EvaluateChannel(p, static_cast<double>(k) * df_hz);
    grid.receiver[k] = t.receiver;
    grid.driver_pin[k] = t.driver_pin;
  }
  return grid;
}

// A measured channel: the file's through response as an impulse response, with a matched 50-ohm
// source and load (V_rx = H V_s / 2, V_pin = V_s / 2; docs/physics.md §2). Records the file's
// checksum, the through used and its loss in `channel`.
GridTransfer TouchstoneTransfer(const std::filesystem::path& file, std::optional<ThroughPath> requested, RealFft& fft,
                                double dt_ps, ChannelFileInfo& channel) {
  const TouchstoneData data = ReadTouchstone(file);
  const ThroughPath path = ChooseThroughPath(data, requested);
  const std::vector<Complex> through = ThroughResponse(data, path);
  channel.sha256 = Sha256OfFile(file);
  channel.through = ThroughPathName(path);
  channel.loss_db = InsertionLossDb(data.freq_hz, through, kLossReportHz);
  const ImpulseResponse impulse = ToImpulseResponse(data.freq_hz, through, dt_ps, ImpulseFftSize(data.freq_hz, dt_ps),
                                                    std::min(kWarmupSamples, fft.size()), file.string());
  std::fill(fft.real().begin(), fft.real().end(), 0.0);
  std::copy(impulse.taps.begin(), impulse.taps.end(), fft.real().begin());
  fft.Forward();
  GridTransfer grid{std::vector<Complex>(fft.bins()), std::vector<Complex>(fft.bins(), kTouchstoneSourceGain)};
  for (std::size_t k = 0; k < fft.bins(); ++k) grid.receiver[k] = kTouchstoneSourceGain * fft.spectrum()[k];
  return grid;
}

double Median(std::vector<double> values) {
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

// The received record for a driver swing: d_o = VDDQ - swing * rx + impairments.
void ReceivedRecord(double vddq_v, double swing_v, const std::vector<double>& rx,
                    const std::vector<double>& impairments, std::size_t offset, std::span<float> out) {
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = static_cast<float>(vddq_v - swing_v * rx[offset + i] + impairments[offset + i]);
}

// The controller trains the driver's swing so that the median mask margin over a few windows
// spread across the record meets the unit's target; bisection, as the margin grows with the
// swing. Limited to what the driver can deliver (kMinTxSwingV .. VDDQ).
double TrainTxSwing(const ChannelParams& p, const std::vector<double>& rx, const std::vector<double>& impairments,
                    const MaskMarginProbe& probe) {
  const std::size_t length = std::min(kWindowSamples, rx.size());
  std::vector<float> window(length);
  auto median_margin = [&](double swing_v) {
    std::vector<double> margins;
    for (int k = 0; k < kTrainingWindows; ++k) {
      const std::size_t offset = (rx.size() - length) * static_cast<std::size_t>(k) / (kTrainingWindows - 1);
      ReceivedRecord(p.vddq_v, swing_v, rx, impairments, offset, window);
      margins.push_back(probe(window));
    }
    return Median(std::move(margins));
  };
  double lo = kMinTxSwingV, hi = p.vddq_v;
  if (median_margin(hi) <= p.trained_mask_margin_mv) return hi;
  if (median_margin(lo) >= p.trained_mask_margin_mv) return lo;
  for (int i = 0; i < kTrainingBisections; ++i) {
    const double mid = 0.5 * (lo + hi);
    (median_margin(mid) < p.trained_mask_margin_mv ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace

double RaisedCosineEdge(double t_ps, double edge_ps) {
  if (t_ps <= -0.5 * edge_ps) return 0.0;
  if (t_ps >= 0.5 * edge_ps) return 1.0;
  return 0.5 * (1.0 - std::cos(kPi * (t_ps / edge_ps + 0.5)));
}

ThroughPath GeneratorThroughPath(const TouchstoneData& data) {
  return data.ports == 4 ? ThroughPath::kDifferential : ThroughPath::kSingleEnded;
}

double ChannelParams::LineLossDb(double f_hz) const {
  const double nepers =
      (PropagationExponent(*this, board_length_in, f_hz) + PropagationExponent(*this, dimm_length_in, f_hz)).real();
  return nepers / kNepersPerDb;
}

std::size_t GeneratorConfig::MinSamplesPerUnit() const {
  return static_cast<std::size_t>(std::ceil(2.0 * ui_ps / dt_ps)) + 1;
}

bool GeneratorConfig::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error != nullptr) *error = why;
    return false;
  };
  const auto presets = GeneratorPresets();
  if (std::find(presets.begin(), presets.end(), preset) == presets.end())
    return fail("--preset: unknown preset '" + preset + "' (known: ddr5-6400)");
  if (!channel_files.empty()) {
    const int channels = static_cast<int>(channel_files.size());
    if (units_per_channel < 1 || channels * units_per_channel > 64)
      return fail("--units-per-channel: must be between 1 and " + std::to_string(std::max(1, 64 / channels)) + " for " +
                  std::to_string(channels) + " channel files (at most 64 units in all), got " +
                  std::to_string(units_per_channel));
    if (units != channels * units_per_channel)
      return fail("--units: " + std::to_string(units) + " units do not match " + std::to_string(channels) +
                  " channel files x " + std::to_string(units_per_channel) + " units per channel");
    if (shifted_units != 0)
      return fail("--shifted-units: the shifted corner is of the synthetic line, not with --channel");
  } else if (units_per_channel != 1) {
    return fail("--units-per-channel: needs --channel");
  } else if (through) {
    return fail("--through: needs --channel");
  }
  if (units < 1 || units > 64) return fail("--units: must be between 1 and 64, got " + std::to_string(units));
  if (shifted_units < 0 || total_units() > 64)
    return fail("--shifted-units: must be between 0 and " + std::to_string(64 - units) +
                " (at most 64 units in all), got " + std::to_string(shifted_units));
  if (!(dt_ps > 0.0) || !std::isfinite(dt_ps)) return fail("dt_ps must be positive");
  if (!(ui_ps > 0.0) || !std::isfinite(ui_ps)) return fail("ui_ps must be positive");
  const std::size_t min_samples = MinSamplesPerUnit();
  if (samples_per_unit < min_samples || samples_per_unit > kMaxWaveformSamples)
    return fail("--samples-per-unit: must be between " + std::to_string(min_samples) + " (two UIs) and " +
                std::to_string(kMaxWaveformSamples) + ", got " + std::to_string(samples_per_unit));
  if (!mask_margin_probe) return fail("no mask-margin probe for the drive-strength training");
  return true;
}

const std::filesystem::path* GeneratorConfig::ChannelOfUnit(int unit) const {
  if (channel_files.empty() || unit < 1 || unit > total_units()) return nullptr;
  return &channel_files[static_cast<std::size_t>((unit - 1) / units_per_channel)];
}

std::vector<std::string> GeneratorPresets() { return {"ddr5-6400"}; }

const char* CornerName(ProcessCorner corner) { return corner == ProcessCorner::kShifted ? "shifted" : "nominal"; }

std::span<const ChannelParamDistribution> ChannelParamDistributions() { return kDistributions; }

ProcessCorner CornerOfUnit(int unit, int nominal_units) {
  return unit > nominal_units ? ProcessCorner::kShifted : ProcessCorner::kNominal;
}

ChannelParams DrawChannelParams(std::uint64_t seed, int unit, ProcessCorner corner) {
  Rng rng(StreamSeed(seed, static_cast<std::uint64_t>(unit), "channel"));
  ChannelParams params;
  for (const ChannelParamDistribution& d : kDistributions) {
    const bool shifted = corner == ProcessCorner::kShifted;
    params.*d.field = rng.Uniform(shifted ? d.shifted_lo : d.nominal_lo, shifted ? d.shifted_hi : d.nominal_hi);
  }
  return params;
}

UnitRecord GenerateUnit(const GeneratorConfig& config, int unit) {
  std::string error;
  if (!config.IsValid(&error)) throw InputError("", error);
  if (unit < 1 || unit > config.total_units())
    throw InputError("", "unit " + std::to_string(unit) + " is outside 1.." + std::to_string(config.total_units()));

  UnitRecord record;
  record.unit = unit;
  record.corner = CornerOfUnit(unit, config.units);
  record.params = DrawChannelParams(config.seed, unit, record.corner);
  const ChannelParams& p = record.params;
  const auto u = static_cast<std::uint64_t>(unit);

  const std::size_t simulated = kWarmupSamples + config.samples_per_unit;
  RealFft fft(FftSizeFor(simulated));
  GridTransfer transfer;
  const std::filesystem::path* channel_file = config.ChannelOfUnit(unit);
  if (channel_file != nullptr) {
    transfer = TouchstoneTransfer(*channel_file, config.through, fft, config.dt_ps, record.channel);
    record.channel_source = channel_file->filename().string();
  } else {
    transfer = SyntheticTransfer(p, fft, config.dt_ps);
    record.channel_source = "synthetic";
  }
  // A Touchstone through carries no aggressors: its crosstalk would need the coupled lines' terms.
  const bool with_crosstalk = channel_file == nullptr;

  // Pull-down drive (1 - b): POD terminations pull up to VDDQ, a 0 bit pulls the line down.
  auto pulldown_spectrum = [&](std::string_view stream, double skew_ps) {
    Rng rng(StreamSeed(config.seed, u, stream));
    const std::vector<double> nrz =
        NrzWaveform(rng, fft.size(), config.dt_ps, config.ui_ps, p.clock_phase_ui, skew_ps, p.edge_ps, p.rj_ps);
    std::transform(nrz.begin(), nrz.end(), fft.real().begin(), [](double b) { return 1.0 - b; });
    fft.Forward();
    return std::vector<Complex>(fft.spectrum().begin(), fft.spectrum().end());
  };
  const std::vector<Complex> victim = pulldown_spectrum("victim-bits", 0.0);

  // Receiver: H_rx (victim - sum_a j 2 pi f tau_a e^{-j 2 pi f skew_a} aggressor_a): far-end
  // crosstalk is the time derivative of each aggressor's far-end signal (§1.3).
  std::vector<Complex> received = victim;
  if (with_crosstalk) {
    const double df_hz = 1.0 / (static_cast<double>(fft.size()) * config.dt_ps * 1e-12);
    const struct {
      const char* stream;
      double fext_ps, skew_ps;
    } aggressors[] = {{"aggressor-a-bits", p.fext_a_ps, p.skew_a_ps}, {"aggressor-b-bits", p.fext_b_ps, p.skew_b_ps}};
    for (const auto& aggressor : aggressors) {
      const std::vector<Complex> spectrum = pulldown_spectrum(aggressor.stream, aggressor.skew_ps);
      for (std::size_t k = 0; k < fft.bins(); ++k) {
        const double w = 2.0 * kPi * static_cast<double>(k) * df_hz;
        received[k] -= Complex(0.0, w * aggressor.fext_ps * 1e-12) * spectrum[k];
      }
    }
  }

  auto to_time = [&](const std::vector<Complex>& spectrum, const std::vector<Complex>& transfer_fn) {
    for (std::size_t k = 0; k < fft.bins(); ++k) fft.spectrum()[k] = spectrum[k] * transfer_fn[k];
    fft.Inverse();
    return std::vector<double>(fft.real().begin() + kWarmupSamples, fft.real().begin() + simulated);
  };
  const std::vector<double> rx = to_time(received, transfer.receiver);
  const std::vector<double> pin = to_time(victim, transfer.driver_pin);

  // Receiver noise: VDDQ ripple (a supply tone) and random Gaussian noise (§1.4).
  Rng noise(StreamSeed(config.seed, u, "noise"));
  std::vector<double> impairments(config.samples_per_unit);
  const double tone_w = 2.0 * kPi * p.supply_tone_mhz * 1e6;
  for (std::size_t n = 0; n < config.samples_per_unit; ++n) {
    const double t_s = static_cast<double>(n) * config.dt_ps * 1e-12;
    impairments[n] =
        p.supply_tone_mv * 1e-3 * std::sin(tone_w * t_s + p.supply_tone_phase) + p.noise_mv * 1e-3 * noise.Normal();
  }

  record.tx_swing_v = TrainTxSwing(p, rx, impairments, config.mask_margin_probe);
  record.d_o.resize(config.samples_per_unit);
  ReceivedRecord(p.vddq_v, record.tx_swing_v, rx, impairments, 0, record.d_o);
  record.d_i.resize(config.samples_per_unit);
  for (std::size_t n = 0; n < config.samples_per_unit; ++n)
    record.d_i[n] = static_cast<float>(p.vddq_v - record.tx_swing_v * pin[n]);
  return record;
}

}  // namespace eqbench
