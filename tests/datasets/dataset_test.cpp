#include "eqbench/datasets/dataset.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <regex>
#include <sstream>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/labels.hpp"
#include "eqbench/eye/eye_labeler.hpp"

namespace eqbench {
namespace {

namespace fs = std::filesystem;

class DatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("eqbench-dataset-test-" + std::to_string(std::random_device{}()));
    fs::create_directories(root_);
    config_.mask_margin_probe = eye::MakeMaskMarginProbe({});
    config_.units = 2;
    config_.samples_per_unit = 30000;
    config_.seed = 3;
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path Write() {
    const fs::path dir = root_ / ("data" + std::to_string(++written_));
    WriteSyntheticDataset(dir, config_);
    return dir;
  }

  static std::string Slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static void Spit(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

  // Replaces the first match of `pattern` in the manifest and expects Load to fail with `expected`.
  void ExpectManifestError(const std::string& pattern, const std::string& replacement, const std::string& expected) {
    const fs::path dir = Write();
    const std::string text = Slurp(dir / "manifest.toml");
    const std::string edited =
        std::regex_replace(text, std::regex(pattern), replacement, std::regex_constants::format_first_only);
    ASSERT_NE(text, edited) << pattern;
    Spit(dir / "manifest.toml", edited);
    try {
      Dataset::Load(dir);
      FAIL() << "loaded a manifest edited with " << pattern;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("manifest.toml"), std::string::npos) << e.what();
    }
  }

