// Touchstone v1 (.s2p, .s4p) import and conversion of a through path to an impulse response.
#pragma once

#include <complex>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace eqbench {

// Network parameters as read: S-parameters per frequency, in row-major port order
// s[k][(i-1)*ports + (j-1)] = S_ij at freq_hz[k].
struct TouchstoneData {
  int ports = 0;
  double reference_ohm = 50.0;
  std::vector<double> freq_hz;                       // strictly increasing
  std::vector<std::vector<std::complex<double>>> s;  // one ports*ports matrix per frequency
  std::string name;                                  // where the data came from, for messages

  std::complex<double> S(std::size_t k, int i, int j) const { return s[k][(i - 1) * ports + (j - 1)]; }
};

// Parses Touchstone v1 text. `ports` comes from the extension (.s2p → 2, .s4p → 4). Accepts
// the option line "# <Hz|kHz|MHz|GHz> S <RI|MA|DB> R <ohms>" (any order, case-insensitive,
// defaults GHz S MA R 50), '!' comments anywhere (including lines holding a lone '!'), CR, LF
// or CRLF line ends, and data wrapped over several lines. The 2-port data order is
// S11 S21 S12 S22 (v1 convention); for 4 ports rows are S11..S14, S21..S24, ... .
// Throws InputError("<name>:<line>: <problem>") for: a non-S parameter type, a bad unit or
// format, a non-number, an incomplete last record, non-increasing frequencies, no data.
TouchstoneData ParseTouchstone(std::string_view text, const std::string& name, int ports);

// Reads a .s2p/.s4p file (ports from the extension; InputError for another extension).
TouchstoneData ReadTouchstone(const std::filesystem::path& path);

// How the ports of a 4-port pair into two through lines.
enum class ThroughPairing {
  kOneToTwo,    // lines 1→2 and 3→4: the differential pair (1,3) drives (2,4)
  kOneToThree,  // lines 1→3 and 2→4: the differential pair (1,2) drives (3,4)
};

// Detects the pairing of a 4-port from |S21| versus |S31| at its lowest frequency. Throws
// InputError when the larger is not at least twice the smaller (no clear through line).
ThroughPairing DetectThroughPairing(const TouchstoneData& data);

// Which through response drives the channel.
enum class ThroughPath {
  kSingleEnded,   // S21 for 2 ports; for 4 ports the through from port 1 (S21 or S31, detected)
  kDifferential,  // Sdd21, 4 ports only; pairing detected (see docs/physics.md)
};

// "single-ended" or "differential": the name of a through path in flags and manifests.
const char* ThroughPathName(ThroughPath path);
// The through path named `name`, or nullopt for "auto"; InputError(where, ...) for anything else.
std::optional<ThroughPath> ParseThroughChoice(const std::string& name, const std::string& where);
// The through `requested` (nullopt: auto, the differential Sdd21 of a 4-port and the S21 of a
// 2-port), refused with InputError naming the file when the file cannot give it.
ThroughPath ChooseThroughPath(const TouchstoneData& data, std::optional<ThroughPath> requested);

// The insertion loss −20·log10|H(f)| in dB of a through response H given at `freq_hz`, at f_hz
// (|H| interpolated linearly between the two nearest frequencies); nullopt when f_hz lies outside
// the data's frequencies.
std::optional<double> InsertionLossDb(const std::vector<double>& freq_hz, const std::vector<std::complex<double>>& h,
                                      double f_hz);

// The through transfer function H(f) of `data` at its own frequencies. For 4 ports the through
// pairing is detected from |S21| versus |S31| at the lowest frequency: (1,3)→(2,4) when S21
// dominates (Sdd21 = ½(S21 − S23 − S41 + S43)), else (1,2)→(3,4) (Sdd21 = ½(S31 − S32 − S41 + S42)).
std::vector<std::complex<double>> ThroughResponse(const TouchstoneData& data, ThroughPath path);

// An impulse response sampled every dt_ps: taps[n] = dt·h(n·dt), with h(t) the channel's
// continuous impulse response (the response to a unit-area impulse), so that y = taps * x
// (discrete convolution) is the channel output for an input x sampled at dt_ps and the taps sum
// to the DC gain. taps[0] is time 0: the channel's delay is kept.
struct ImpulseResponse {
  std::vector<double> taps;
  double dt_ps = 0.0;
  double dc_gain = 0.0;                  // sum of taps (≈ |H(0)|)
  double noncausal_energy_fraction = 0;  // energy in the last half of the IFFT record (wrap-around)
};

// Converts H(f) to an impulse response: resample onto the FFT grid f_k = k/(n_fft·dt) by linear
// interpolation of the real and imaginary parts of H·e^{+j2πfτ}, τ the bulk delay (the mean group
// delay of the first 16 steps), so that a large delay is not mistaken for loss; extrapolate to DC
// when the data start above DC (magnitude held, phase extrapolated linearly through zero,
// imaginary part 0 at DC); taper the top 10% of the band with a raised cosine; zero above the last
// frequency (and above Nyquist); inverse real FFT (FFTW); keep the first min(max_taps, n_fft/2)
// samples.
// n_fft must be even, 4 ≤ n_fft ≤ 2^22; ImpulseFftSize gives a good one. Throws InputError(name,
// ...) for fewer than two frequencies, non-increasing or negative frequencies, non-finite H,
// data that start at or above Nyquist, dt_ps ≤ 0, or a bad n_fft/max_taps.
// Causality check: if more than 1% of the energy lies in the second half of the record, throws
// InputError(name, "impulse response is not causal ...").
ImpulseResponse ToImpulseResponse(const std::vector<double>& freq_hz, const std::vector<std::complex<double>>& h,
                                  double dt_ps, std::size_t n_fft, std::size_t max_taps, const std::string& name);

// The FFT size for ToImpulseResponse: the record n_fft·dt equals 1/Δf (Δf the mean frequency
// step), the longest response the data can describe, so for a uniform grid the FFT bins fall on
// the file's own frequencies and nothing is interpolated (a finer grid would window the tail
// of the response). Rounded up to an even size when 1/(Δf·dt) is not a whole number; at least 4,
// at most 2^22 (4 when there are fewer than two frequencies, which ToImpulseResponse refuses).
// A causal response that settles within half of 1/Δf then passes the causality check.
std::size_t ImpulseFftSize(const std::vector<double>& freq_hz, double dt_ps);

}  // namespace eqbench
