#include "eqbench/datasets/touchstone.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <optional>
#include <utility>

#include <fmt/format.h>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/waveform_io.hpp"
#include "real_fft.hpp"

namespace eqbench {

using Complex = std::complex<double>;

namespace {

// ---------------------------------------------------------------------------------------------
// Parsing

bool EqualsIgnoringCase(std::string_view a, std::string_view b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(),
                    [](unsigned char x, unsigned char y) { return std::tolower(x) == std::tolower(y); });
}

// The value of the first entry of `table` whose key equals `word` ignoring case.
template <typename T, std::size_t N>
std::optional<T> LookUp(const std::pair<std::string_view, T> (&table)[N], std::string_view word) {
  for (const auto& [key, value] : table) {
    if (EqualsIgnoringCase(key, word)) return value;
  }
  return std::nullopt;
}

std::vector<std::string_view> SplitWhitespace(std::string_view text) {
  std::vector<std::string_view> tokens;
  std::size_t start = text.find_first_not_of(" \t");
  while (start != std::string_view::npos) {
    const std::size_t end = text.find_first_of(" \t", start);
    tokens.push_back(text.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    start = end == std::string_view::npos ? end : text.find_first_not_of(" \t", end);
  }
  return tokens;
}

enum class NumberFormat { kRealImaginary, kMagnitudeAngle, kDecibelAngle };

// What the option line says; the defaults are those of the Touchstone v1 specification.
struct OptionLine {
  double hz_per_unit = 1e9;
  NumberFormat format = NumberFormat::kMagnitudeAngle;
  double reference_ohm = 50.0;
};

// Parses the fields after '#': a frequency unit, the parameter type, the number format and
// "R <ohms>", each at most once, in any order and case.
OptionLine ParseOptionLine(const std::vector<std::string_view>& fields, const std::string& name, std::size_t line) {
  static const std::pair<std::string_view, double> kFrequencyUnits[] = {
      {"Hz", 1.0}, {"kHz", 1e3}, {"MHz", 1e6}, {"GHz", 1e9}};
  static const std::pair<std::string_view, NumberFormat> kFormats[] = {
      {"RI", NumberFormat::kRealImaginary}, {"MA", NumberFormat::kMagnitudeAngle}, {"DB", NumberFormat::kDecibelAngle}};
  static const std::pair<std::string_view, bool> kParameterTypes[] = {// value: supported
                                                                      {"S", true},
                                                                      {"Y", false},
                                                                      {"Z", false},
                                                                      {"H", false},
                                                                      {"G", false}};

  auto fail = [&](const std::string& problem) { return InputError::AtLine(name, line, problem); };
  bool have_unit = false, have_type = false, have_format = false, have_reference = false;
  auto first_time = [&](bool& seen, const std::string& what) {
    if (seen) throw fail(what + " given twice in the option line");
    seen = true;
  };

  OptionLine options;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string field(fields[i]);
    if (const auto hz_per_unit = LookUp(kFrequencyUnits, field)) {
      first_time(have_unit, "frequency unit");
      options.hz_per_unit = *hz_per_unit;
    } else if (const auto format = LookUp(kFormats, field)) {
      first_time(have_format, "number format");
      options.format = *format;
    } else if (const auto supported = LookUp(kParameterTypes, field)) {
      if (!*supported) throw fail("parameter type " + field + " is not supported (only S parameters)");
      first_time(have_type, "parameter type");
    } else if (EqualsIgnoringCase(field, "R")) {
      first_time(have_reference, "reference impedance R");
      const auto ohms = i + 1 < fields.size() ? ParseNumber(fields[i + 1]) : std::nullopt;
      if (!ohms || !std::isfinite(*ohms) || *ohms <= 0)
        throw fail("R must be followed by a positive impedance in ohms");
      options.reference_ohm = *ohms;
      ++i;
    } else {
      throw fail("unknown option '" + field + "' (expected Hz/kHz/MHz/GHz, S, RI/MA/DB or R <ohms>)");
    }
  }
  return options;
}

Complex ToComplex(double first, double second, NumberFormat format) {
  if (format == NumberFormat::kRealImaginary) return {first, second};
  const double magnitude = format == NumberFormat::kMagnitudeAngle ? first : std::pow(10.0, first / 20.0);
  const double angle = second * std::numbers::pi / 180.0;
  return {magnitude * std::cos(angle), magnitude * std::sin(angle)};
}

// Appends one complete record (frequency, then the pairs in file order) to `data`.
void AppendRecord(const std::vector<double>& record, const OptionLine& options, TouchstoneData& data,
                  std::size_t line) {
  auto fail = [&](const std::string& problem) { return InputError::AtLine(data.name, line, problem); };
  const double freq_hz = record[0] * options.hz_per_unit;
  if (!std::isfinite(freq_hz)) throw fail("frequency out of range");
  if (freq_hz < 0) throw fail("negative frequency");
  if (!data.freq_hz.empty() && freq_hz <= data.freq_hz.back()) {
    throw fail(fmt::format("frequency {} Hz does not increase (the previous record is at {} Hz)", freq_hz,
                           data.freq_hz.back()));
  }
  const int ports = data.ports;
  std::vector<Complex> matrix(static_cast<std::size_t>(ports * ports));
  for (int pair = 0; pair < ports * ports; ++pair) {
    // v1 writes 2-ports column by column (S11 S21 S12 S22), larger networks row by row.
    const int row = ports == 2 ? pair % 2 : pair / ports;
    const int column = ports == 2 ? pair / 2 : pair % ports;
    const Complex value = ToComplex(record[1 + 2 * pair], record[2 + 2 * pair], options.format);
    if (!std::isfinite(value.real()) || !std::isfinite(value.imag())) {
      throw fail(fmt::format("S{}{} is out of range", row + 1, column + 1));
    }
    matrix[static_cast<std::size_t>(row * ports + column)] = value;
  }
  data.freq_hz.push_back(freq_hz);
  data.s.push_back(std::move(matrix));
}

}  // namespace

