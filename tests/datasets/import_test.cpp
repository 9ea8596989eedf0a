#include "eqbench/datasets/import.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>

#include <fmt/format.h>

#include "eqbench/datasets/labels.hpp"
#include "eqbench/datasets/waveform_io.hpp"
#include "eqbench/eye/eye_labeler.hpp"
#include "input_error_of.hpp"

namespace eqbench {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
void Spit(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// A received-looking record: NRZ levels 0.5 V +- 0.2 V at 6400 Mbps sampled every dt_ps, with noise.
std::vector<float> Record(std::size_t samples, double dt_ps, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<float> v(samples);
  int bit = 0;
  std::size_t symbol = 0;
  for (std::size_t n = 0; n < samples; ++n) {
    const auto now = static_cast<std::size_t>(static_cast<double>(n) * dt_ps / kDdr5UiPs);
    if (now != symbol) bit = static_cast<int>(rng() & 1u);  // a new bit every UI
    symbol = now;
    v[n] = static_cast<float>(0.5 + (bit ? 0.2 : -0.2) + noise(rng));
  }
  return v;
}

// A CSV in ns and mV, as a scope exports it.
std::string ScopeCsv(const std::vector<float>& v, double dt_ps) {
  std::string text = "time_ns,v_mV\n";
  for (std::size_t n = 0; n < v.size(); ++n)
    text += fmt::format("{},{}\n", 1e-3 * dt_ps * static_cast<double>(n), 1e3 * v[n]);
  return text;
}

class ImportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("eqbench-import-test-" + std::to_string(std::random_device{}()));
    fs::create_directories(root_ / "in");
  }
  void TearDown() override { fs::remove_all(root_); }

  // Two captures: a scope CSV (time column, d_o only) and a folder with d_o.npy and d_i.npy.
  ImportConfig TwoCaptures() {
    Spit(root_ / "in/scope.csv", ScopeCsv(Record(3000, 10.0, 1), 10.0));
    fs::create_directories(root_ / "in/unit-b");
    WriteNpy(root_ / "in/unit-b/d_o.npy", Record(4000, 10.0, 2));
    WriteNpy(root_ / "in/unit-b/d_i.npy", Record(4000, 10.0, 3));
    return ImportConfig{.captures = {root_ / "in/scope.csv", root_ / "in/unit-b"}, .dt_ps = 10.0};
  }

  // The import fails with `expected` in its message and leaves nothing beside the inputs.
  void ExpectRefused(const ImportConfig& config, const std::string& expected) {
    EXPECT_NE(InputErrorOf([&] { ImportCaptures(root_ / "data", config); }).find(expected), std::string::npos)
        << expected;
    int entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(root_)) ++entries;
    EXPECT_EQ(entries, 1) << "only in/ is left: no dataset and no staging folder";
  }

  fs::path root_;
};

TEST_F(ImportTest, CapturesBecomeADatasetThatLoadsLabelsAndKeepsProvenance) {
  const ImportConfig config = TwoCaptures();
  const DatasetManifest written = ImportCaptures(root_ / "data", config);
  const Dataset d = Dataset::Load(root_ / "data");
  EXPECT_EQ(d.manifest().source, "import");
  EXPECT_TRUE(d.manifest().imported());
  EXPECT_EQ(d.manifest().Checksum(), written.Checksum());
  EXPECT_DOUBLE_EQ(d.manifest().dt_ps, 10.0);
  ASSERT_EQ(d.unit_count(), 2);

  // Unit 1: the CSV in mV read back as volts (float32 through 9 significant digits in the CSV).
  const std::vector<float> scope = Record(3000, 10.0, 1);
  const auto d_o1 = d.d_o(1);
  ASSERT_EQ(d_o1.size(), scope.size());
  for (std::size_t n = 0; n < scope.size(); n += 97) EXPECT_NEAR(d_o1[n], scope[n], 1e-6) << n;
  EXPECT_FALSE(d.unit_info(1).has_input());
  EXPECT_TRUE(d.d_i(1).empty());
  EXPECT_TRUE(d.InputWindow(1, 0, 100).empty());
  EXPECT_EQ(d.unit_info(1).capture_sha256, Sha256OfFile(root_ / "in/scope.csv"));
  EXPECT_EQ(d.unit_info(1).corner, "capture");
  EXPECT_FALSE(d.unit_info(1).params.has_value());

  // Unit 2: d_o and d_i from the folder, bit for bit.
  const std::vector<float> d_o2 = Record(4000, 10.0, 2), d_i2 = Record(4000, 10.0, 3);
  EXPECT_TRUE(std::equal(d.d_o(2).begin(), d.d_o(2).end(), d_o2.begin(), d_o2.end()));
  EXPECT_TRUE(std::equal(d.d_i(2).begin(), d.d_i(2).end(), d_i2.begin(), d_i2.end()));
  EXPECT_EQ(d.InputWindow(2, 100, 50).data(), d.d_i(2).data() + 100);
  EXPECT_EQ(d.unit_info(2).capture_file, (root_ / "in/unit-b/d_o.npy").generic_string());

  // Windows and labels work as on a generated dataset.
  const WindowSpec spec{.length = 2000, .stride = 500, .count = 0};
  const UnitLabels labels = LabelUnit(d, 2, spec, eye::MakeEyeLabeler({}));
  EXPECT_EQ(labels.offsets.size(), 5u);
  EXPECT_GT(labels.MedianRawArea(), 0.0) << "an open NRZ eye";
}

