// Calibration of the default ddr5-6400 preset (seed 1, 8 units, 310,000 samples each), the
// figures docs/datasets.md tables: labels are not all one class in any unit, equalization matters
// in every unit, and the CTLE helps where the loss is highest.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "eqbench/datasets/generator.hpp"
#include "eqbench/equalizers/grid_search.hpp"
#include "eqbench/eye/eye_labeler.hpp"

namespace eqbench {
namespace {

constexpr std::size_t kLabelStride = 1000;  // ~300 windows per unit for the pass rate
constexpr int kSearchWindows = 9;           // windows per unit searched with the DFE grid
constexpr int kDfeLevels = 5;               // {0, .25, .5, .75, 1} per tap: 625 points
constexpr int kCtleWindows = 3;             // windows of the lossiest unit searched with CTLE+DFE
constexpr int kCtleDfeLevels = 3;           // 3^8 = 6561 points

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::span<const float> WindowAt(const UnitRecord& r, int k, int of) {
  const std::size_t offset =
      (r.d_o.size() - kWindowSamples) * static_cast<std::size_t>(k) / static_cast<std::size_t>(of - 1);
  return std::span<const float>(r.d_o).subspan(offset, kWindowSamples);
}

class CalibrationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    GeneratorConfig config;  // the defaults of `eqbench data generate`
    config.mask_margin_probe = eye::MakeMaskMarginProbe({});
    units_ = new std::vector<UnitRecord>();
    for (int unit = 1; unit <= config.units; ++unit) units_->push_back(GenerateUnit(config, unit));
  }
  static void TearDownTestSuite() { delete units_; }
  static std::vector<UnitRecord>* units_;
};
std::vector<UnitRecord>* CalibrationTest::units_ = nullptr;

TEST_F(CalibrationTest, RawMaskPassRateIsBetween20And80PercentInEveryUnit) {
  eye::EyeAnalyzer analyzer;
  std::printf("unit corner  loss@3.2GHz  swing   pass rate\n");
  for (const UnitRecord& r : *units_) {
    int pass = 0, windows = 0;
    for (std::size_t offset = 0; offset + kWindowSamples <= r.d_o.size(); offset += kLabelStride, ++windows)
      pass += analyzer.Analyze(std::span<const float>(r.d_o).subspan(offset, kWindowSamples)).mask_pass ? 1 : 0;
    const double rate = static_cast<double>(pass) / windows;
    std::printf("%4d %-7s %8.2f dB  %.3f V  %5.1f%% of %d\n", r.unit, CornerName(r.corner), r.params.LineLossDb(3.2e9),
                r.tx_swing_v, 100.0 * rate, windows);
    EXPECT_GE(rate, 0.20) << "unit " << r.unit;
    EXPECT_LE(rate, 0.80) << "unit " << r.unit;
  }
}

TEST_F(CalibrationTest, BestGridDfeRaisesTheMedianAreaOfEveryUnitBy15Percent) {
  eye::EyeAnalyzer analyzer;
  auto dfe = equalizers::MakeEqualizer("dfe4");
  std::printf("unit  median raw area  median best-DFE area  gain\n");
  for (const UnitRecord& r : *units_) {
    std::vector<double> raw, equalized;
    for (int k = 0; k < kSearchWindows; ++k) {
      const auto window = WindowAt(r, k, kSearchWindows);
      raw.push_back(analyzer.Analyze(window).window_area_mv_ps);
      equalized.push_back(equalizers::CoarseGridSearch(*dfe, window, kDfeLevels, analyzer).area_mv_ps);
    }
    const double gain = Median(equalized) / Median(raw) - 1.0;
    std::printf("%4d  %10.0f mV.ps  %14.0f mV.ps  %+5.0f%%\n", r.unit, Median(raw), Median(equalized), 100.0 * gain);
    EXPECT_GE(gain, 0.15) << "unit " << r.unit;
  }
}

TEST_F(CalibrationTest, CtleDfeBeatsDfeOnTheLossiestUnit) {
  const auto lossiest = std::max_element(units_->begin(), units_->end(), [](const UnitRecord& a, const UnitRecord& b) {
    return a.params.LineLossDb(3.2e9) < b.params.LineLossDb(3.2e9);
  });
  eye::EyeAnalyzer analyzer;
  auto dfe = equalizers::MakeEqualizer("dfe4");
  auto ctle_dfe = equalizers::MakeEqualizer("ctle-dfe4");
  std::vector<double> dfe_areas, ctle_areas;
  for (int k = 0; k < kCtleWindows; ++k) {
    const auto window = WindowAt(*lossiest, k, kCtleWindows);
    dfe_areas.push_back(equalizers::CoarseGridSearch(*dfe, window, kCtleDfeLevels, analyzer).area_mv_ps);
    ctle_areas.push_back(equalizers::CoarseGridSearch(*ctle_dfe, window, kCtleDfeLevels, analyzer).area_mv_ps);
  }
  std::printf("lossiest unit %d: median DFE area %.0f, CTLE+DFE %.0f mV.ps (grids of %d levels)\n", lossiest->unit,
              Median(dfe_areas), Median(ctle_areas), kCtleDfeLevels);
  // The CTLE grid holds the identity CTLE (G_dc = 1, G_p = 0), so "at least as well" is implied
  // by inclusion; ask for what the CTLE is there for: a clear gain where the loss is highest.
  EXPECT_GE(Median(ctle_areas), 1.10 * Median(dfe_areas));
}

}  // namespace
}  // namespace eqbench