TouchstoneData ParseTouchstone(std::string_view text, const std::string& name, int ports) {
  if (ports != 2 && ports != 4) throw InputError(name, "only 2-port and 4-port Touchstone files are supported");
  const std::size_t numbers_per_record = 1 + 2 * static_cast<std::size_t>(ports * ports);
  // A 2-port file may end with noise parameters: lines of five numbers whose frequencies restart.
  constexpr std::size_t kNoiseNumbersPerLine = 5;

  TouchstoneData data;
  data.ports = ports;
  data.name = name;
  OptionLine options;
  bool have_options = false, in_noise_data = false;
  std::vector<double> record;
  std::size_t record_line = 0;

  const auto lines = SplitLines(text);
  for (std::size_t index = 0; index < lines.size(); ++index) {
    const std::size_t line = index + 1;
    auto fail = [&](const std::string& problem) { return InputError::AtLine(name, line, problem); };
    std::vector<std::string_view> fields = SplitWhitespace(lines[index].substr(0, lines[index].find('!')));
    if (fields.empty()) continue;

    if (fields.front().starts_with('#')) {
      if (!data.freq_hz.empty() || !record.empty()) throw fail("option line after the data (it must come first)");
      if (have_options) continue;  // v1: only the first option line counts
      fields.front().remove_prefix(1);
      if (fields.front().empty()) fields.erase(fields.begin());
      options = ParseOptionLine(fields, name, line);
      have_options = true;
      continue;
    }
    if (fields.front().starts_with('[')) {
      throw fail("keyword " + std::string(fields.front()) +
                 " belongs to Touchstone 2.0 (only version 1 files are supported)");
    }

    std::vector<double> numbers;
    numbers.reserve(fields.size());
    for (const std::string_view field : fields) {
      const auto number = ParseNumber(field);
      if (!number) throw fail("'" + std::string(field) + "' is not a number");
      if (!std::isfinite(*number)) throw fail("'" + std::string(field) + "' is not a finite number");
      numbers.push_back(*number);
    }

    const bool noise_data_starts = ports == 2 && record.empty() && !data.freq_hz.empty() &&
                                   numbers.size() == kNoiseNumbersPerLine &&
                                   numbers[0] * options.hz_per_unit <= data.freq_hz.back();
    if (in_noise_data || noise_data_starts) {
      if (numbers.size() != kNoiseNumbersPerLine) throw fail("a noise parameter line holds 5 numbers");
      in_noise_data = true;
      continue;
    }

    for (std::size_t i = 0; i < numbers.size(); ++i) {
      if (record.empty()) {
        // Records start on a new line: numbers left over after a record mean a miscount.
        if (i != 0) {
          throw fail(fmt::format("numbers after the end of a record (a {}-port record holds {} numbers)", ports,
                                 numbers_per_record));
        }
        record_line = line;
      }
      record.push_back(numbers[i]);
      if (record.size() == numbers_per_record) {
        AppendRecord(record, options, data, record_line);
        record.clear();
      }
    }
  }
  if (!record.empty()) {
    throw InputError::AtLine(
        name, record_line, fmt::format("incomplete last record: {} of {} numbers", record.size(), numbers_per_record));
  }
  if (data.freq_hz.empty()) throw InputError(name, "no network data");
  data.reference_ohm = options.reference_ohm;
  return data;
}

