// eqbench eye | equalize on waveform files: CSV units honoured or refused, the bounds on what a
// file may ask of the eye, and output formats that follow the extension.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "eqbench/datasets/waveform_io.hpp"

namespace {

namespace fs = std::filesystem;

using eqbench::testing::CliResult;

class EyeCommandsTest : public eqbench::testing::CliSuite<EyeCommandsTest> {
 public:
  static constexpr const char* kScratch = "eqbench-eye-commands-test";

 protected:
  static void SetUpTestSuite() {
    CliSuite::SetUpTestSuite();
    const std::string data = (*dir_ / "data").string();
    ASSERT_EQ(Run("data generate --out " + data + " --units 1 --samples-per-unit 12000").status, 0);
    ASSERT_EQ(Run("data window " + data + " --unit 1 --offset 0 --out " + Path("w.npy").string()).status, 0);
  }

  // `args` under a 2 GiB address-space limit: a refusal must come before any large allocation.
  static CliResult RunWithin2GiB(const std::string& args) {
    return eqbench::testing::RunCommand("ulimit -v 2097152; " + std::string(EQBENCH_CLI) + " " + args, *dir_);
  }
  static void ExpectUsageError(const CliResult& r, const std::string& args, const std::string& what) {
    eqbench::testing::ExpectOneLineUsageError(r, args, what);
  }

  static nlohmann::json EyeJson(const fs::path& file, const std::string& flags = "") {
    const CliResult r = Run("eye " + file.string() + " --json " + flags);
    EXPECT_EQ(r.status, 0) << file << "\n" << r.err;
    return r.status == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
  }

  // The window's samples (a dataset window, 10 ps apart).
  static const std::vector<float>& Samples() {
    static const std::vector<float> samples = eqbench::ReadWaveform(Path("w.npy")).samples_v;
    return samples;
  }

