#include "eqbench/datasets/generator.hpp"
#include "eqbench/datasets/input_error.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <numbers>
#include <numeric>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/eye/eye_labeler.hpp"

namespace eqbench {
namespace {

GeneratorConfig SmallConfig() {
  GeneratorConfig config;
  config.mask_margin_probe = eye::MakeMaskMarginProbe({});
  config.samples_per_unit = 20000;
  config.seed = 7;
  return config;
}

TEST(GeneratorTest, SameSeedSameBytes) {
  const UnitRecord a = GenerateUnit(SmallConfig(), 3);
  const UnitRecord b = GenerateUnit(SmallConfig(), 3);
  ASSERT_EQ(a.d_o.size(), 20000u);
  ASSERT_EQ(a.d_i.size(), 20000u);
  EXPECT_EQ(0, std::memcmp(a.d_o.data(), b.d_o.data(), a.d_o.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(a.d_i.data(), b.d_i.data(), a.d_i.size() * sizeof(float)));
}

TEST(GeneratorTest, SeedAndUnitChangeTheRecord) {
  GeneratorConfig other = SmallConfig();
  other.seed = 8;
  const UnitRecord a = GenerateUnit(SmallConfig(), 3);
  EXPECT_NE(a.d_o, GenerateUnit(other, 3).d_o);
  EXPECT_NE(a.d_o, GenerateUnit(SmallConfig(), 4).d_o);
}

TEST(GeneratorTest, UnitDoesNotDependOnHowManyUnitsComeBefore) {
  GeneratorConfig four = SmallConfig();
  four.units = 4;
  const GeneratorConfig eight = SmallConfig();
  // Unit 2 is nominal in both; its draws depend only on (seed, unit).
  EXPECT_EQ(GenerateUnit(four, 2).d_o, GenerateUnit(eight, 2).d_o);
}

TEST(GeneratorTest, EveryUnitIsNominalUnlessShiftedUnitsAreAppended) {
  for (int unit = 1; unit <= 8; ++unit) EXPECT_EQ(CornerOfUnit(unit, 8), ProcessCorner::kNominal) << unit;
  EXPECT_EQ(CornerOfUnit(9, 8), ProcessCorner::kShifted);
  EXPECT_EQ(CornerOfUnit(10, 8), ProcessCorner::kShifted);
}

TEST(GeneratorTest, AppendedShiftedUnitsLeaveTheNominalUnitsBitIdentical) {
  GeneratorConfig plain = SmallConfig();
  plain.units = 3;
  GeneratorConfig with_corner = plain;
  with_corner.shifted_units = 2;
  ASSERT_EQ(with_corner.total_units(), 5);
  for (int unit = 1; unit <= 3; ++unit) {
    const UnitRecord a = GenerateUnit(plain, unit), b = GenerateUnit(with_corner, unit);
    EXPECT_EQ(a.d_o, b.d_o) << unit;
    EXPECT_EQ(a.d_i, b.d_i) << unit;
    EXPECT_EQ(b.corner, ProcessCorner::kNominal);
  }
  const UnitRecord shifted = GenerateUnit(with_corner, 4);
  EXPECT_EQ(shifted.corner, ProcessCorner::kShifted);
  EXPECT_THROW(GenerateUnit(plain, 4), InputError);  // only 3 units without the corner
}

TEST(GeneratorTest, ShiftedUnitsAreCountedInTheUnitLimit) {
  GeneratorConfig config = SmallConfig();
  config.units = 60;
  config.shifted_units = 5;
  std::string error;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_NE(error.find("--shifted-units"), std::string::npos) << error;
  config.shifted_units = -1;
  EXPECT_FALSE(config.IsValid(&error));
  config.shifted_units = 4;
  EXPECT_TRUE(config.IsValid(&error)) << error;
}

TEST(GeneratorTest, DrawsStayInsideTheirCornerRanges) {
  for (int unit = 1; unit <= 50; ++unit) {
    for (ProcessCorner corner : {ProcessCorner::kNominal, ProcessCorner::kShifted}) {
      const ChannelParams p = DrawChannelParams(11, unit, corner);
      for (const ChannelParamDistribution& d : ChannelParamDistributions()) {
        const bool shifted = corner == ProcessCorner::kShifted;
        EXPECT_GE(p.*d.field, shifted ? d.shifted_lo : d.nominal_lo) << d.name;
        EXPECT_LE(p.*d.field, shifted ? d.shifted_hi : d.nominal_hi) << d.name;
      }
    }
  }
}

TEST(GeneratorTest, LineLossAt3p2GHzIsAboutOneToFourDb) {
  double lowest = 1e9, highest = 0;
  for (int unit = 1; unit <= 200; ++unit) {
    for (ProcessCorner corner : {ProcessCorner::kNominal, ProcessCorner::kShifted}) {
      const double loss = DrawChannelParams(5, unit, corner).LineLossDb(3.2e9);
      lowest = std::min(lowest, loss);
      highest = std::max(highest, loss);
    }
  }
  EXPECT_GT(lowest, 0.9);
  EXPECT_LT(highest, 4.2);
  EXPECT_GT(highest - lowest, 1.0);  // the corners really differ
}

TEST(GeneratorTest, LineLossGrowsWithFrequencyAndLength) {
  ChannelParams p;
  EXPECT_LT(p.LineLossDb(1e9), p.LineLossDb(3.2e9));
  const double short_loss = p.LineLossDb(3.2e9);
  p.board_length_in *= 2;
  EXPECT_GT(p.LineLossDb(3.2e9), short_loss * 1.5);
  EXPECT_DOUBLE_EQ(p.LineLossDb(0.0), 0.0);
}

TEST(GeneratorTest, DcTransferIsTheTerminationDivider) {
  const ChannelParams p;
  // At DC the lines vanish: the source sees R_drv in series with ODT || non-target ODT.
  const double parallel = 1.0 / (1.0 / p.odt_ohm + 1.0 / p.nontarget_odt_ohm);
  const ChannelTransfer dc = EvaluateChannel(p, 0.0);
  EXPECT_NEAR(dc.receiver.real(), parallel / (parallel + p.driver_ohm), 1e-12);
  EXPECT_NEAR(dc.receiver.imag(), 0.0, 1e-12);
  EXPECT_NEAR(dc.driver_pin.real(), parallel / (parallel + p.driver_ohm), 1e-12);
}

TEST(GeneratorTest, ChannelIsCausalAndLowPass) {
  // Impulse response from the transfer function on a fine grid: the energy arriving before t = 0
  // (the last part of the circular IFFT record) must be negligible.
  const ChannelParams p;
  const int n = 4096;
  const double dt = 2e-12;
  std::vector<std::complex<double>> H(n / 2 + 1);
  for (int k = 0; k <= n / 2; ++k) H[k] = EvaluateChannel(p, k / (n * dt)).receiver;
  std::vector<double> h(n, 0.0);
  for (int t = 0; t < n; ++t) {
    double sum = 0.0;
    for (int k = 0; k <= n / 2; ++k) {
      const double w = (k == 0 || k == n / 2) ? 1.0 : 2.0;
      sum += w * (H[k] * std::polar(1.0, 2.0 * std::numbers::pi * k * t / n)).real();
    }
    h[t] = sum / n;
  }
  double before = 0.0, total = 0.0;
  for (int t = 0; t < n; ++t) {
    total += h[t] * h[t];
    if (t > 3 * n / 4) before += h[t] * h[t];
  }
  EXPECT_LT(before / total, 1e-4);
  EXPECT_LT(std::abs(EvaluateChannel(p, 6.4e9).receiver), std::abs(EvaluateChannel(p, 0.0).receiver));
}

TEST(GeneratorTest, ReceivedLevelsSitBetweenTheTerminationLevels) {
  const UnitRecord r = GenerateUnit(SmallConfig(), 1);
  const ChannelParams& p = r.params;
  const double parallel = 1.0 / (1.0 / p.odt_ohm + 1.0 / p.nontarget_odt_ohm);
  const double low = p.vddq_v - r.tx_swing_v * parallel / (parallel + p.driver_ohm);
  const double mean = std::accumulate(r.d_o.begin(), r.d_o.end(), 0.0) / r.d_o.size();
  // Random bits: the mean sits halfway between the DC levels (within noise and pattern luck).
  EXPECT_NEAR(mean, 0.5 * (low + p.vddq_v), 0.02);
  // The driver pin has the same DC levels (the lines have no DC loss in the model), so the same mean.
  const double pin_mean = std::accumulate(r.d_i.begin(), r.d_i.end(), 0.0) / r.d_i.size();
  EXPECT_NEAR(pin_mean, 0.5 * (low + p.vddq_v), 0.02);
  EXPECT_GT(p.vddq_v - low, 0.1);  // a real swing
}

TEST(GeneratorTest, TrainingPutsTheMedianMaskMarginOnTarget) {
  GeneratorConfig config = SmallConfig();
  config.samples_per_unit = 60000;
  const UnitRecord r = GenerateUnit(config, 2);
  ASSERT_GT(r.tx_swing_v, 0.1);
  ASSERT_LT(r.tx_swing_v, r.params.vddq_v);  // inside the driver's range, so the target is reachable
  // The training windows: 32 windows spread evenly over the record.
  std::vector<double> margins;
  for (int k = 0; k < 32; ++k) {
    const std::size_t offset = (r.d_o.size() - kWindowSamples) * k / 31;
    margins.push_back(config.mask_margin_probe(std::span<const float>(r.d_o).subspan(offset, kWindowSamples)));
  }
  std::nth_element(margins.begin(), margins.begin() + 16, margins.end());
  // float32 rounding of the stored record moves the margin by far less than 0.5 mV.
  EXPECT_NEAR(margins[16], r.params.trained_mask_margin_mv, 0.5);
}

TEST(GeneratorTest, DocsTableTheDistributionsTheCodeDraws) {
  std::ifstream in(std::string(EQBENCH_SOURCE_DIR) + "/docs/datasets.md");
  ASSERT_TRUE(in) << "docs/datasets.md missing";
  const std::string docs((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const ChannelParamDistribution& d : ChannelParamDistributions()) {
    const std::string row = fmt::format("| `{}` | {:g} – {:g} | {:g} – {:g} |", d.name, d.nominal_lo, d.nominal_hi,
                                        d.shifted_lo, d.shifted_hi);
    EXPECT_NE(docs.find(row), std::string::npos) << "docs/datasets.md lacks the row " << row;
  }
}

TEST(GeneratorTest, InvalidConfigsAreRefusedWithTheFlag) {
  GeneratorConfig c = SmallConfig();
  c.preset = "ddr4";
  try {
    GenerateUnit(c, 1);
    FAIL() << "accepted an unknown preset";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--preset"), std::string::npos) << e.what();
  }
  c = SmallConfig();
  c.units = 0;
  EXPECT_THROW(GenerateUnit(c, 1), InputError);
  c = SmallConfig();
  c.samples_per_unit = 10;
  EXPECT_THROW(GenerateUnit(c, 1), InputError);
  c = SmallConfig();
  c.mask_margin_probe = nullptr;
  EXPECT_THROW(GenerateUnit(c, 1), InputError);
  EXPECT_THROW(GenerateUnit(SmallConfig(), 9), InputError);
  EXPECT_THROW(GenerateUnit(SmallConfig(), 0), InputError);
}

TEST(GeneratorTest, ChannelFlagsAreCheckedAgainstTheUnitCount) {
  struct Case {
    std::function<void(GeneratorConfig&)> edit;
    std::string expected;
  };
  const Case cases[] = {
      {[](GeneratorConfig& c) { c.units_per_channel = 2; }, "--units-per-channel: needs --channel"},
      {[](GeneratorConfig& c) { c.through = ThroughPath::kSingleEnded; }, "--through: needs --channel"},
      {[](GeneratorConfig& c) {
         c.channel_files = {"a.s4p", "b.s4p"};
         c.units = 3;
       },
       "--units: 3 units do not match 2 channel files"},
      {[](GeneratorConfig& c) {
         c.channel_files = {"a.s4p"};
         c.units = 1;
         c.shifted_units = 1;
       },
       "--shifted-units: the shifted corner"},
      {[](GeneratorConfig& c) {
         c.channel_files = {"a.s4p", "b.s4p"};
         c.units_per_channel = 33;
         c.units = 66;
       },
       "--units-per-channel: must be between 1 and 32 for 2 channel files"},
  };
  for (const Case& c : cases) {
    GeneratorConfig config = SmallConfig();
    c.edit(config);
    std::string error;
    EXPECT_FALSE(config.IsValid(&error)) << c.expected;
    EXPECT_NE(error.find(c.expected), std::string::npos) << error;
  }
  GeneratorConfig config = SmallConfig();
  config.channel_files = {"a.s4p", "b.s4p"};
  config.units_per_channel = 2;
  config.units = 4;
  std::string error;
  EXPECT_TRUE(config.IsValid(&error)) << error;
  EXPECT_EQ(*config.ChannelOfUnit(1), "a.s4p");
  EXPECT_EQ(*config.ChannelOfUnit(2), "a.s4p");
  EXPECT_EQ(*config.ChannelOfUnit(3), "b.s4p");
  EXPECT_EQ(*config.ChannelOfUnit(4), "b.s4p");
  EXPECT_EQ(config.ChannelOfUnit(5), nullptr);
  EXPECT_EQ(SmallConfig().ChannelOfUnit(1), nullptr);
}

// The shared real channels (read in place; skipped when absent).
const std::filesystem::path kChannels = std::filesystem::path(EQBENCH_SHARED_DIR) / "channels";

TEST(GeneratorTest, SeveralChannelsGiveUnitsOnEachWithTheirOwnDraws) {
  if (!std::filesystem::exists(kChannels)) GTEST_SKIP() << kChannels << " is absent";
  GeneratorConfig config = SmallConfig();
  config.channel_files = {kChannels / "DPO_4in_Meg7_THRU.s4p", kChannels / "peters_01_0605_T20_thru.s4p"};
  config.units_per_channel = 2;
  config.units = 4;
  std::vector<UnitRecord> units;
  for (int unit = 1; unit <= 4; ++unit) units.push_back(GenerateUnit(config, unit));
  EXPECT_EQ(units[0].channel_source, "DPO_4in_Meg7_THRU.s4p");
  EXPECT_EQ(units[1].channel_source, "DPO_4in_Meg7_THRU.s4p");
  EXPECT_EQ(units[2].channel_source, "peters_01_0605_T20_thru.s4p");
  EXPECT_EQ(units[3].channel_source, "peters_01_0605_T20_thru.s4p");
  EXPECT_EQ(units[0].channel, units[1].channel) << "one file, one checksum, through and loss";
  EXPECT_NE(units[0].channel.sha256, units[2].channel.sha256);
  EXPECT_EQ(units[0].channel.through, "differential");
  // The channels README: about 2.7 and 14.9 dB of Sdd21 near 3.2 GHz.
  EXPECT_NEAR(*units[0].channel.loss_db, 2.7, 0.5);
  EXPECT_NEAR(*units[2].channel.loss_db, 14.9, 0.5);
  // Two units on one channel: other patterns, noise and transmitter draws.
  EXPECT_NE(units[0].d_o, units[1].d_o);
  EXPECT_NE(units[0].params.edge_ps, units[1].params.edge_ps);
  // A unit is the same whether or not other channels come before it.
  GeneratorConfig alone = SmallConfig();
  alone.channel_files = {kChannels / "DPO_4in_Meg7_THRU.s4p"};
  alone.units_per_channel = 2;
  alone.units = 2;
  EXPECT_EQ(GenerateUnit(alone, 2).d_o, units[1].d_o);
}

TEST(GeneratorTest, TheThroughOptionChoosesSingleEndedOrDifferential) {
  if (!std::filesystem::exists(kChannels)) GTEST_SKIP() << kChannels << " is absent";
  GeneratorConfig config = SmallConfig();
  config.channel_files = {kChannels / "peters_01_0605_B12_thru.s4p"};
  config.units = 1;
  const UnitRecord automatic = GenerateUnit(config, 1);
  config.through = ThroughPath::kDifferential;
  const UnitRecord differential = GenerateUnit(config, 1);
  config.through = ThroughPath::kSingleEnded;
  const UnitRecord single = GenerateUnit(config, 1);
  EXPECT_EQ(automatic.channel.through, "differential") << "auto: Sdd21 of a 4-port";
  EXPECT_EQ(automatic.d_o, differential.d_o);
  EXPECT_EQ(single.channel.through, "single-ended");
  // The channels README: about 12.1 dB single-ended against 9.8 dB Sdd21 at 3.2 GHz.
  EXPECT_NEAR(*single.channel.loss_db, 12.1, 0.5);
  EXPECT_NEAR(*differential.channel.loss_db, 9.8, 0.5);
  EXPECT_NE(single.d_o, differential.d_o);
}

}  // namespace
}  // namespace eqbench