TouchstoneData ReadTouchstone(const std::filesystem::path& path) {
  const std::string extension = path.extension().string();
  int ports = 0;
  if (EqualsIgnoringCase(extension, ".s2p")) {
    ports = 2;
  } else if (EqualsIgnoringCase(extension, ".s4p")) {
    ports = 4;
  } else {
    throw InputError(path.string(), "unknown Touchstone extension '" + extension + "' (expected .s2p or .s4p)");
  }
  return ParseTouchstone(ReadFileBytes(path), path.string(), ports);
}

// ---------------------------------------------------------------------------------------------
// Through responses

namespace {

void CheckShape(const TouchstoneData& data) {
  const std::size_t entries = static_cast<std::size_t>(data.ports * data.ports);
  const bool consistent = (data.ports == 2 || data.ports == 4) && !data.freq_hz.empty() &&
                          data.s.size() == data.freq_hz.size() &&
                          std::all_of(data.s.begin(), data.s.end(), [&](const auto& m) { return m.size() == entries; });
  if (!consistent) throw InputError(data.name, "network data are empty or not 2-port/4-port matrices");
}

}  // namespace

ThroughPairing DetectThroughPairing(const TouchstoneData& data) {
  CheckShape(data);
  if (data.ports != 4) throw InputError(data.name, "through pairing needs a 4-port network");
  const double s21 = std::abs(data.S(0, 2, 1));
  const double s31 = std::abs(data.S(0, 3, 1));
  constexpr double kDominance = 2.0;  // a through line at low frequency dwarfs any crosstalk
  if (s21 >= kDominance * s31) return ThroughPairing::kOneToTwo;
  if (s31 >= kDominance * s21) return ThroughPairing::kOneToThree;
  throw InputError(data.name, fmt::format("cannot tell the through lines: at {} Hz |S21| = {:.3g} and |S31| = {:.3g} "
                                          "are within a factor 2 of each other",
                                          data.freq_hz[0], s21, s31));
}