  // The window as a CSV: `header` (none when empty), then a time column in units of
  // `ps_per_time_unit` (none when 0) and the samples in units of `volts_per_unit`, every number
  // with 17 digits (the double exactly).
  static fs::path WriteCsv(const std::string& name, const std::string& header, double ps_per_time_unit,
                           double volts_per_unit) {
    std::ofstream out(Path(name));
    if (!header.empty()) out << header << "\n";
    for (std::size_t i = 0; i < Samples().size(); ++i) {
      const std::string value = fmt::format("{:.17g}", static_cast<double>(Samples()[i]) / volts_per_unit);
      if (ps_per_time_unit == 0.0) {
        out << value << "\n";
      } else {
        out << fmt::format("{:.17g}", static_cast<double>(i) * 10.0 / ps_per_time_unit) << "," << value << "\n";
      }
    }
    return Path(name);
  }
};

struct NamedUnit {
  std::string symbol;
  double scale;  // ps or V per unit
};
const NamedUnit kTimeUnits[] = {{"s", 1e12}, {"ms", 1e9}, {"us", 1e6}, {"ns", 1e3}, {"ps", 1.0}};
const NamedUnit kVoltageUnits[] = {{"V", 1.0}, {"mV", 1e-3}};

TEST_F(EyeCommandsTest, CsvInEveryUnitGivesTheEyeOfTheNpyBitForBit) {
  const nlohmann::json from_npy = EyeJson(Path("w.npy"));
  ASSERT_TRUE(from_npy.contains("window_area_mv_ps"));
  int compared = 0;
  for (const NamedUnit& time : kTimeUnits) {
    for (const NamedUnit& voltage : kVoltageUnits) {
      const std::string header = fmt::format("time_{},v_{}", time.symbol, voltage.symbol);
      SCOPED_TRACE(header);
      EXPECT_EQ(EyeJson(WriteCsv(header + ".csv", header, time.scale, voltage.scale)), from_npy);
      ++compared;
    }
  }
  for (const NamedUnit& voltage : kVoltageUnits) {  // one column with a header: --dt-ps (default 10)
    const std::string header = "v[" + voltage.symbol + "]";
    SCOPED_TRACE(header);
    EXPECT_EQ(EyeJson(WriteCsv("one-" + voltage.symbol + ".csv", header, 0.0, voltage.scale)), from_npy);
    ++compared;
  }
  // Without a header: volts, and seconds for a time column.
  EXPECT_EQ(EyeJson(WriteCsv("bare1.csv", "", 0.0, 1.0)), from_npy);
  EXPECT_EQ(EyeJson(WriteCsv("bare2.csv", "", 1e12, 1.0)), from_npy);
  // Units in other spellings.
  EXPECT_EQ(EyeJson(WriteCsv("brackets.csv", "t[ns];value[mV]", 1e3, 1e-3)), from_npy);
  EXPECT_EQ(compared, 12);
}

TEST_F(EyeCommandsTest, EqualizeHonoursTheUnitsOfItsInput) {
  const std::string params = " --eq ctle-dfe4 --params 0.7,0.2,0.6,0.8,0.6,0.5,0.4,0.5 --json --out ";
  const CliResult npy = Run("equalize " + Path("w.npy").string() + params + Path("e1.npy").string());
  ASSERT_EQ(npy.status, 0) << npy.err;
  const fs::path csv = WriteCsv("nsmv.csv", "time_ns,v_mv", 1e3, 1e-3);
  const CliResult from_csv = Run("equalize " + csv.string() + params + Path("e2.npy").string());
  ASSERT_EQ(from_csv.status, 0) << from_csv.err;
  nlohmann::json a = nlohmann::json::parse(npy.out), b = nlohmann::json::parse(from_csv.out);
  a.erase("out");
  b.erase("out");
  EXPECT_EQ(a, b);
  EXPECT_EQ(eqbench::ReadWaveform(Path("e1.npy")).samples_v, eqbench::ReadWaveform(Path("e2.npy")).samples_v);
}

TEST_F(EyeCommandsTest, ATimeColumnWithoutAUnitIsSecondsOnlyWhenPlausible) {
  // Times in ps under "time": refused by eye and by equalize (not blamed on --eq), one line.
  const fs::path ps = WriteCsv("ps.csv", "time,value", 1.0, 1.0);
  for (const std::string& args :
       {"eye " + ps.string(),
        "equalize " + ps.string() + " --eq dfe4 --params 0.5,0.5,0.5,0.5 --out " + Path("never.npy").string()}) {
    const CliResult r = RunWithin2GiB(args);
    ExpectUsageError(r, args, "ps.csv:1: the time column has no unit");
    EXPECT_NE(r.err.find("e.g. time_ps"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("--eq"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(Path("never.npy")));
  // The same file without a header: asked for one.
  const CliResult bare = RunWithin2GiB("eye " + WriteCsv("ps-bare.csv", "", 1.0, 1.0).string());
  ExpectUsageError(bare, "ps-bare.csv", "add a header naming the units, e.g. time_ps,v_V");
  // Seconds that are plausible: read as seconds.
  EXPECT_EQ(EyeJson(WriteCsv("s.csv", "time,value", 1e12, 1.0)), EyeJson(Path("w.npy")));
}

TEST_F(EyeCommandsTest, AbsurdFilesAreRefusedWithOneLineBeforeAllocating) {
  struct Case {
    std::string name, text, what;
  };
  const Case cases[] = {
      {"huge_dt.csv", "time_s,v\n0,0.1\n1,0.2\n2,0.3\n", "time step of 1e+12 ps is outside"},
      {"tiny_dt.csv", "time_fs,v\n0,0.1\n1e-6,0.2\n2e-6,0.3\n", "time step of 1e-09 ps is outside"},
      {"huge_values.csv", "v\n0.1\n3e38\n", "sample 1 is 3e+38 V, beyond the 100 V"},
      {"mv_as_volts.csv", "time_ps,value\n0,900\n10,950\n", "name the unit in the header if it is another, e.g. v_mV"},
  };
  for (const Case& c : cases) {
    std::ofstream(Path(c.name)) << c.text;
    const std::string args = "eye " + Path(c.name).string();
    ExpectUsageError(RunWithin2GiB(args), args, c.what);
  }
  // A window of 2^18 samples at an irregular step: its grid never repeats within it, so the fold
  // plan on a 0.1 ps grid would need 2^18 x 100 slots; refused before building it.
  {
    std::ofstream out(Path("long.csv"));
    out << "time_ps,v\n";
    for (int i = 0; i < (1 << 18); ++i) out << fmt::format("{:.10g},{}\n", i * 9.99997, (i / 16) % 2 ? 0.9 : 0.1);
  }
  const std::string args = "eye " + Path("long.csv").string() + " --resolution-ps 0.1";
  ExpectUsageError(RunWithin2GiB(args), args, "interpolation slots");
  // Flags out of range say their range.
  ExpectUsageError(RunWithin2GiB("eye " + Path("w.npy").string() + " --dt-ps 1e9"), "--dt-ps 1e9",
                   "--dt-ps = 1000000000 is outside [0.1, 1000] ps");
  ExpectUsageError(Run("eye " + Path("w.npy").string() + " --ui-ps 0"), "--ui-ps 0",
                   "--ui-ps = 0 is outside [1, 100000] ps");
}

TEST_F(EyeCommandsTest, AResolutionBelowTheFloorIsRefusedAtOnce) {
  const std::string args = "eye " + Path("w.npy").string() + " --resolution-ps 0.0001";
  const auto start = std::chrono::steady_clock::now();
  const CliResult r = Run(args);
  ExpectUsageError(r, args, "--resolution-ps = 0.0001 is outside [0.01, 156.25] ps (the eye's floor");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  EXPECT_EQ(EyeJson(Path("w.npy"), "--resolution-ps 0.01")["n_columns"], 15625);
  // The column bound: a UI of 10 ns needs at least 10000 / 65536 ps.
  ExpectUsageError(Run("eye " + Path("w.npy").string() + " --ui-ps 10000 --resolution-ps 0.1"), "--ui-ps 10000",
                   "gives more than 65536 columns: the resolution must be at least 0.152587890625 ps");
  // --help states the floor and the CSV format.
  const CliResult help = Run("eye --help");
  EXPECT_NE(help.out.find("at least 0.01 ps"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("time_ns,v_mV"), std::string::npos) << help.out;
  EXPECT_NE(Run("equalize --help").out.find("otherwise name the unit (time_ps)"), std::string::npos);
}

TEST_F(EyeCommandsTest, EqualizeWritesTheFormatOfItsExtensionAndReadsItBack) {
  const std::string params = " --eq dfe4 --params 0.8,0.3,0.6,0.45 --json --out ";
  const CliResult npy = Run("equalize " + Path("w.npy").string() + params + Path("eq.npy").string());
  const CliResult csv = Run("equalize " + Path("w.npy").string() + params + Path("eq.csv").string());
  ASSERT_EQ(npy.status, 0) << npy.err;
  ASSERT_EQ(csv.status, 0) << csv.err;
  EXPECT_EQ(eqbench::testing::Slurp(Path("eq.csv")).rfind("time_ps,v_V\n0,", 0), 0u);
  const eqbench::Waveform from_csv = eqbench::ReadWaveform(Path("eq.csv"));
  EXPECT_EQ(from_csv.samples_v, eqbench::ReadWaveform(Path("eq.npy")).samples_v);  // bit for bit
  EXPECT_NEAR(from_csv.dt_ps.value(), 10.0, 1e-12);
  // The written CSV's eye is the equalized eye equalize reported.
  EXPECT_EQ(EyeJson(Path("eq.csv")), nlohmann::json::parse(csv.out)["equalized"]);
  // data window writes CSV too.
  ASSERT_EQ(
      Run("data window " + (*dir_ / "data").string() + " --unit 1 --offset 0 --out " + Path("w.csv").string()).status,
      0);
  EXPECT_EQ(eqbench::ReadWaveform(Path("w.csv")).samples_v, Samples());
}

TEST_F(EyeCommandsTest, AnUnknownOutputExtensionIsRefusedAndNothingIsWritten) {
  const std::string w = Path("w.npy").string();
  const std::string equalize = "equalize " + w + " --eq dfe4 --params 0.5,0.5,0.5,0.5 --out " + Path("x.wav").string();
  ExpectUsageError(Run(equalize), equalize, "--out: " + Path("x.wav").string() + ": unknown waveform extension '.wav'");
  const std::string window =
      "data window " + (*dir_ / "data").string() + " --unit 1 --offset 0 --out " + Path("y.dat").string();
  ExpectUsageError(Run(window), window, "unknown waveform extension '.dat' (expected .npy, .csv or .txt)");
  const std::string png = "eye " + w + " --png " + Path("e.jpg").string();
  ExpectUsageError(Run(png), png, "--png: " + Path("e.jpg").string() + " does not end in .png");
  for (const char* name : {"x.wav", "y.dat", "e.jpg"}) EXPECT_FALSE(fs::exists(Path(name))) << name;
}

}  // namespace
