#include "eqbench/datasets/waveform_io.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>

#include "eqbench/datasets/input_error.hpp"
#include "input_error_of.hpp"

namespace eqbench {
namespace {

namespace fs = std::filesystem;

// An empty folder of this test's own.
fs::path ScratchFolder() {
  const auto* test = testing::UnitTest::GetInstance()->current_test_info();
  const fs::path folder =
      fs::path(testing::TempDir()) / fmt::format("eqbench_{}_{}", test->test_suite_name(), test->name());
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

void WriteText(const fs::path& path, std::string_view text) { std::ofstream(path, std::ios::binary) << text; }

Waveform ParseNpyBytes(const std::string& bytes) { return ParseNpy(std::as_bytes(std::span(bytes)), "w.npy"); }

// An .npy file by hand: magic, version major.0, the header length (2 bytes in 1.0, else 4), the
// dict text and a newline, then `data`.
std::string MakeNpy(int major, std::string_view dict, std::string_view data) {
  const std::string header = std::string(dict) + "\n";
  std::string bytes = "\x93NUMPY";
  bytes += static_cast<char>(major);
  bytes += '\0';
  for (int i = 0; i < (major == 1 ? 2 : 4); ++i) bytes += static_cast<char>((header.size() >> (8 * i)) & 0xff);
  return bytes + header + std::string(data);
}

// The header offset of MakeNpy files: magic (6), version (2), length (2 or 4).
std::size_t HeaderOffset(int major) { return major == 1 ? 10 : 12; }

std::string Dict(std::string_view descr, std::string_view fortran_order, std::string_view shape) {
  return fmt::format("{{'descr': '{}', 'fortran_order': {}, 'shape': {}, }}", descr, fortran_order, shape);
}

template <typename T>
std::string RawSamples(std::initializer_list<T> values) {
  std::string bytes(values.size() * sizeof(T), '\0');
  std::memcpy(bytes.data(), std::data(values), bytes.size());
  return bytes;
}

// ---------------------------------------------------------------------------------------------
// .npy

TEST(NpyTest, EncodeThenParseRestoresEverySampleBitForBit) {
  const std::vector<float> samples = {0.0f, -0.0f, 1.5f, -0.123456789f, 3.0e38f, 1.0e-42f /* subnormal */, 7.0f};
  const std::string bytes = EncodeNpy(samples);

  ASSERT_GE(bytes.size(), 10u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const std::size_t header_length = static_cast<unsigned char>(bytes[8]) | static_cast<unsigned char>(bytes[9]) << 8;
  const std::size_t data_offset = 10 + header_length;
  EXPECT_EQ(data_offset % 64, 0u) << "numpy aligns the data to 64 bytes";
  EXPECT_EQ(bytes[data_offset - 1], '\n');
  EXPECT_NE(bytes.find("'shape': (7,)"), std::string::npos);
  EXPECT_EQ(bytes.size(), data_offset + samples.size() * sizeof(float));

  const Waveform waveform = ParseNpyBytes(bytes);
  ASSERT_EQ(waveform.samples_v.size(), samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(std::bit_cast<std::uint32_t>(waveform.samples_v[i]), std::bit_cast<std::uint32_t>(samples[i])) << i;
  }
  EXPECT_FALSE(waveform.dt_ps.has_value());
  EXPECT_TRUE(ParseNpyBytes(EncodeNpy({})).samples_v.empty());
}

TEST(NpyTest, ReadsVersionsOneToThreeAndNarrowsFloat64) {
  for (int major = 1; major <= 3; ++major) {
    SCOPED_TRACE(major);
    const Waveform doubles =
        ParseNpyBytes(MakeNpy(major, Dict("<f8", "False", "(3,)"), RawSamples<double>({0.25, -1.5, 0.1})));
    EXPECT_EQ(doubles.samples_v, (std::vector<float>{0.25f, -1.5f, 0.1f}));
    const Waveform floats =
        ParseNpyBytes(MakeNpy(major, Dict("<f4", "False", "(2,)"), RawSamples<float>({2.5f, -3.0f})));
    EXPECT_EQ(floats.samples_v, (std::vector<float>{2.5f, -3.0f}));
  }
}

TEST(NpyTest, AcceptsAnyKeyOrderQuotingSpacingAndPython2Longs) {
  const std::string dict = "{\"shape\": ( 2L , ) ,'fortran_order':False,\t'descr':\"<f4\"}";
  EXPECT_EQ(ParseNpyBytes(MakeNpy(1, dict, RawSamples<float>({1.0f, 2.0f}))).samples_v,
            (std::vector<float>{1.0f, 2.0f}));
}

TEST(NpyTest, RefusesMalformedFilesNamingTheByte) {
  const std::string three_floats = RawSamples<float>({1.0f, 2.0f, 3.0f});
  struct Case {
    std::string label, bytes;
    std::size_t byte;
    std::string problem;
  };
  std::vector<Case> cases;
  auto add = [&](std::string label, std::string bytes, std::size_t byte, std::string problem) {
    cases.push_back({std::move(label), std::move(bytes), byte, std::move(problem)});
  };
  // A version 1.0 file with header `dict` and three floats, refused at the offset of `needle`.
  auto add_header = [&](std::string label, const std::string& dict, std::string_view needle, std::string problem) {
    add(std::move(label), MakeNpy(1, dict, three_floats), HeaderOffset(1) + dict.find(needle), std::move(problem));
  };
  const std::string good = MakeNpy(1, Dict("<f4", "False", "(3,)"), three_floats);

  add("bad magic", "\x93NUMPZ" + good.substr(6), 0, "bad magic");
  add("too short for the magic", "\x93NUM", 0, "bad magic");
  add("version 4.0", good.substr(0, 6) + "\x04" + good.substr(7), 6, "unsupported .npy version 4.0");
  add("version 1.1", good.substr(0, 7) + "\x01" + good.substr(8), 6, "unsupported .npy version 1.1");
  add("no header length", good.substr(0, 9), 8, "ends inside the header length");
  add("header past the end", good.substr(0, 8) + "\xff\x7f" + good.substr(10), 8, "runs past the end");
  add_header("big-endian", Dict(">f4", "False", "(3,)"), "'>f4'", "big-endian dtype '>f4'");
  add_header("int32", Dict("<i4", "False", "(3,)"), "'<i4'", "dtype '<i4' is not supported");
  add_header("fortran order", Dict("<f4", "True", "(3,)"), "True", "fortran_order True");
  add_header("bad bool", Dict("<f4", "false", "(3,)"), "false", "True or False");
  add_header("2-D", Dict("<f4", "False", "(3, 1)"), "(3, 1)", "shape (3, 1) is 2-D");
  add_header("0-D", Dict("<f4", "False", "()"), "()", "shape () is 0-D");
  add_header("(3) is no tuple", Dict("<f4", "False", "(3)"), "(3)", "not a tuple");
  add_header("negative extent", Dict("<f4", "False", "(-3,)"), "-3", "non-negative integers");
  add_header("garbage key", "{'descr': '<f4', 'fortran_order': False, 'shape': (3,), junk}", "junk",
             "expected a quoted string");
  add_header("text after the dict", Dict("<f4", "False", "(3,)") + " x", "x", "after the header dict");
  add_header("missing key", "{'descr': '<f4', 'shape': (3,)}", "{", "lacks one of the keys");
  add_header("duplicate key", "{'descr': '<f4', 'descr': '<f4', 'fortran_order': False, 'shape': (3,)}",
             "'descr': '<f4', 'f", "appears twice");
  add_header("unknown key", "{'descr': '<f4', 'fortran_order': False, 'shape': (3,), 'units': 'V'}", "'units'",
             "unknown key 'units'");
  add_header("structured dtype", "{'descr': [('v', '<f4')], 'fortran_order': False, 'shape': (3,)}", "[(",
             "descr must be a string");
  add_header("newline in a key", "{'descr': '<f4', 'fortran_order': False, 'shape': (3,), 'a\nb': 1}", "'a",
             "control character in a header string");
  add_header("quote mismatch", "{'descr': '<f4, 'fortran_order': False, 'shape': (3,)", "fortran", "expected '}'");
  const std::string four = MakeNpy(1, Dict("<f4", "False", "(4,)"), three_floats);
  add("truncated data", four, four.size(), "truncated");
  const std::string two = Dict("<f4", "False", "(2,)");
  add("bytes after the data", MakeNpy(1, two, three_floats), MakeNpy(1, two, "").size() + 8,
      "4 bytes follow the last sample");

  for (const Case& c : cases) {
    SCOPED_TRACE(c.label);
    const std::string message = InputErrorOf([&] { ParseNpyBytes(c.bytes); });
    const std::string where = fmt::format("w.npy: byte {}: ", c.byte);
    EXPECT_EQ(message.substr(0, where.size()), where) << message;
    EXPECT_NE(message.find(c.problem), std::string::npos) << message;
  }
}

TEST(NpyTest, RefusesNonFiniteSamplesWithTheirIndex) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const std::size_t data_offset = MakeNpy(1, Dict("<f4", "False", "(3,)"), "").size();
  EXPECT_EQ(InputErrorOf([&] {
              ParseNpyBytes(MakeNpy(1, Dict("<f4", "False", "(3,)"), RawSamples<float>({1.0f, float(nan), 2.0f})));
            }),
            fmt::format("w.npy: byte {}: sample 1 is NaN", data_offset + 4));
  EXPECT_EQ(InputErrorOf([&] {
              ParseNpyBytes(MakeNpy(1, Dict("<f8", "False", "(3,)"), RawSamples<double>({0.0, 0.0, inf})));
            }),
            fmt::format("w.npy: byte {}: sample 2 is +Inf", data_offset + 16));
  EXPECT_NE(InputErrorOf([&] {
              ParseNpyBytes(MakeNpy(2, Dict("<f8", "False", "(1,)"), RawSamples<double>({-inf})));
            }).find("sample 0 is -Inf"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] {
              ParseNpyBytes(MakeNpy(1, Dict("<f8", "False", "(2,)"), RawSamples<double>({1.0, 1e300})));
            }).find("sample 1 does not fit in float32"),
            std::string::npos);
}

TEST(NpyTest, WriteNpyLeavesOnlyTheFinishedFile) {
  const fs::path folder = ScratchFolder();
  const std::vector<float> samples = {0.5f, -0.5f, 0.25f};
  WriteNpy(folder / "w.npy", samples);
  EXPECT_EQ(ReadWaveform(folder / "w.npy").samples_v, samples);
  EXPECT_EQ(std::distance(fs::directory_iterator(folder), fs::directory_iterator()), 1) << "no temporary file left";

  const fs::path unwritable = folder / "missing" / "w.npy";
  EXPECT_NE(InputErrorOf([&] { WriteNpy(unwritable, samples); }).find(unwritable.string()), std::string::npos);
  EXPECT_FALSE(fs::exists(folder / "missing"));
}

TEST(NpyTest, NumpyReadsOurFile) {
  if (std::system("/usr/bin/python3 -c 'import numpy' > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "python3 with numpy not available";
  const fs::path path = ScratchFolder() / "w.npy";
  WriteNpy(path, std::vector<float>{0.5f, -1.25f, 3.0f});
  const std::string check = fmt::format(
      "/usr/bin/python3 -c \"import numpy as np; a = np.load('{}'); "
      "assert a.dtype == np.float32 and a.shape == (3,) and a.tolist() == [0.5, -1.25, 3.0], a\"",
      path.string());
  EXPECT_EQ(std::system(check.c_str()), 0);
}

// ---------------------------------------------------------------------------------------------
// CSV

TEST(CsvTest, OneColumnSkipsCommentsAndBlankLinesWhateverTheLineEnds) {
  for (const std::string_view line_end : {"\n", "\r\n", "\r"}) {
    SCOPED_TRACE(line_end == "\n" ? "LF" : line_end == "\r" ? "CR" : "CRLF");
    std::string text = "# scope export\n0.5\n\n  -0.25 \n   # note\n+1e-3\n";
    for (std::size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at + line_end.size())) {
      text.replace(at, 1, line_end);
    }
    const Waveform waveform = ParseCsv(text, "c.csv");
    EXPECT_EQ(waveform.samples_v, (std::vector<float>{0.5f, -0.25f, 1e-3f}));
    EXPECT_FALSE(waveform.dt_ps.has_value());
  }
}

TEST(CsvTest, TwoColumnsGiveTheStepInTheHeadersTimeUnit) {
  struct Case {
    std::string text;
    double dt_ps;
  };
  const Case cases[] = {
      {"0,0.1\n1e-11,0.2\n2e-11,0.3\n", 10.0},                // no header: seconds
      {"time,value\n0,0.1\n2.5e-11,0.2\n5e-11,0.3\n", 25.0},  // no unit: seconds
      {"Time_s;V\n0;0.1\n1e-11;0.2\n2e-11;0.3\n", 10.0},
      {"time_ps,v\n100,0.1\n110,0.2\n120,0.3\n", 10.0},
      {"t[ns]  v\n0.00  0.1\n0.01  0.2\n0.02  0.3\n", 10.0},
      {"\"time (us)\",\"v\"\n0,0.1\n0.00001,0.2\n0.00002,0.3\n", 10.0},
      {"t/fs\tv\n0\t0.1\n5000\t0.2\n10000\t0.3\n", 5.0},
      // Times rounded to 4 significant digits (a scope export): steps of 0.333 and 0.334 ns pass.
      {"t_ns,v\n1.000,0.1\n1.333,0.2\n1.667,0.3\n", 333.5},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const Waveform waveform = ParseCsv(c.text, "c.csv");
    EXPECT_EQ(waveform.samples_v, (std::vector<float>{0.1f, 0.2f, 0.3f}));
    ASSERT_TRUE(waveform.dt_ps.has_value());
    EXPECT_NEAR(*waveform.dt_ps, c.dt_ps, 1e-9 * c.dt_ps);
  }
}

TEST(CsvTest, OneColumnHeaderAndByteOrderMarkAreSkipped) {
  EXPECT_EQ(ParseCsv("\xef\xbb\xbfvoltage\r\n1\r\n2\r\n", "c.csv").samples_v, (std::vector<float>{1.0f, 2.0f}));
}

// A CSV text ParseCsv refuses, where its message starts ("c.csv:2: ") and what it says.
struct CsvErrorCase {
  std::string text, where, problem;
};
template <std::size_t N>
void ExpectCsvErrors(const CsvErrorCase (&cases)[N]) {
  for (const CsvErrorCase& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string message = InputErrorOf([&] { ParseCsv(c.text, "c.csv"); });
    EXPECT_EQ(message.substr(0, c.where.size()), c.where) << message;
    EXPECT_NE(message.find(c.problem), std::string::npos) << message;
  }
}

TEST(CsvTest, RefusesBadInputNamingTheLine) {
  const CsvErrorCase cases[] = {
      {"1\n2,3\n", "c.csv:2: ", "2 fields where the rows above have 1"},
      {"1\nabc\n", "c.csv:2: ", "'abc' is not a number"},
      {"1.0.0\n2\n", "c.csv:1: ", "'1.0.0' is not a number"},  // not taken for a header
      {"1\n\nnan\n", "c.csv:3: ", "sample 1 is NaN"},
      {"0,1\n1e-11,-inf\n", "c.csv:2: ", "sample 1 is -Inf"},
      {"0,1\ninf,1\n", "c.csv:2: ", "time of sample 1 is +Inf"},
      {"1e40\n", "c.csv:1: ", "sample 0 is 1e+40 V, beyond the 100 V"},
      {"0,1\n1,2\n2,3\n4,3\n", "c.csv:4: ", "non-uniform time step"},     // the worst step is named
      {"0,1\n1,2\n2,3\n3.05,4\n", "c.csv:4: ", "non-uniform time step"},  // 5% off
      {"2,1\n1,1\n", "c.csv:2: ", "time does not increase"},
      {"1,2,3\n", "c.csv:1: ", "3 columns"},
      {"time,value\n1\n2\n", "c.csv:1: ", "header has 2 columns but the data have 1"},
      {"t[min],v\n0,1\n1,2\n", "c.csv:1: ", "unknown time unit 'min'"},
      {"0,1\n", "c.csv:1: ", "needs two rows"},
      {"1,\n", "c.csv:1: ", "empty field"},
      {"\"\"\n", "c.csv:1: ", "empty field"},
      {"# nothing here\n\n", "c.csv: ", "no data"},
      {"", "c.csv: ", "no data"},
  };
  ExpectCsvErrors(cases);
}

// The time and voltage units a header may name, with what one unit is in ps or V.
struct NamedUnit {
  std::string symbol;
  double scale;
};
const NamedUnit kTimeUnits[] = {{"s", 1e12}, {"ms", 1e9}, {"us", 1e6}, {"ns", 1e3}, {"ps", 1.0}};
const NamedUnit kVoltageUnits[] = {{"V", 1.0}, {"mV", 1e-3}};

// Samples that are exact in float32, written in `unit` with 17 digits (exact for the double).
const std::vector<float> kUnitSamples = {0.93980753f, -0.0421875f, 1.1f, 0.0f, 0.5000001f};

std::string CsvIn(const NamedUnit& time, const NamedUnit& voltage, std::string_view header, double dt_ps) {
  std::string text = std::string(header) + "\n";
  for (std::size_t i = 0; i < kUnitSamples.size(); ++i)
    text += fmt::format("{:.17g},{:.17g}\n", static_cast<double>(i) * dt_ps / time.scale,
                        static_cast<double>(kUnitSamples[i]) / voltage.scale);
  return text;
}

TEST(CsvUnitsTest, EveryTimeAndVoltageUnitGivesTheSameSamplesAndStep) {
  for (const NamedUnit& time : kTimeUnits) {
    for (const NamedUnit& voltage : kVoltageUnits) {
      // Every documented spelling of the pair.
      for (const std::string& header :
           {fmt::format("time_{},v_{}", time.symbol, voltage.symbol),
            fmt::format("t[{}];value[{}]", time.symbol, voltage.symbol),
            fmt::format("\"time ({})\",\"v ({})\"", time.symbol, voltage.symbol),
            fmt::format("t/{},v/{}", time.symbol, voltage.symbol), fmt::format("{},{}", time.symbol, voltage.symbol),
            fmt::format("TIME_{},V_{}", time.symbol, voltage.symbol)}) {
        SCOPED_TRACE(header);
        const Waveform waveform = ParseCsv(CsvIn(time, voltage, header, 10.0), "c.csv");
        EXPECT_EQ(waveform.samples_v, kUnitSamples);  // bit for bit: float == on exact values
        ASSERT_TRUE(waveform.dt_ps.has_value());
        EXPECT_NEAR(*waveform.dt_ps, 10.0, 1e-12);
      }
    }
  }
}

TEST(CsvUnitsTest, OneColumnHonoursAVoltageUnit) {
  EXPECT_EQ(ParseCsv("v_mV\n500\n-250\n", "c.csv").samples_v, (std::vector<float>{0.5f, -0.25f}));
  EXPECT_EQ(ParseCsv("value[V]\n0.5\n-0.25\n", "c.csv").samples_v, (std::vector<float>{0.5f, -0.25f}));
  EXPECT_EQ(ParseCsv("mv\n500\n", "c.csv").samples_v, (std::vector<float>{0.5f}));
  EXPECT_FALSE(ParseCsv("v_mV\n500\n", "c.csv").dt_ps.has_value());
  // A suffix that is no unit is part of the name: volts.
  EXPECT_EQ(ParseCsv("v_out\n0.5\n", "c.csv").samples_v, (std::vector<float>{0.5f}));
}

TEST(CsvUnitsTest, MicroSignSpellingsAreMicroseconds) {
  for (const char* header : {"t[\xc2\xb5s],v", "t[\xce\xbcs],v", "t_us,v"}) {
    SCOPED_TRACE(header);
    EXPECT_NEAR(ParseCsv(std::string(header) + "\n0,1\n0.00001,1\n", "c.csv").dt_ps.value(), 10.0, 1e-9);
  }
}

TEST(CsvUnitsTest, ATimeColumnWithoutAUnitIsSecondsOnlyWhenItsStepIsPlausible) {
  // Plausible as seconds: 0.1 ps to 1000 ps, with or without a header.
  for (const double step_s : {1e-13, 1e-11, 1e-9}) {
    SCOPED_TRACE(step_s);
    const std::string rows = fmt::format("0,0.1\n{:.17g},0.2\n{:.17g},0.3\n", step_s, 2 * step_s);
    EXPECT_NEAR(ParseCsv("time,value\n" + rows, "c.csv").dt_ps.value(), step_s * 1e12, 1e-9 * step_s * 1e12);
    EXPECT_NEAR(ParseCsv(rows, "c.csv").dt_ps.value(), step_s * 1e12, 1e-9 * step_s * 1e12);
  }
  // Not plausible: times in ps (step 10 "s"), in ns, or a step finer than 0.1 ps.
  for (const double step : {10.0, 0.01, 9e-14, 1.1e-9}) {
    SCOPED_TRACE(step);
    const std::string rows = fmt::format("0,0.1\n{:.17g},0.2\n{:.17g},0.3\n", step, 2 * step);
    const std::string with_header = InputErrorOf([&] { ParseCsv("time,value\n" + rows, "c.csv"); });
    EXPECT_EQ(with_header.rfind("c.csv:1: the time column has no unit", 0), 0u) << with_header;
    EXPECT_NE(with_header.find("name the unit in the header, e.g. time_ps"), std::string::npos) << with_header;
    EXPECT_NE(with_header.find("0.1 ps to 1000 ps"), std::string::npos) << with_header;
    const std::string without = InputErrorOf([&] { ParseCsv(rows, "c.csv"); });
    EXPECT_EQ(without.rfind("c.csv:2: ", 0), 0u) << without;
    EXPECT_NE(without.find("add a header naming the units, e.g. time_ps,v_V"), std::string::npos) << without;
  }
}

TEST(CsvUnitsTest, RefusesAbsurdStepsValuesAndUnits) {
  const CsvErrorCase cases[] = {
      {"time_s,v\n0,1\n1,1\n2,1\n",
       "c.csv:1: ", "time step of 1e+12 ps is outside the sample spacings eqbench handles (0.1 ps to 1000 ps)"},
      {"time_ps,v\n0,1\n1e300,1\n2e300,1\n", "c.csv:1: ", "is outside the sample spacings"},
      {"time_fs,v\n0,1\n0.001,1\n0.002,1\n", "c.csv:1: ", "time step of 1e-06 ps is outside"},
      {"time_ps,v\n0,1\n10,1e6\n", "c.csv:3: ", "sample 1 is 1e+06 V, beyond the 100 V a signal may reach"},
      {"time_ps,v_mV\n0,1\n10,2e5\n", "c.csv:3: ", "sample 1 is 200 V, beyond the 100 V"},
      {"value\n0.5\n400\n", "c.csv:3: ", "a value column without a unit is read as volts; name the unit in the header"},
      {"1e300\n", "c.csv:1: ", "sample 0 is 1e+300 V"},
      {"t[min],v\n0,1\n1,2\n",
       "c.csv:1: ", "unknown time unit 'min' in column 't[min]' (expected s, ms, us, ns, ps or fs)"},
      {"t[ps],v[kV]\n0,1\n1,2\n", "c.csv:1: ", "unknown voltage unit 'kv' in column 'v[kV]' (expected V or mV)"},
      {"v_mV,time_ps\n0,1\n1,2\n", "c.csv:1: ", "column 'v_mV' names a voltage unit where the time is expected"},
      {"time_ps,t_ns\n0,1\n1,2\n", "c.csv:1: ", "column 't_ns' names a time unit where the voltage is expected"},
      {"time_ps\n0\n10\n", "c.csv:1: ", "column 'time_ps' names a time unit where the voltage is expected"},
  };
  ExpectCsvErrors(cases);
}

TEST(CsvUnitsTest, EncodeCsvReadsBackBitForBit) {
  std::vector<float> samples = {0.0f, -0.0f, 1e-42f /* subnormal */, 99.99999f, -100.0f, 0.1f, 1.0f / 3.0f};
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uniform(-2.0f, 2.0f);
  for (int i = 0; i < 5000; ++i) samples.push_back(uniform(rng));
  for (const double dt_ps : {10.0, 0.1, 1000.0, 7.3}) {
    SCOPED_TRACE(dt_ps);
    const std::string text = EncodeCsv(samples, dt_ps);
    EXPECT_EQ(text.rfind("time_ps,v_V\n", 0), 0u);
    const Waveform back = ParseCsv(text, "c.csv");
    ASSERT_EQ(back.samples_v.size(), samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i)
      ASSERT_EQ(std::bit_cast<std::uint32_t>(back.samples_v[i]), std::bit_cast<std::uint32_t>(samples[i])) << i;
    EXPECT_NEAR(back.dt_ps.value(), dt_ps, 1e-12 * dt_ps);
  }
}

TEST(WaveformTest, WritesByExtensionAndRefusesAnUnknownOneBeforeWriting) {
  const fs::path folder = ScratchFolder();
  const std::vector<float> samples = {0.5f, -0.25f, 0.125f};
  WriteWaveform(folder / "a.npy", samples, 10.0);
  WriteWaveform(folder / "b.CSV", samples, 10.0);
  EXPECT_EQ(ReadWaveform(folder / "a.npy").samples_v, samples);
  EXPECT_FALSE(ReadWaveform(folder / "a.npy").dt_ps.has_value());
  const Waveform csv = ReadWaveform(folder / "b.CSV");
  EXPECT_EQ(csv.samples_v, samples);
  EXPECT_EQ(csv.dt_ps, 10.0);
  EXPECT_EQ(ReadFileBytes(folder / "a.npy"), EncodeNpy(samples));
  const std::string wav = (folder / "c.wav").string();
  EXPECT_EQ(InputErrorOf([&] { WriteWaveform(wav, samples, 10.0); }),
            wav + ": unknown waveform extension '.wav' (expected .npy, .csv or .txt)");
  EXPECT_FALSE(fs::exists(wav));
  EXPECT_EQ(std::distance(fs::directory_iterator(folder), fs::directory_iterator()), 2);
}

TEST(WaveformTest, ReadWaveformHoldsNpySamplesToTheSignalBound) {
  const fs::path folder = ScratchFolder();
  WriteNpy(folder / "mv.npy", std::vector<float>{939.8f, 0.0f});
  EXPECT_EQ(InputErrorOf([&] { ReadWaveform(folder / "mv.npy"); }),
            (folder / "mv.npy").string() +
                ": sample 0 is 939.8 V, beyond the 100 V a signal may reach (.npy samples are volts)");
  // ReadNpy reads any array (the label caches hold areas in mV.ps).
  EXPECT_EQ(ReadNpy(folder / "mv.npy"), (std::vector<float>{939.8f, 0.0f}));
}

// ---------------------------------------------------------------------------------------------
// By extension, and the text helpers

TEST(WaveformTest, ReadsByExtensionIgnoringCase) {
  const fs::path folder = ScratchFolder();
  WriteNpy(folder / "a.NPY", std::vector<float>{1.0f, 2.0f});
  WriteText(folder / "b.Csv", "time_ps,v\n0,1\n10,2\n");
  WriteText(folder / "c.txt", "1\n2\n");
  EXPECT_EQ(ReadWaveform(folder / "a.NPY").samples_v, (std::vector<float>{1.0f, 2.0f}));
  const Waveform csv = ReadWaveform(folder / "b.Csv");
  EXPECT_EQ(csv.samples_v, (std::vector<float>{1.0f, 2.0f}));
  EXPECT_EQ(csv.dt_ps, 10.0);
  EXPECT_EQ(ReadWaveform(folder / "c.txt").samples_v, (std::vector<float>{1.0f, 2.0f}));
}

TEST(WaveformTest, RefusesUnknownExtensionMissingFileAndFolder) {
  const fs::path folder = ScratchFolder();
  WriteText(folder / "w.wav", "RIFF");
  fs::create_directory(folder / "d.csv");
  const std::string wav = (folder / "w.wav").string(), missing = (folder / "none.npy").string(),
                    directory = (folder / "d.csv").string();
  EXPECT_EQ(InputErrorOf([&] { ReadWaveform(wav); }),
            wav + ": unknown waveform extension '.wav' (expected .npy, .csv or .txt)");
  EXPECT_EQ(InputErrorOf([&] { ReadWaveform(missing); }), missing + ": cannot open: No such file or directory");
  EXPECT_EQ(InputErrorOf([&] { ReadWaveform(directory); }), directory + ": is a directory, not a file");
}

TEST(WaveformTest, SplitLinesHandlesEveryLineEnd) {
  using Lines = std::vector<std::string_view>;
  EXPECT_EQ(SplitLines("a\r\nb\rc\n\nd"), (Lines{"a", "b", "c", "", "d"}));
  EXPECT_EQ(SplitLines("a\n"), (Lines{"a"}));
  EXPECT_EQ(SplitLines("\r\r"), (Lines{"", ""}));
  EXPECT_EQ(SplitLines("\n\r\n"), (Lines{"", ""}));
  EXPECT_TRUE(SplitLines("").empty());
}

TEST(WaveformTest, ParseNumberTakesWholeTokensOnly) {
  EXPECT_EQ(ParseNumber("+1.5"), 1.5);
  EXPECT_EQ(ParseNumber("-2e3"), -2000.0);
  EXPECT_EQ(ParseNumber(".5"), 0.5);
  EXPECT_TRUE(std::isnan(ParseNumber("nan").value()));
  EXPECT_TRUE(std::isinf(ParseNumber("-inf").value()));
  for (const std::string_view bad : {"", "+", "+-1", "++1", " 1", "1 ", "1.5x", "0x10", "1,5"}) {
    EXPECT_FALSE(ParseNumber(bad).has_value()) << "'" << bad << "'";
  }
}

}  // namespace
}  // namespace eqbench