std::vector<Complex> ThroughResponse(const TouchstoneData& data, ThroughPath path) {
  CheckShape(data);
  if (data.ports == 2 && path == ThroughPath::kDifferential) {
    throw InputError(data.name, "a differential response (Sdd21) needs a 4-port file");
  }
  const bool one_to_two = data.ports == 2 || DetectThroughPairing(data) == ThroughPairing::kOneToTwo;
  // Port 1 drives `far`; its partner line runs from `near_partner` to `far_partner`.
  const int far = one_to_two ? 2 : 3;
  const int near_partner = one_to_two ? 3 : 2;
  const int far_partner = 4;

  std::vector<Complex> h(data.freq_hz.size());
  for (std::size_t k = 0; k < h.size(); ++k) {
    if (path == ThroughPath::kSingleEnded) {
      h[k] = data.S(k, far, 1);
    } else {
      // Drive +½ on port 1 and −½ on its partner; read the difference of the far ends.
      h[k] = 0.5 * (data.S(k, far, 1) - data.S(k, far, near_partner) - data.S(k, far_partner, 1) +
                    data.S(k, far_partner, near_partner));
    }
  }
  return h;
}

const char* ThroughPathName(ThroughPath path) {
  return path == ThroughPath::kSingleEnded ? "single-ended" : "differential";
}

std::optional<ThroughPath> ParseThroughChoice(const std::string& name, const std::string& where) {
  if (name == "auto") return std::nullopt;
  for (ThroughPath path : {ThroughPath::kSingleEnded, ThroughPath::kDifferential})
    if (name == ThroughPathName(path)) return path;
  throw InputError(where, fmt::format("'{}' is not a through path (auto, single-ended or differential)", name));
}

ThroughPath ChooseThroughPath(const TouchstoneData& data, std::optional<ThroughPath> requested) {
  if (!requested) return data.ports == 4 ? ThroughPath::kDifferential : ThroughPath::kSingleEnded;
  if (*requested == ThroughPath::kDifferential && data.ports != 4)
    throw InputError(data.name, "a differential through (Sdd21) needs a 4-port file: use single-ended or auto");
  return *requested;
}

std::optional<double> InsertionLossDb(const std::vector<double>& freq_hz, const std::vector<Complex>& h, double f_hz) {
  if (freq_hz.size() != h.size() || freq_hz.empty() || f_hz < freq_hz.front() || f_hz > freq_hz.back())
    return std::nullopt;
  const std::size_t upper =
      static_cast<std::size_t>(std::lower_bound(freq_hz.begin(), freq_hz.end(), f_hz) - freq_hz.begin());
  double magnitude = std::abs(h[upper]);
  if (freq_hz[upper] != f_hz) {
    const std::size_t lower = upper - 1;  // f_hz > freq_hz.front(), so upper >= 1
    const double t = (f_hz - freq_hz[lower]) / (freq_hz[upper] - freq_hz[lower]);
    magnitude = (1.0 - t) * std::abs(h[lower]) + t * std::abs(h[upper]);
  }
  if (!(magnitude > 0.0)) return std::nullopt;
  return -20.0 * std::log10(magnitude);
}

// ---------------------------------------------------------------------------------------------
// Impulse response

namespace {

constexpr double kBandEdgeTaperFraction = 0.1;  // of the band, rolled off by a raised cosine
constexpr double kMaxNoncausalEnergyFraction = 0.01;
constexpr std::size_t kMinFftSize = 4;
constexpr std::size_t kMaxFftSize = std::size_t{1} << 22;
constexpr std::size_t kBulkDelaySteps = 16;  // low-frequency steps that estimate the delay

Complex Turn(double radians) { return {std::cos(radians), std::sin(radians)}; }

// The channel's bulk delay: the mean group delay over the first file steps, −(phase turned)/(2π·span),
// each step's turn taken along the shorter arc. 0 if the data make no sense of it.
double BulkDelaySeconds(const std::vector<double>& freq_hz, const std::vector<Complex>& h) {
  const std::size_t steps = std::min(kBulkDelaySteps, freq_hz.size() - 1);
  double turned = 0.0;
  for (std::size_t i = 0; i < steps; ++i) turned += std::arg(h[i + 1] * std::conj(h[i]));
  const double delay_s = -turned / (2 * std::numbers::pi * (freq_hz[steps] - freq_hz[0]));
  return std::isfinite(delay_s) ? delay_s : 0.0;
}

// H(f) anywhere from DC to the last file frequency. The bulk delay τ is taken out first,
// G = H·e^{+j2πfτ}, so that G turns slowly and linear interpolation of its real and imaginary
// parts is accurate (and, being linear, leaves reflections clean). Below the first file point |G|
// is held and its phase ramps linearly from 0 at DC, so H(0) is real.
class SpectrumInterpolator {
 public:
  SpectrumInterpolator(const std::vector<double>& freq_hz, const std::vector<Complex>& h)
      : freq_hz_(freq_hz), delay_s_(BulkDelaySeconds(freq_hz, h)), delay_removed_(h.size()) {
    for (std::size_t i = 0; i < h.size(); ++i)
      delay_removed_[i] = h[i] * Turn(2 * std::numbers::pi * freq_hz[i] * delay_s_);
  }