TEST_F(ImportTest, TheTimeBaseIsPartOfTheChecksum) {
  ImportConfig config = TwoCaptures();
  config.captures = {root_ / "in/unit-b"};
  const std::string at_10 = ImportCaptures(root_ / "a", config).Checksum();
  config.dt_ps = 5.0;
  EXPECT_NE(ImportCaptures(root_ / "b", config).Checksum(), at_10)
      << "the same samples at another spacing are other data";
}

TEST_F(ImportTest, ChecksumsAreVerifiedOnLoad) {
  ImportCaptures(root_ / "data", TwoCaptures());
  const fs::path record = root_ / "data/unit2/d_i.npy";
  std::string bytes = Slurp(record);
  bytes[bytes.size() - 1] ^= 0x01;
  Spit(record, bytes);
  const std::string error = InputErrorOf([&] { Dataset::Load(root_ / "data"); });
  EXPECT_NE(error.find("unit2/d_i.npy: checksum does not match manifest.toml"), std::string::npos) << error;

  // The manifest's own checksum must agree with the files' (a hand-edited one is refused).
  const fs::path other = root_ / "other";
  ImportCaptures(other, TwoCaptures());
  const std::string text = Slurp(other / "manifest.toml");
  Spit(other / "manifest.toml", std::regex_replace(text, std::regex("checksum = '[0-9a-f]+'"), "checksum = '00ff'",
                                                   std::regex_constants::format_first_only));
  const std::string edited = InputErrorOf([&] { Dataset::Load(other); });
  EXPECT_NE(edited.find("manifest.toml:"), std::string::npos) << edited;
  EXPECT_NE(edited.find("checksum 00ff does not match the units' file checksums"), std::string::npos) << edited;
}

TEST_F(ImportTest, AnImportedManifestRefusesGeneratorKeys) {
  ImportCaptures(root_ / "data", TwoCaptures());
  const fs::path manifest = root_ / "data/manifest.toml";
  const std::string text = Slurp(manifest);
  Spit(manifest, std::regex_replace(text, std::regex("\\ncorner = "),
                                    "\ntx_swing_v = 0.5\ncorner = ", std::regex_constants::format_first_only));
  EXPECT_NE(InputErrorOf([&] { Dataset::Load(root_ / "data"); }).find("key 'tx_swing_v' is for generated units only"),
            std::string::npos);
}

TEST_F(ImportTest, BadCapturesAreRefusedWithTheFileAndNothingWritten) {
  ImportConfig config = TwoCaptures();
  const fs::path in = root_ / "in";
  Spit(in / "ragged.csv", "time_ps,v_V\n0,0.1\n10,0.2,3\n");
  Spit(in / "ps.csv", ScopeCsv(Record(3000, 5.0, 4), 5.0));
  Spit(in / "short.csv", ScopeCsv(Record(20, 10.0, 5), 10.0));
  WriteNpy(in / "bare.npy", Record(3000, 10.0, 6));
  fs::create_directories(in / "empty");
  fs::create_directories(in / "twice");
  WriteNpy(in / "twice/d_o.npy", Record(3000, 10.0, 7));
  Spit(in / "twice/d_o.csv", ScopeCsv(Record(3000, 10.0, 7), 10.0));
  fs::create_directories(in / "mismatch");
  WriteNpy(in / "mismatch/d_o.npy", Record(3000, 10.0, 8));
  WriteNpy(in / "mismatch/d_i.npy", Record(2999, 10.0, 8));

  struct Case {
    std::vector<fs::path> captures;
    std::optional<double> dt_ps;
    std::string expected;
  };
  const Case cases[] = {
      {{}, 10.0, "no captures to import"},
      {{in / "nowhere.csv"}, 10.0, "nowhere.csv: no such file or folder"},
      {{in / "ragged.csv"}, 10.0, "ragged.csv:3"},
      {{in / "bare.npy"}, std::nullopt, "bare.npy: has no time column: give its sample spacing with --dt-ps"},
      {{in / "scope.csv"}, 12.5, "scope.csv: its time column says dt = 10 ps, --dt-ps says 12.5 ps"},
      {{in / "scope.csv", in / "ps.csv"}, std::nullopt, "ps.csv: is sampled every 5 ps"},
      {{in / "short.csv"}, std::nullopt, "short.csv: holds 20 samples, fewer than two UIs"},
      {{in / "empty"}, 10.0, "empty: holds no d_o.npy, d_o.csv or d_o.txt"},
      {{in / "twice"}, 10.0, "twice: holds both d_o."},
      {{in / "mismatch"}, 10.0, "mismatch/d_i.npy: holds 2999 samples every 10 ps"},
      {{in / "scope.csv"}, 0.0, "--dt-ps: 0 is outside [0.1, 1000] ps"},
      // A bad second unit after a good first: the first unit's files are not left behind.
      {{in / "unit-b", in / "ragged.csv"}, 10.0, "ragged.csv:3"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.expected);
    config.captures = c.captures;
    config.dt_ps = c.dt_ps;
    ExpectRefused(config, c.expected);
  }
}

TEST_F(ImportTest, AnExistingFolderIsNotOverwritten) {
  fs::create_directories(root_ / "data");
  Spit(root_ / "data/keep.txt", "mine");
  EXPECT_NE(InputErrorOf([&] { ImportCaptures(root_ / "data", TwoCaptures()); }).find("already exists"),
            std::string::npos);
  EXPECT_EQ(Slurp(root_ / "data/keep.txt"), "mine");
}

}  // namespace
}  // namespace eqbench