  fs::path root_;
  GeneratorConfig config_;
  int written_ = 0;
};

TEST_F(DatasetTest, WriteThenLoadGivesTheGeneratedRecords) {
  const fs::path dir = Write();
  const Dataset d = Dataset::Load(dir);
  ASSERT_EQ(d.unit_count(), 2);
  EXPECT_EQ(d.manifest().seed, 3u);
  EXPECT_EQ(d.manifest().preset, "ddr5-6400");
  for (int unit = 1; unit <= 2; ++unit) {
    const UnitRecord r = GenerateUnit(config_, unit);
    const auto d_o = d.d_o(unit);
    EXPECT_TRUE(std::equal(d_o.begin(), d_o.end(), r.d_o.begin(), r.d_o.end())) << unit;
    const auto d_i = d.d_i(unit);
    EXPECT_TRUE(std::equal(d_i.begin(), d_i.end(), r.d_i.begin(), r.d_i.end())) << unit;
    EXPECT_EQ(d.unit_info(unit).d_o_sha256, Sha256OfFile(dir / d.unit_info(unit).d_o_file));
    EXPECT_DOUBLE_EQ(d.unit_info(unit).params->board_length_in, r.params.board_length_in);
  }
  EXPECT_EQ(d.manifest().Checksum().size(), 64u);
}

TEST_F(DatasetTest, SameSeedSameFiles) {
  const fs::path a = Write();
  const fs::path b = root_ / "again";
  WriteSyntheticDataset(b, config_);
  EXPECT_EQ(Slurp(a / "manifest.toml"), Slurp(b / "manifest.toml"));
  EXPECT_EQ(Slurp(a / "unit2/d_o.npy"), Slurp(b / "unit2/d_o.npy"));
}

TEST_F(DatasetTest, Sha256MatchesAKnownVector) {
  const std::string abc = "abc";
  EXPECT_EQ(Sha256OfBytes(std::as_bytes(std::span(abc.data(), abc.size()))),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST_F(DatasetTest, RefusesANonEmptyFolderAndLeavesNothingBehind) {
  const fs::path dir = root_ / "taken";
  fs::create_directories(dir);
  Spit(dir / "keep.txt", "mine");
  EXPECT_THROW(WriteSyntheticDataset(dir, config_), InputError);
  EXPECT_EQ(Slurp(dir / "keep.txt"), "mine");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(root_)) ++entries;
  EXPECT_EQ(entries, 1);  // no staging folder left
}

TEST_F(DatasetTest, AFailedGenerationLeavesNoFolder) {
  config_.channel_files = {root_ / "missing.s4p"};
  config_.units_per_channel = 2;
  EXPECT_THROW(WriteSyntheticDataset(root_ / "data", config_), InputError);  // nothing written yet
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(root_)) ++entries;
  EXPECT_EQ(entries, 0);
}

TEST_F(DatasetTest, CorruptedRecordIsRefusedByChecksum) {
  const fs::path dir = Write();
  std::string bytes = Slurp(dir / "unit1/d_o.npy");
  bytes[bytes.size() - 3] ^= 0x5a;
  Spit(dir / "unit1/d_o.npy", bytes);
  try {
    Dataset::Load(dir);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unit1/d_o.npy"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
}

TEST_F(DatasetTest, ManifestErrorsNameFileLineAndKey) {
  ExpectManifestError("format_version = 2", "format_version = 3",
                      "format_version 3 is not supported (this eqbench reads 1 and 2)");
  ExpectManifestError("source = 'generator'", "source = 'scope'", "source 'scope' is neither 'generator' nor 'import'");
  ExpectManifestError("checksum = '[0-9a-f]+'", "checksum = 'f00d'",
                      "checksum f00d does not match the units' file checksums");
  ExpectManifestError("preset = ", "colour = 'red'\npreset = ", "unknown key 'colour'");
  ExpectManifestError("dt_ps = 10.0", "dt_ps = 'ten'", "'dt_ps' has the wrong type");
  // The ranges of every signal (an edited manifest must not ask the eye for 10^12 points a sample).
  ExpectManifestError("dt_ps = 10.0", "dt_ps = 1e13", "dt_ps = 10000000000000 is outside [0.1, 1000] ps");
  ExpectManifestError("ui_ps = 156.25", "ui_ps = 0.0", "ui_ps = 0 is outside [1, 100000] ps");
  ExpectManifestError("ui_ps = 156.25\n", "\n", "missing key 'ui_ps'");
  ExpectManifestError("samples = 30000", "samples = 29999", "manifest.toml says 29999");
  ExpectManifestError("preset = 'ddr5-6400'", "preset = 'ddr5-6400", "manifest.toml:");
}

// Datasets written before format version 2 (no `source`, one top-level channel_file) still load.
TEST_F(DatasetTest, AVersionOneManifestIsStillRead) {
  const fs::path dir = Write();
  const Dataset current = Dataset::Load(dir);
  std::string text = Slurp(dir / "manifest.toml");
  text = std::regex_replace(text, std::regex("format_version = 2"), "format_version = 1");
  text = std::regex_replace(text, std::regex("source = 'generator'\n"), "channel_file = ''\n");
  Spit(dir / "manifest.toml", text);
  const Dataset old = Dataset::Load(dir);
  EXPECT_EQ(old.manifest().format_version, 1);
  EXPECT_EQ(old.manifest().source, "generator");
  EXPECT_EQ(old.manifest().Checksum(), current.manifest().Checksum());
  EXPECT_TRUE(old.unit_info(1).has_input());
  EXPECT_TRUE(old.unit_info(2).params.has_value());
  // Version 1 knows no `source`.
  Spit(dir / "manifest.toml",
       std::regex_replace(text, std::regex("channel_file = ''"), "channel_file = ''\nsource = 'import'"));
  EXPECT_THROW(Dataset::Load(dir), InputError);
}

TEST_F(DatasetTest, MissingFolderAndManifest) {
  EXPECT_THROW(Dataset::Load(root_ / "nowhere"), InputError);
  EXPECT_THROW(Dataset::Load(root_), InputError);
}

TEST_F(DatasetTest, WindowsAreViewsIntoTheRecord) {
  const Dataset d = Dataset::Load(Write());
  const auto w = d.Window(2, 1234);
  EXPECT_EQ(w.size(), kWindowSamples);
  EXPECT_EQ(w.data(), d.d_o(2).data() + 1234);
  EXPECT_NO_THROW(d.Window(2, 30000 - kWindowSamples));
  EXPECT_THROW(d.Window(2, 30000 - kWindowSamples + 1), InputError);
  EXPECT_THROW(d.Window(3, 0), InputError);
}

TEST(WindowSpecTest, OffsetsCountsAndKeys) {
  WindowSpec spec{.length = 10, .stride = 3, .count = 0};
  EXPECT_EQ(spec.Offsets(25), (std::vector<std::size_t>{0, 3, 6, 9, 12, 15}));
  spec.count = 2;
  EXPECT_EQ(spec.Offsets(25), (std::vector<std::size_t>{0, 3}));
  EXPECT_TRUE(spec.Offsets(9).empty());
  EXPECT_EQ((WindowSpec{.length = 10000, .stride = 1, .count = 0}).Offsets(310000).size(), 300001u);
  EXPECT_EQ(spec.Key(), "len10-stride3-2");
  WindowSpec bad{.length = 10, .stride = 0};
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("stride"), std::string::npos);
}

TEST_F(DatasetTest, LabelsAreCachedPerSpecAndLabeler) {
  const Dataset d = Dataset::Load(Write());
  int calls = 0;
  const WindowLabeler labeler{"test-v1", [&](std::span<const float> w) {
                                ++calls;
                                return WindowLabel{w[0] * 1000.0f, w[0] > w[1]};
                              }};
  const WindowSpec spec{.length = 10000, .stride = 5000, .count = 0};
  const UnitLabels first = LabelUnit(d, 1, spec, labeler);
  ASSERT_EQ(first.offsets.size(), 5u);
  EXPECT_EQ(calls, 5);
  EXPECT_FLOAT_EQ(first.raw_area_mv_ps[2], d.d_o(1)[10000] * 1000.0f);
  const UnitLabels cached = LabelUnit(d, 1, spec, labeler);
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(cached.raw_area_mv_ps, first.raw_area_mv_ps);
  EXPECT_EQ(cached.valid, first.valid);
  LabelUnit(d, 1, spec, WindowLabeler{"test-v2", labeler.label});
  EXPECT_EQ(calls, 10);
  LabelUnit(d, 1, WindowSpec{.length = 10000, .stride = 4000}, labeler);
  EXPECT_EQ(calls, 16);
}

TEST(UnitLabelsTest, PassRateAndMedian) {
  UnitLabels l;
  l.raw_area_mv_ps = {5, 1, 3, 2};
  l.valid = {1, 0, 0, 1};
  EXPECT_DOUBLE_EQ(l.PassRate(), 0.5);
  EXPECT_DOUBLE_EQ(l.MedianRawArea(), 2.5);
  l.raw_area_mv_ps = {5, 1, 3};
  EXPECT_DOUBLE_EQ(l.MedianRawArea(), 3.0);
}

TEST(UnitLabelsTest, FlipRateCountsPairsThatFarApart) {
  UnitLabels l;
  l.offsets = {0, 1000, 2000, 3000, 4000};
  l.valid = {1, 1, 0, 0, 1};
  // Pairs 1000 apart: (1,1) (1,0) (0,0) (0,1): two of four differ.
  EXPECT_DOUBLE_EQ(*l.FlipRate(1000), 0.5);
  // 2000 apart: (1,0) (1,0) (0,1): all three differ.
  EXPECT_DOUBLE_EQ(*l.FlipRate(2000), 1.0);
  EXPECT_DOUBLE_EQ(*l.FlipRate(4000), 0.0);    // (1,1)
  EXPECT_FALSE(l.FlipRate(1500).has_value());  // the stride does not divide it
  EXPECT_FALSE(l.FlipRate(5000).has_value());  // past the last window
  EXPECT_DOUBLE_EQ(l.ChanceFlipRate(), 2.0 * 0.6 * 0.4);
}

}  // namespace
}  // namespace eqbench
