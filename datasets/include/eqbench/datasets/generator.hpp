// The synthetic DDR5-6400 write channel: seeded process-corner draws, a physical channel model,
// and the records d_i (CPU-side driver pin) and d_o (DRAM-side receiver ball) of one unit.
// Every formula is in docs/physics.md §1; the parameter distributions are in docs/datasets.md.
#pragma once

#include <complex>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "eqbench/datasets/signal.hpp"
#include "eqbench/datasets/touchstone.hpp"

namespace eqbench {

// One unit's channel, transmitter and noise: what a process-corner draw decides.
struct ChannelParams {
  // Terminations (POD: both ODTs pull up to VDDQ).
  double vddq_v = 1.1;
  double driver_ohm = 34.0;         // CPU driver output impedance
  double odt_ohm = 48.0;            // target DRAM on-die termination
  double nontarget_odt_ohm = 80.0;  // the other rank's termination, at the end of the stub
  double rx_cap_pf = 0.8;           // DRAM input capacitance (both ranks)
  // Lines: motherboard trace, DIMM trace, and the stub to the other rank.
  double board_length_in = 5.0;
  double board_z0_ohm = 40.0;
  double dimm_length_in = 1.0;
  double dimm_z0_ohm = 45.0;
  double stub_length_in = 0.4;
  double eps_eff = 4.0;          // effective dielectric constant (sets the delay)
  double tan_delta = 0.02;       // dielectric loss tangent
  double skin_db_per_in = 0.07;  // conductor loss in dB/inch at 1 GHz, scales as sqrt(f)
  // Transmitter.
  double edge_ps = 35.0;        // full raised-cosine edge duration
  double rj_ps = 1.5;           // random jitter (rms) per edge
  double clock_phase_ui = 0.0;  // bit-clock phase at the first sample, in UI (0..1)
  // Far-end crosstalk from two aggressors: coupling time constants and skews.
  double fext_a_ps = 1.5;
  double fext_b_ps = 1.5;
  double skew_a_ps = 0.0;
  double skew_b_ps = 0.0;
  // Noise at the receiver.
  double noise_mv = 5.0;         // random Gaussian (rms)
  double supply_tone_mv = 20.0;  // VDDQ ripple amplitude
  double supply_tone_mhz = 4.0;
  double supply_tone_phase = 0.0;  // radians
  // Drive-strength training: the controller sets the driver's swing so that the median mask
  // margin of the received signal meets this target (docs/physics.md §1.5).
  double trained_mask_margin_mv = 40.0;

  // Insertion loss of the motherboard+DIMM lines alone (matched), dB at f_hz; the preset's
  // lengths give about 1-4 dB at 3.2 GHz.
  double LineLossDb(double f_hz) const;
};

// The population a unit is drawn from: every unit of the default preset comes from the nominal
// one; `--shifted-units K` appends K units from the shifted corner (a robustness test).
enum class ProcessCorner { kNominal, kShifted };
const char* CornerName(ProcessCorner corner);  // "nominal" or "shifted"

// How each ChannelParams field is drawn: uniform in [lo, hi] of its corner (lo = hi: fixed).
// This table is the whole process-corner model; docs/datasets.md restates it.
struct ChannelParamDistribution {
  const char* name;  // the manifest key
  double ChannelParams::*field;
  double nominal_lo, nominal_hi;
  double shifted_lo, shifted_hi;
  const char* doc;  // unit and meaning
};
std::span<const ChannelParamDistribution> ChannelParamDistributions();

// The mask margin in mV of a received window (how far the eye mask's half height could grow
// before the mask fails; the mask passes at >= 40 mV), for the drive-strength training. The
// datasets library knows no eye diagram: the caller supplies it (eqbench::eye::MakeMaskMarginProbe).
using MaskMarginProbe = std::function<double(std::span<const float> window_v)>;

struct GeneratorConfig {
  std::string preset = "ddr5-6400";
  int units = 8;                          // units drawn from the nominal population: 1..units
  int shifted_units = 0;                  // then units+1..units+shifted_units from the shifted corner
  std::size_t samples_per_unit = 310000;  // 300,000 windows of 10,000 samples at stride 1
  std::uint64_t seed = 1;
  // Touchstone .s2p/.s4p files replacing the synthetic line, `units_per_channel` units on each in
  // file order (units 1..N on the first, N+1..2N on the second, ...): `units` is then
  // channel_files.size() * units_per_channel, and there are no shifted units.
  std::vector<std::filesystem::path> channel_files;
  int units_per_channel = 1;
  std::optional<ThroughPath> through;  // the through of every channel file; nullopt: auto (ChooseThroughPath)
  double dt_ps = kDefaultDtPs;
  double ui_ps = kDdr5UiPs;
  MaskMarginProbe mask_margin_probe;  // required

