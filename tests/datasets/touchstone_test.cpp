#include "eqbench/datasets/touchstone.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>

#include "eqbench/datasets/input_error.hpp"
#include "input_error_of.hpp"

namespace eqbench {
namespace {

namespace fs = std::filesystem;
using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Writing Touchstone files with known content

// S_ij(f), ports numbered from 1.
using Network = std::function<Complex(double f_hz, int i, int j)>;

Complex Delay(double f_hz, double delay_s) { return std::polar(1.0, -2 * kPi * f_hz * delay_s); }

// A 2-port whose through is a delay line with a flat loss: S21 = gain·e^{−j2πfτ}. S12 is half of
// S21 and the reflections differ, so a mix-up of the v1 column order shows.
Network DelayLine(double gain, double delay_s) {
  return [=](double f, int i, int j) -> Complex {
    if (i == 2 && j == 1) return gain * Delay(f, delay_s);
    if (i == 1 && j == 2) return 0.5 * gain * Delay(f, delay_s);
    return i == 1 ? Complex(0.1, 0) : Complex(0, 0.2);
  };
}

std::vector<double> FrequencyGrid(double first_hz, double last_hz, double step_hz) {
  std::vector<double> freq_hz;
  for (std::size_t k = 0; first_hz + static_cast<double>(k) * step_hz <= last_hz * (1 + 1e-12); ++k) {
    freq_hz.push_back(first_hz + static_cast<double>(k) * step_hz);
  }
  return freq_hz;
}

struct Layout {
  std::string_view unit = "GHz";
  std::string_view format = "RI";  // RI, MA or DB
  std::string_view line_end = "\n";
  int pairs_per_line = 4;  // v1 writes 4; records may wrap anywhere
};

double HzPerUnit(std::string_view unit) { return unit == "Hz" ? 1.0 : unit == "kHz" ? 1e3 : unit == "MHz" ? 1e6 : 1e9; }

std::string FormatPair(Complex s, std::string_view format) {
  if (format == "RI") return fmt::format("{:.17g} {:.17g}", s.real(), s.imag());
  const double magnitude = format == "MA" ? std::abs(s) : 20 * std::log10(std::abs(s));
  return fmt::format("{:.17g} {:.17g}", magnitude, std::arg(s) * 180 / kPi);
}

// A Touchstone v1 text: a comment, the option line, then one record per frequency with its pairs
// in v1 order (2-port: S11 S21 S12 S22; 4-port: row by row), `pairs_per_line` pairs per line.
std::string TouchstoneText(int ports, const Network& network, const std::vector<double>& freq_hz,
                           const Layout& layout = {}) {
  const std::string_view end = layout.line_end;
  std::string text =
      fmt::format("! written by touchstone_test{}# {} S {} R 50{}", end, layout.unit, layout.format, end);
  for (const double f : freq_hz) {
    text += fmt::format("{:.17g}", f / HzPerUnit(layout.unit));
    for (int pair = 0; pair < ports * ports; ++pair) {
      const int i = ports == 2 ? pair % 2 + 1 : pair / ports + 1;
      const int j = ports == 2 ? pair / 2 + 1 : pair % ports + 1;
      if (pair > 0 && pair % layout.pairs_per_line == 0) text += fmt::format("{}   ", end);
      text += fmt::format(" {}", FormatPair(network(f, i, j), layout.format));
    }
    text += end;
  }
  return text;
}

void ExpectNetworkEquals(const TouchstoneData& data, const Network& network, const std::vector<double>& freq_hz,
                         double tolerance) {
  ASSERT_EQ(data.freq_hz.size(), freq_hz.size());
  for (std::size_t k = 0; k < freq_hz.size(); ++k) {
    EXPECT_NEAR(data.freq_hz[k], freq_hz[k], 1e-9 * freq_hz[k]) << k;
    for (int i = 1; i <= data.ports; ++i) {
      for (int j = 1; j <= data.ports; ++j) {
        EXPECT_LT(std::abs(data.S(k, i, j) - network(freq_hz[k], i, j)), tolerance)
            << "S" << i << j << " at " << freq_hz[k] << " Hz";
      }
    }
  }
}

// A symmetric pair of coupled lines built from its modes: differential through d(f), common
// through c(f). Driving both lines with ±½ excites only d, so Sdd21 = d exactly. Port 1 drives
// port 2 (kOneToTwo) or port 3 (kOneToThree); small reflections and near-end crosstalk for realism.
Network CoupledPair(ThroughPairing pairing) {
  return [=](double f, int i, int j) -> Complex {
    const Complex d = 0.8 * Delay(f, 1.0e-9), c = 0.5 * Delay(f, 1.1e-9);
    // Number the ports as in the (1,3)→(2,4) file: tx p, tx n, rx p, rx n.
    auto role = [&](int port) {
      static constexpr int kOneToTwo[] = {0, 0, 2, 1, 3};  // port → role
      static constexpr int kOneToThree[] = {0, 0, 1, 2, 3};
      return pairing == ThroughPairing::kOneToTwo ? kOneToTwo[port] : kOneToThree[port];
    };
    const int a = role(i), b = role(j);
    const bool tx_a = a < 2, tx_b = b < 2;
    if (a == b) return {0.05, 0.01};                   // reflection
    if (tx_a == tx_b) return {0.01, 0};                // near-end crosstalk
    const bool same_line = a % 2 == b % 2;             // p→p or n→n
    return same_line ? 0.5 * (d + c) : 0.5 * (c - d);  // through or far-end crosstalk
  };
}

// ---------------------------------------------------------------------------------------------
// Parsing

TEST(TouchstoneTest, ReadsEveryFormatAndFrequencyUnit) {
  const Network line = DelayLine(0.7, 0.35e-9);
  const std::vector<double> freq_hz = FrequencyGrid(0, 5e9, 250e6);
  for (const std::string_view format : {"RI", "MA", "DB"}) {
    for (const std::string_view unit : {"Hz", "kHz", "MHz", "GHz"}) {
      SCOPED_TRACE(fmt::format("{} {}", format, unit));
      const TouchstoneData data =
          ParseTouchstone(TouchstoneText(2, line, freq_hz, {.unit = unit, .format = format}), "t.s2p", 2);
      EXPECT_EQ(data.ports, 2);
      EXPECT_EQ(data.reference_ohm, 50.0);
      EXPECT_EQ(data.name, "t.s2p");
      ExpectNetworkEquals(data, line, freq_hz, 1e-12);
    }
  }
}

TEST(TouchstoneTest, LineEndsAndCommentsDoNotChangeTheData) {
  const Network line = DelayLine(0.9, 0.2e-9);
  const std::vector<double> freq_hz = FrequencyGrid(1e9, 3e9, 1e9);
  // Comments everywhere: a lone '!' between records (as in real files), after data, before '#'.
  std::string lf = "!\n!! header\n" + TouchstoneText(2, line, freq_hz);
  lf.insert(lf.find("\n2 ") + 1, "!\n");
  lf.insert(lf.find("\n3 "), "  ! the last record follows\n");
  const TouchstoneData reference = ParseTouchstone(lf, "t.s2p", 2);
  ExpectNetworkEquals(reference, line, freq_hz, 1e-12);

  for (const std::string_view line_end : {"\r\n", "\r"}) {
    SCOPED_TRACE(line_end == "\r" ? "CR" : "CRLF");
    std::string text = lf;
    for (std::size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at + line_end.size())) {
      text.replace(at, 1, line_end);
    }
    const TouchstoneData data = ParseTouchstone(text, "t.s2p", 2);
    EXPECT_EQ(data.freq_hz, reference.freq_hz);
    EXPECT_EQ(data.s, reference.s);
    // Line numbers count CR and CRLF ends alike: break the record on line 7 ("2 ...").
    std::string broken = text;
    broken.replace(broken.find(std::string(line_end) + "2 ") + line_end.size(), 1, "x");
    EXPECT_EQ(InputErrorOf([&] { ParseTouchstone(broken, "t.s2p", 2); }).substr(0, 8), "t.s2p:7:");
  }
}

TEST(TouchstoneTest, OptionLineFieldsComeInAnyOrderAndCase) {
  const Network line = DelayLine(0.5, 0.1e-9);
  const std::vector<double> freq_hz = {0.5e9, 1.5e9};
  std::string text = TouchstoneText(2, line, freq_hz, {.unit = "MHz", .format = "DB"});
  text.replace(text.find("# MHz S DB R 50"), 15, "#r 75  db mHz s");
  const TouchstoneData data = ParseTouchstone(text, "t.s2p", 2);
  EXPECT_EQ(data.reference_ohm, 75.0);
  ExpectNetworkEquals(data, line, freq_hz, 1e-12);

  // Without an option line the v1 defaults hold: GHz, MA, 50 ohm. Only the first one counts.
  const TouchstoneData defaults = ParseTouchstone("1 0.1 0 0.5 90 0.5 90 0.2 0\n", "t.s2p", 2);
  EXPECT_EQ(defaults.freq_hz, std::vector<double>{1e9});
  EXPECT_EQ(defaults.reference_ohm, 50.0);
  EXPECT_LT(std::abs(defaults.S(0, 2, 1) - Complex(0, 0.5)), 1e-15);
  const TouchstoneData first_counts = ParseTouchstone("#Hz RI\n# GHz MA R 20\n1 0.1 0 0 0.5 0 0.5 0.2 0\n", "t.s2p", 2);
  EXPECT_EQ(first_counts.freq_hz, std::vector<double>{1.0});
  EXPECT_EQ(first_counts.S(0, 2, 1), Complex(0, 0.5));
  EXPECT_EQ(first_counts.reference_ohm, 50.0);
}

TEST(TouchstoneTest, FourPortRecordsMayWrapAnywhereAndAreReadRowByRow) {
  // Every entry distinct: S_ij = (10i + j)/100 at an angle of (10i + j) degrees, plus the frequency.
  const Network distinct = [](double f, int i, int j) {
    return std::polar((10.0 * i + j) / 100, (10.0 * i + j + f / 1e9) * kPi / 180);
  };
  const std::vector<double> freq_hz = {1e9, 2e9, 3e9};
  for (const int pairs_per_line : {4, 16, 1, 3}) {
    SCOPED_TRACE(pairs_per_line);
    const std::string text = TouchstoneText(4, distinct, freq_hz, {.format = "MA", .pairs_per_line = pairs_per_line});
    ExpectNetworkEquals(ParseTouchstone(text, "t.s4p", 4), distinct, freq_hz, 1e-12);
  }
}

TEST(TouchstoneTest, TwoPortNoiseParametersAfterTheDataAreSkipped) {
  const std::string data = "# GHz S MA R 50\n1 0.1 0 0.9 -10 0.9 -10 0.1 0\n2 0.1 0 0.8 -20 0.8 -20 0.1 0\n";
  const TouchstoneData parsed = ParseTouchstone(data + "1 1.5 0.3 45 0.2\n2 1.7 0.3 50 0.2\n", "t.s2p", 2);
  EXPECT_EQ(parsed.freq_hz, (std::vector<double>{1e9, 2e9}));
  EXPECT_EQ(InputErrorOf([&] { ParseTouchstone(data + "1 1.5 0.3 45 0.2\n2 1.7 0.3 50\n", "t.s2p", 2); }),
            "t.s2p:5: a noise parameter line holds 5 numbers");
}

TEST(TouchstoneTest, RefusesBadFilesNamingTheLine) {
  const std::string record = " 0.1 0 0.9 -10 0.9 -10 0.1 0";  // the 8 numbers after a frequency
  struct Case {
    std::string text, message;
  };
  const Case cases[] = {
      {"# GHz Y MA R 50\n", "t.s2p:1: parameter type Y is not supported (only S parameters)"},
      {"# THz S MA\n", "t.s2p:1: unknown option 'THz' (expected Hz/kHz/MHz/GHz, S, RI/MA/DB or R <ohms>)"},
      {"# GHz S XY\n", "t.s2p:1: unknown option 'XY' (expected Hz/kHz/MHz/GHz, S, RI/MA/DB or R <ohms>)"},
      {"# GHz MA ghz\n", "t.s2p:1: frequency unit given twice in the option line"},
      {"# GHz S MA R\n", "t.s2p:1: R must be followed by a positive impedance in ohms"},
      {"# GHz S MA R -5\n", "t.s2p:1: R must be followed by a positive impedance in ohms"},
      {"# GHz\n1 0.1 0 0.9 x 0.9 -10 0.1 0\n", "t.s2p:2: 'x' is not a number"},
      {"# GHz\n1 0.1 0 nan -10 0.9 -10 0.1 0\n", "t.s2p:2: 'nan' is not a finite number"},
      {"# GHz\n1 0.1 0 0.9 -10 0.9 -10 0.1\n", "t.s2p:2: incomplete last record: 8 of 9 numbers"},
      {"# GHz\n1 0.1 0 0.9 -10\n   0.9 -10 0.1 0\n2 0.1 0\n", "t.s2p:4: incomplete last record: 3 of 9 numbers"},
      {"# GHz\n1" + record + " 7\n", "t.s2p:2: numbers after the end of a record (a 2-port record holds 9 numbers)"},
      {"# GHz\n2" + record + "\n1" + record + "\n",
       "t.s2p:3: frequency 1000000000 Hz does not increase (the previous record is at 2000000000 Hz)"},
      {"# GHz\n1" + record + "\n1" + record + "\n", "t.s2p:3: frequency 1000000000 Hz does not increase"},
      {"# GHz\n-1" + record + "\n", "t.s2p:2: negative frequency"},
      {"# GHz\n1e308" + record + "\n", "t.s2p:2: frequency out of range"},
      {"# GHz DB\n1 -20 0 99999 0 -1 0 -20 0\n", "t.s2p:2: S21 is out of range"},
      {"1" + record + "\n# GHz\n", "t.s2p:2: option line after the data (it must come first)"},
      {"[Version] 2.0\n", "t.s2p:1: keyword [Version] belongs to Touchstone 2.0 (only version 1 files are supported)"},
      {"# GHz S MA R 50\n! no data\n", "t.s2p: no network data"},
      {"", "t.s2p: no network data"},
      {"# GHz\r!\r1 0.1 0 0.9 -10 0.9 ? 0.1 0\r", "t.s2p:3: '?' is not a number"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string message = InputErrorOf([&] { ParseTouchstone(c.text, "t.s2p", 2); });
    EXPECT_EQ(message.substr(0, c.message.size()), c.message) << message;
  }
  EXPECT_EQ(InputErrorOf([] { ParseTouchstone("", "t.s3p", 3); }),
            "t.s3p: only 2-port and 4-port Touchstone files are supported");
}

TEST(TouchstoneTest, ReadTouchstoneTakesThePortsFromTheExtension) {
  const fs::path folder = fs::path(testing::TempDir()) / "eqbench_touchstone_read";
  fs::remove_all(folder);
  fs::create_directories(folder);
  const std::vector<double> freq_hz = {1e9, 2e9};
  std::ofstream(folder / "line.S2P") << TouchstoneText(2, DelayLine(0.9, 1e-10), freq_hz);
  std::ofstream(folder / "pair.s4p") << TouchstoneText(4, CoupledPair(ThroughPairing::kOneToTwo), freq_hz);
  std::ofstream(folder / "three.s3p") << "";

  EXPECT_EQ(ReadTouchstone(folder / "line.S2P").ports, 2);
  const TouchstoneData pair = ReadTouchstone(folder / "pair.s4p");
  EXPECT_EQ(pair.ports, 4);
  EXPECT_EQ(pair.name, (folder / "pair.s4p").string());
  EXPECT_EQ(InputErrorOf([&] { ReadTouchstone(folder / "three.s3p"); }),
            (folder / "three.s3p").string() + ": unknown Touchstone extension '.s3p' (expected .s2p or .s4p)");
  EXPECT_EQ(InputErrorOf([&] { ReadTouchstone(folder / "none.s2p"); }),
            (folder / "none.s2p").string() + ": cannot open: No such file or directory");
}

// ---------------------------------------------------------------------------------------------
// Through responses

TEST(TouchstoneTest, Sdd21OfACoupledPairIsItsDifferentialModeInBothPortNumberings) {
  const std::vector<double> freq_hz = FrequencyGrid(0, 10e9, 0.5e9);
  for (const ThroughPairing pairing : {ThroughPairing::kOneToTwo, ThroughPairing::kOneToThree}) {
    SCOPED_TRACE(pairing == ThroughPairing::kOneToTwo ? "1->2" : "1->3");
    const TouchstoneData data = ParseTouchstone(TouchstoneText(4, CoupledPair(pairing), freq_hz), "t.s4p", 4);
    EXPECT_EQ(DetectThroughPairing(data), pairing);
    const auto differential = ThroughResponse(data, ThroughPath::kDifferential);
    const auto single_ended = ThroughResponse(data, ThroughPath::kSingleEnded);
    ASSERT_EQ(differential.size(), freq_hz.size());
    for (std::size_t k = 0; k < freq_hz.size(); ++k) {
      const Complex d = 0.8 * Delay(freq_hz[k], 1.0e-9), c = 0.5 * Delay(freq_hz[k], 1.1e-9);
      EXPECT_LT(std::abs(differential[k] - d), 1e-12) << freq_hz[k];
      EXPECT_LT(std::abs(single_ended[k] - 0.5 * (d + c)), 1e-12) << freq_hz[k];
    }
  }
}

TEST(TouchstoneTest, TwoPortS21AndRefusedThroughs) {
  const std::vector<double> freq_hz = {1e9, 2e9};
  const TouchstoneData line = ParseTouchstone(TouchstoneText(2, DelayLine(0.6, 1e-10), freq_hz), "t.s2p", 2);
  const auto s21 = ThroughResponse(line, ThroughPath::kSingleEnded);
  EXPECT_LT(std::abs(s21[1] - 0.6 * Delay(2e9, 1e-10)), 1e-12);
  EXPECT_EQ(InputErrorOf([&] { ThroughResponse(line, ThroughPath::kDifferential); }),
            "t.s2p: a differential response (Sdd21) needs a 4-port file");

  // |S21| and |S31| alike: no telling which port is the through.
  const Network ambiguous = [](double, int i, int j) { return Complex(i == j ? 0.1 : 0.4, 0); };
  const TouchstoneData unclear = ParseTouchstone(TouchstoneText(4, ambiguous, freq_hz), "t.s4p", 4);
  EXPECT_NE(
      InputErrorOf([&] { ThroughResponse(unclear, ThroughPath::kDifferential); }).find("cannot tell the through lines"),
      std::string::npos);
}

TEST(TouchstoneTest, ThroughChoicesAndTheirNames) {
  const std::vector<double> freq_hz = {1e9, 2e9};
  const TouchstoneData line = ParseTouchstone(TouchstoneText(2, DelayLine(0.6, 1e-10), freq_hz), "t.s2p", 2);
  const TouchstoneData pair =
      ParseTouchstone(TouchstoneText(4, CoupledPair(ThroughPairing::kOneToTwo), freq_hz), "t.s4p", 4);
  EXPECT_EQ(ChooseThroughPath(line, std::nullopt), ThroughPath::kSingleEnded) << "auto on a 2-port: S21";
  EXPECT_EQ(ChooseThroughPath(pair, std::nullopt), ThroughPath::kDifferential) << "auto on a 4-port: Sdd21";
  EXPECT_EQ(ChooseThroughPath(pair, ThroughPath::kSingleEnded), ThroughPath::kSingleEnded);
  EXPECT_EQ(InputErrorOf([&] { ChooseThroughPath(line, ThroughPath::kDifferential); }),
            "t.s2p: a differential through (Sdd21) needs a 4-port file: use single-ended or auto");
  for (ThroughPath path : {ThroughPath::kSingleEnded, ThroughPath::kDifferential})
    EXPECT_EQ(ParseThroughChoice(ThroughPathName(path), "--through"), path);
  EXPECT_EQ(ParseThroughChoice("auto", "--through"), std::nullopt);
  EXPECT_EQ(InputErrorOf([] { ParseThroughChoice("Sdd21", "--through"); }),
            "--through: 'Sdd21' is not a through path (auto, single-ended or differential)");
}

TEST(TouchstoneTest, InsertionLossIsInterpolatedInsideTheData) {
  const std::vector<double> f = {1e9, 2e9, 4e9};
  const std::vector<Complex> h = {Complex(0.9, 0), Complex(0, 0.5), Complex(0.1, 0)};
  EXPECT_NEAR(*InsertionLossDb(f, h, 2e9), -20 * std::log10(0.5), 1e-12) << "at a data frequency";
  EXPECT_NEAR(*InsertionLossDb(f, h, 3.2e9), -20 * std::log10(0.5 + 0.6 * (0.1 - 0.5)), 1e-12) << "|H| interpolated";
  EXPECT_FALSE(InsertionLossDb(f, h, 5e9).has_value()) << "above the data";
  EXPECT_FALSE(InsertionLossDb(f, h, 0.5e9).has_value()) << "below the data";
  EXPECT_FALSE(InsertionLossDb(f, {0, 0, 0}, 2e9).has_value()) << "no transmission: no finite loss";
}

// ---------------------------------------------------------------------------------------------
// Impulse responses

constexpr double kDtPs = 10.0;

// The response of `taps` at f: sum_n taps[n]·e^{−j2πf·n·dt}.
Complex ResponseAt(const std::vector<double>& taps, double f_hz) {
  Complex sum = 0;
  for (std::size_t n = 0; n < taps.size(); ++n) sum += taps[n] * Delay(f_hz, static_cast<double>(n) * kDtPs * 1e-12);
  return sum;
}

std::vector<Complex> Sampled(const std::vector<double>& freq_hz, const std::function<Complex(double)>& h) {
  std::vector<Complex> values;
  for (const double f : freq_hz) values.push_back(h(f));
  return values;
}

TEST(TouchstoneImpulseTest, PureDelayGivesItsDelayGainAndSpectrumBack) {
  const double gain = 0.8, delay_s = 1.5e-9;                         // 150 samples
  const std::vector<double> freq_hz = FrequencyGrid(0, 60e9, 10e6);  // beyond Nyquist (50 GHz)
  const auto h = Sampled(freq_hz, [&](double f) { return gain * Delay(f, delay_s); });
  const std::size_t n_fft = 4096;
  const ImpulseResponse impulse = ToImpulseResponse(freq_hz, h, kDtPs, n_fft, 1 << 20, "delay");

  EXPECT_EQ(impulse.taps.size(), n_fft / 2) << "max_taps is capped at the causal half";
  EXPECT_EQ(impulse.dt_ps, kDtPs);
  EXPECT_EQ(std::max_element(impulse.taps.begin(), impulse.taps.end()) - impulse.taps.begin(), 150);
  EXPECT_NEAR(impulse.dc_gain, gain, 1e-6);
  EXPECT_LT(impulse.noncausal_energy_fraction, 1e-6);
  // Below the band-edge taper (45-50 GHz) the taps have exactly the channel's response.
  const double bin_hz = 1 / (n_fft * kDtPs * 1e-12);
  for (const int k : {0, 1, 131, 400, 1200, 1800}) {
    const double f = k * bin_hz;
    EXPECT_LT(std::abs(ResponseAt(impulse.taps, f) - gain * Delay(f, delay_s)), 1e-4) << f;
  }
  EXPECT_LT(std::abs(ResponseAt(impulse.taps, 0.5 / (kDtPs * 1e-12))), 1e-4) << "nothing at Nyquist";
}

TEST(TouchstoneImpulseTest, ConvolvingTheTapsGivesTheChannelOutput) {
  const double gain = 0.8, delay_ps = 1234.5;  // not a whole number of samples
  const std::vector<double> freq_hz = FrequencyGrid(0, 30e9, 10e6);
  const auto h = Sampled(freq_hz, [&](double f) { return gain * Delay(f, delay_ps * 1e-12); });
  const ImpulseResponse impulse =
      ToImpulseResponse(freq_hz, h, kDtPs, ImpulseFftSize(freq_hz, kDtPs), 1 << 20, "delay");

  // A rising edge (raised cosine over 200 ps at t = 500 ps): slow against the 27-30 GHz taper.
  auto edge = [](double t_ps) {
    return t_ps < 500 ? 0.0 : t_ps > 700 ? 1.0 : 0.5 - 0.5 * std::cos(kPi * (t_ps - 500) / 200);
  };
  const std::size_t samples = 400;
  for (std::size_t n = 0; n < samples; n += 7) {
    double output = 0;
    for (std::size_t m = 0; m <= n; ++m) output += impulse.taps[m] * edge(static_cast<double>(n - m) * kDtPs);
    const double t_ps = static_cast<double>(n) * kDtPs;
    EXPECT_NEAR(output, gain * edge(t_ps - delay_ps), 2e-3) << t_ps << " ps";
  }
}

TEST(TouchstoneImpulseTest, DataAboveDcAreExtrapolatedAndZeroAboveTheirLastFrequency) {
  // arg H(500 MHz) is 0.617 turns: the wrong branch would bend the phase below 500 MHz.
  const double gain = 0.7, delay_s = 1.234e-9;
  const std::vector<double> freq_hz = FrequencyGrid(500e6, 20e9, 10e6);
  const auto h = Sampled(freq_hz, [&](double f) { return gain * Delay(f, delay_s); });
  const std::size_t n_fft = 4096;
  const ImpulseResponse impulse = ToImpulseResponse(freq_hz, h, kDtPs, n_fft, n_fft / 2, "above-dc");

  EXPECT_NEAR(impulse.dc_gain, gain, 1e-4);
  EXPECT_LT(impulse.noncausal_energy_fraction, 1e-4);
  const double bin_hz = 1 / (n_fft * kDtPs * 1e-12);
  for (int k = 0; k * bin_hz < 18e9; k += 3) {  // below, across and above the first frequency
    const double f = k * bin_hz;
    EXPECT_LT(std::abs(ResponseAt(impulse.taps, f) - gain * Delay(f, delay_s)), 1e-3) << f;
  }
  for (double f = 20.1e9; f < 50e9; f += 2.5e9) EXPECT_LT(std::abs(ResponseAt(impulse.taps, f)), 1e-3) << f;
}

TEST(TouchstoneImpulseTest, BelowTheFirstFrequencyTheMagnitudeIsHeldAndHOfZeroIsReal) {
  // A pole at 1 GHz bends the phase at 500 MHz away from the bulk-delay line (by 0.09 rad): the
  // phase must still ramp to 0, ending on the real value |H(f0)| at DC. The true H(0) = 0.7 is
  // not in the data; holding |H| costs the 11% between.
  const double f0 = 500e6;
  auto lowpass = [](double f) { return 0.7 * Delay(f, 0.8e-9) / Complex(1, f / 1e9); };
  const std::vector<double> freq_hz = FrequencyGrid(f0, 20e9, 10e6);
  const std::size_t n_fft = 4096;
  const ImpulseResponse impulse =
      ToImpulseResponse(freq_hz, Sampled(freq_hz, lowpass), kDtPs, n_fft, n_fft / 2, "pole");

  EXPECT_NEAR(impulse.dc_gain, std::abs(lowpass(f0)), 1e-3);
  EXPECT_LT(impulse.noncausal_energy_fraction, 1e-4);
  // Above f0 the taps follow the data; just above it they miss up to 1%: the extrapolation's
  // error is not causal, and its part at negative times goes with the second half of the record.
  const double bin_hz = 1 / (n_fft * kDtPs * 1e-12);
  for (int k = 21; k * bin_hz < 18e9; k += 5) {
    const double f = k * bin_hz;
    EXPECT_LT(std::abs(ResponseAt(impulse.taps, f) / lowpass(f) - 1.0), 0.01) << f;
  }
}

TEST(TouchstoneImpulseTest, AntiCausalPhaseIsRefused) {
  const std::vector<double> freq_hz = FrequencyGrid(0, 40e9, 10e6);
  const auto advance = Sampled(freq_hz, [](double f) { return 0.9 * Delay(f, -2e-9); });
  const std::string message =
      InputErrorOf([&] { ToImpulseResponse(freq_hz, advance, kDtPs, 4096, 2048, "ahead.s2p"); });
  EXPECT_EQ(message.substr(0, 42), "ahead.s2p: impulse response is not causal:") << message;
}

TEST(TouchstoneImpulseTest, ResponseLongerThanHalfTheRecordIsRefused) {
  // A reflection arriving 30 ns after the main pulse: longer than half a 2048-sample record.
  const std::vector<double> freq_hz = FrequencyGrid(0, 20e9, 10e6);
  const auto echo = Sampled(freq_hz, [](double f) { return 0.5 * Delay(f, 1e-9) * (1.0 + 0.8 * Delay(f, 30e-9)); });
  EXPECT_NE(InputErrorOf([&] { ToImpulseResponse(freq_hz, echo, kDtPs, 2048, 1024, "echo"); }).find("not causal"),
            std::string::npos);

  const std::size_t n_fft = ImpulseFftSize(freq_hz, kDtPs);
  const ImpulseResponse impulse = ToImpulseResponse(freq_hz, echo, kDtPs, n_fft, n_fft / 2, "echo");
  EXPECT_NEAR(impulse.dc_gain, 0.5 * 1.8, 1e-4);
  EXPECT_NEAR(impulse.taps[3100] / impulse.taps[100], 0.8, 1e-3) << "the echo, 3000 samples after the pulse";
}

TEST(TouchstoneImpulseTest, FftSizePutsTheBinsOnTheFilesGrid) {
  EXPECT_EQ(ImpulseFftSize(FrequencyGrid(0, 60e9, 10e6), kDtPs), 10000u);  // 1/(10 MHz·10 ps)
  EXPECT_EQ(ImpulseFftSize(FrequencyGrid(50e6, 15e9, 10e6), kDtPs), 10000u);
  EXPECT_EQ(ImpulseFftSize(FrequencyGrid(0, 20e9, 100e6), kDtPs), 1000u);
  EXPECT_EQ(ImpulseFftSize(FrequencyGrid(0, 20e9, 3e6), kDtPs), 33334u);  // 33333.3, up to even
  EXPECT_EQ(ImpulseFftSize(FrequencyGrid(0, 2e9, 1e9), kDtPs), 100u);
  EXPECT_EQ(ImpulseFftSize({0.0, 1.0}, kDtPs), std::size_t{1} << 22);  // the maximum
  EXPECT_EQ(ImpulseFftSize({1e9}, kDtPs), 4u);
}

TEST(TouchstoneImpulseTest, RefusesUnusableRequests) {
  const std::vector<double> f = {0, 1e9, 2e9};
  const std::vector<Complex> h = {1, 0.9, 0.8};
  struct Case {
    std::vector<double> freq_hz;
    std::vector<Complex> h;
    double dt_ps;
    std::size_t n_fft, max_taps;
    std::string message;
  };
  const Case cases[] = {
      {f, {1, 0.9}, kDtPs, 1024, 512, "ch: frequency and response counts differ"},
      {{1e9}, {1}, kDtPs, 1024, 512, "ch: an impulse response needs at least two frequencies"},
      {{0, 2e9, 1e9}, h, kDtPs, 1024, 512, "ch: frequencies must increase"},
      {{-1e9, 1e9, 2e9}, h, kDtPs, 1024, 512, "ch: frequencies must be finite and non-negative"},
      {f, {1, Complex(NAN, 0), 0.8}, kDtPs, 1024, 512, "ch: the response is not finite at 1000000000 Hz"},
      {f, h, 0, 1024, 512, "ch: dt must be positive"},
      {f, h, kDtPs, 1023, 512, "ch: n_fft must be even, from 4 to 2^22"},
      {f, h, kDtPs, 2, 1, "ch: n_fft must be even, from 4 to 2^22"},
      {f, h, kDtPs, std::size_t{1} << 23, 512, "ch: n_fft must be even, from 4 to 2^22"},
      {f, h, kDtPs, 1024, 0, "ch: max_taps must be at least 1"},
      {{60e9, 70e9},
       {1, 1},
       kDtPs,
       1024,
       512,
       "ch: the data start at 60 GHz, at or above the Nyquist frequency 50 GHz of dt = 10 ps"},
      {f, {0, 0, 0}, kDtPs, 1024, 512, "ch: the through response is zero at every frequency"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.message);
    EXPECT_EQ(InputErrorOf([&] { ToImpulseResponse(c.freq_hz, c.h, c.dt_ps, c.n_fft, c.max_taps, "ch"); }), c.message);
  }
}

// ---------------------------------------------------------------------------------------------
// The real channels in ../shared/channels (read in place; skipped when absent)

TEST(TouchstoneRealChannelTest, Sdd21MatchesTheReadmeAndGivesCausalImpulses) {
  const fs::path channels = fs::path(EQBENCH_SHARED_DIR) / "channels";
  if (!fs::exists(channels)) GTEST_SKIP() << channels << " is absent";
  struct Channel {
    const char* file;
    std::size_t frequencies;
    double first_hz, last_hz;
    double loss_db_at_3g2;  // differential insertion loss near 3.2 GHz, from the README
  };
  const Channel kChannels[] = {
      {"DPO_4in_Meg7_THRU.s4p", 6001, 0.0, 60e9, 2.7},
      {"peters_01_0605_B12_thru.s4p", 1496, 50e6, 15e9, 9.8},
  };
  for (const Channel& channel : kChannels) {
    SCOPED_TRACE(channel.file);
    const TouchstoneData data = ReadTouchstone(channels / channel.file);
    ASSERT_EQ(data.freq_hz.size(), channel.frequencies);
    EXPECT_DOUBLE_EQ(data.freq_hz.front(), channel.first_hz);
    EXPECT_DOUBLE_EQ(data.freq_hz.back(), channel.last_hz);
    EXPECT_EQ(DetectThroughPairing(data), ThroughPairing::kOneToTwo) << "both headers/data: lines 1->2 and 3->4";

    const auto sdd21 = ThroughResponse(data, ThroughPath::kDifferential);
    const auto at_3g2 = std::find(data.freq_hz.begin(), data.freq_hz.end(), 3.2e9);
    ASSERT_NE(at_3g2, data.freq_hz.end());
    const Complex h_3g2 = sdd21[static_cast<std::size_t>(at_3g2 - data.freq_hz.begin())];
    EXPECT_NEAR(-20 * std::log10(std::abs(h_3g2)), channel.loss_db_at_3g2, 1.0);

    const std::size_t n_fft = ImpulseFftSize(data.freq_hz, kDtPs);
    const ImpulseResponse impulse = ToImpulseResponse(data.freq_hz, sdd21, kDtPs, n_fft, n_fft / 2, channel.file);
    EXPECT_LT(impulse.noncausal_energy_fraction, 0.01);
    EXPECT_NEAR(impulse.dc_gain, 1.0, 0.1);
    EXPECT_NEAR(impulse.dc_gain, std::abs(sdd21.front()), 0.01) << "DC gain ≈ |H(0)| (held from the first point)";
    const auto peak = std::max_element(impulse.taps.begin(), impulse.taps.end()) - impulse.taps.begin();
    EXPECT_GT(peak, 10) << "a real interconnect has a delay";
    // The taps reproduce the file's loss at 3.2 GHz (far below the band-edge taper).
    EXPECT_NEAR(20 * std::log10(std::abs(ResponseAt(impulse.taps, 3.2e9) / h_3g2)), 0.0, 0.1);
  }
}

}  // namespace
}  // namespace eqbench