  Complex operator()(double f) const {
    Complex g;
    if (f < freq_hz_.front()) {
      const Complex first = delay_removed_.front();
      g = std::abs(first) * Turn(std::arg(first) * f / freq_hz_.front());
    } else {
      const auto above = std::upper_bound(freq_hz_.begin(), freq_hz_.end(), f);
      const std::size_t i = static_cast<std::size_t>(above - freq_hz_.begin()) - 1;
      if (i + 1 == freq_hz_.size()) {
        g = delay_removed_[i];
      } else {
        const double t = (f - freq_hz_[i]) / (freq_hz_[i + 1] - freq_hz_[i]);
        g = delay_removed_[i] + t * (delay_removed_[i + 1] - delay_removed_[i]);
      }
    }
    return g * Turn(-2 * std::numbers::pi * f * delay_s_);
  }

 private:
  const std::vector<double>& freq_hz_;
  double delay_s_;
  std::vector<Complex> delay_removed_;
};

// 1 in the band, a raised cosine from 1 to 0 over its top kBandEdgeTaperFraction: a hard cut
// would ring (Gibbs), and the ringing before the main pulse is non-causal.
double BandEdgeWeight(double f, double band_edge_hz) {
  const double taper_start_hz = (1 - kBandEdgeTaperFraction) * band_edge_hz;
  if (f <= taper_start_hz) return 1.0;
  if (f >= band_edge_hz) return 0.0;
  return 0.5 * (1 + std::cos(std::numbers::pi * (f - taper_start_hz) / (band_edge_hz - taper_start_hz)));
}

void CheckImpulseRequest(const std::vector<double>& freq_hz, const std::vector<Complex>& h, double dt_ps,
                         std::size_t n_fft, std::size_t max_taps, const std::string& name) {
  auto fail = [&](const std::string& problem) { return InputError(name, problem); };
  if (freq_hz.size() != h.size()) throw fail("frequency and response counts differ");
  if (freq_hz.size() < 2) throw fail("an impulse response needs at least two frequencies");
  for (std::size_t i = 0; i < freq_hz.size(); ++i) {
    if (!std::isfinite(freq_hz[i]) || freq_hz[i] < 0) throw fail("frequencies must be finite and non-negative");
    if (i > 0 && !(freq_hz[i] > freq_hz[i - 1])) throw fail("frequencies must increase");
    if (!std::isfinite(h[i].real()) || !std::isfinite(h[i].imag())) {
      throw fail(fmt::format("the response is not finite at {} Hz", freq_hz[i]));
    }
  }
  if (!std::isfinite(dt_ps) || dt_ps <= 0) throw fail("dt must be positive");
  if (n_fft < 4 || n_fft % 2 != 0 || n_fft > kMaxFftSize) throw fail("n_fft must be even, from 4 to 2^22");
  if (max_taps == 0) throw fail("max_taps must be at least 1");
  const double nyquist_hz = 0.5 / (dt_ps * 1e-12);
  if (freq_hz.front() >= nyquist_hz) {
    throw fail(fmt::format("the data start at {} GHz, at or above the Nyquist frequency {} GHz of dt = {} ps",
                           freq_hz.front() / 1e9, nyquist_hz / 1e9, dt_ps));
  }
}

}  // namespace