  // The range of samples_per_unit: two UIs, up to kMaxWaveformSamples.
  std::size_t MinSamplesPerUnit() const;

  // True when usable; otherwise false with a one-line reason naming the field (its flag) and,
  // for a number, its range.
  bool IsValid(std::string* error) const;
  int total_units() const { return units + shifted_units; }
  // The channel file unit `unit` (1-based) is built on; nullptr for the synthetic line.
  const std::filesystem::path* ChannelOfUnit(int unit) const;
};

// The version of the generator's model: what a preset and seed give. Raised whenever the same
// (preset, seed, units, samples) would give other records. 2: every unit of a preset is drawn
// from the nominal population (the shifted corner only by --shifted-units).
inline constexpr int kGeneratorVersion = 2;

// The presets `--preset` accepts.
std::vector<std::string> GeneratorPresets();

// The corner of unit `unit` (1-based) when the first `nominal_units` units are nominal and the
// rest shifted. A unit's record depends only on (seed, unit, corner): appending shifted units
// leaves units 1..nominal_units bit-identical.
ProcessCorner CornerOfUnit(int unit, int nominal_units);

// Draws unit `unit`'s parameters (1-based) from its corner's distributions; depends only on
// (seed, unit).
ChannelParams DrawChannelParams(std::uint64_t seed, int unit, ProcessCorner corner);

// The synthetic channel's transfer functions at f: receiver voltage and driver-pin voltage over
// the driver's Thevenin source voltage (docs/physics.md §1.2).
struct ChannelTransfer {
  std::complex<double> receiver;
  std::complex<double> driver_pin;
};
ChannelTransfer EvaluateChannel(const ChannelParams& params, double f_hz);

// The insertion loss data info reports: at 3.2 GHz, the Nyquist frequency of 6400 Mbps.
inline constexpr double kLossReportHz = 3.2e9;

// What a unit built on a Touchstone file records about it (empty for the synthetic line).
struct ChannelFileInfo {
  std::string sha256;             // of the Touchstone file, as `sha256sum` prints it
  std::string through;            // the through path used: "single-ended" or "differential"
  std::optional<double> loss_db;  // that through's insertion loss at kLossReportHz, dB

  bool operator==(const ChannelFileInfo&) const = default;
};

struct UnitRecord {
  int unit = 0;
  ProcessCorner corner = ProcessCorner::kNominal;
  ChannelParams params;
  std::string channel_source;  // "synthetic" or the Touchstone file name
  ChannelFileInfo channel;     // a Touchstone unit's file checksum, through and loss
  double tx_swing_v = 0.0;     // the trained driver swing (source volts)
  std::vector<float> d_i;      // CPU-side driver pin voltage, volts
  std::vector<float> d_o;      // DRAM-side receiver voltage, volts
};

// The transmitter's raised-cosine edge from 0 to 1 centred on t = 0, lasting edge_ps (§1.1).
double RaisedCosineEdge(double t_ps, double edge_ps);

// A unit generated on a Touchstone file: its through (Sdd21 for 4 ports, S21 for 2) replaces the
// synthetic line behind a matched 50-ohm source and load, so V_rx = H V_s / 2 and V_pin = V_s / 2.
ThroughPath GeneratorThroughPath(const TouchstoneData& data);
inline constexpr double kTouchstoneSourceGain = 0.5;

// Generates one unit (1-based). Deterministic: the same config and unit give the same bytes.
// Throws InputError for an invalid config or an unreadable/bad channel file.
UnitRecord GenerateUnit(const GeneratorConfig& config, int unit);

}  // namespace eqbench