ImpulseResponse ToImpulseResponse(const std::vector<double>& freq_hz, const std::vector<Complex>& h, double dt_ps,
                                  std::size_t n_fft, std::size_t max_taps, const std::string& name) {
  CheckImpulseRequest(freq_hz, h, dt_ps, n_fft, max_taps, name);
  const double dt_s = dt_ps * 1e-12;
  const double bin_hz = 1.0 / (static_cast<double>(n_fft) * dt_s);
  const double band_edge_hz = std::min(freq_hz.back(), 0.5 / dt_s);
  const SpectrumInterpolator interpolate(freq_hz, h);

  RealFft fft(n_fft);
  const auto spectrum = fft.spectrum();
  for (std::size_t k = 0; k < spectrum.size(); ++k) {
    const double f = static_cast<double>(k) * bin_hz;
    spectrum[k] = f < band_edge_hz ? interpolate(f) * BandEdgeWeight(f, band_edge_hz) : 0.0;
  }
  // The DC and Nyquist bins of a real signal's spectrum are real.
  spectrum.front() = spectrum.front().real();
  spectrum.back() = spectrum.back().real();
  fft.Inverse();  // divides by n_fft: taps[n] = dt·h(n·dt) since Δf = 1/(n_fft·dt)

  const auto record = fft.real();
  double total_energy = 0.0, late_energy = 0.0;
  for (std::size_t n = 0; n < n_fft; ++n) {
    const double energy = record[n] * record[n];
    total_energy += energy;
    if (n >= n_fft / 2) late_energy += energy;
  }
  if (!std::isfinite(total_energy)) throw InputError(name, "the response overflows when transformed");
  if (total_energy == 0.0) throw InputError(name, "the through response is zero at every frequency");

  ImpulseResponse impulse;
  impulse.dt_ps = dt_ps;
  impulse.noncausal_energy_fraction = late_energy / total_energy;
  if (impulse.noncausal_energy_fraction > kMaxNoncausalEnergyFraction) {
    throw InputError(
        name, fmt::format("impulse response is not causal: {:.2f}% of its energy lies in the last half of "
                          "the {}-sample record, i.e. before time 0 (the limit is 1%); the phase data may "
                          "be non-causal, or the response outlasts n_fft·dt/2 = {} ns",
                          100 * impulse.noncausal_energy_fraction, n_fft, static_cast<double>(n_fft) * dt_ps / 2000));
  }
  impulse.taps.assign(record.begin(), record.begin() + static_cast<std::ptrdiff_t>(std::min(max_taps, n_fft / 2)));
  for (const double tap : impulse.taps) impulse.dc_gain += tap;
  return impulse;
}

std::size_t ImpulseFftSize(const std::vector<double>& freq_hz, double dt_ps) {
  if (freq_hz.size() < 2) return kMinFftSize;
  const double mean_step_hz = (freq_hz.back() - freq_hz.front()) / static_cast<double>(freq_hz.size() - 1);
  if (!(mean_step_hz > 0) || !(dt_ps > 0)) return kMinFftSize;
  const double file_period_samples = 1.0 / (mean_step_hz * dt_ps * 1e-12);
  if (!(file_period_samples < static_cast<double>(kMaxFftSize))) return kMaxFftSize;
  // A whole number of samples (up to rounding of the step) puts the bins on the file's grid.
  const double nearest = std::round(file_period_samples);
  const double samples =
      std::abs(file_period_samples - nearest) <= 1e-6 * nearest ? nearest : std::ceil(file_period_samples);
  const auto n_fft = static_cast<std::size_t>(samples);
  return std::max(kMinFftSize, n_fft + n_fft % 2);
}

}  // namespace eqbench
