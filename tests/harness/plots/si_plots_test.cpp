// The signal-integrity figures (si_plots.hpp, eye_margins.hpp): the bathtub's numbers on an analytic
// eye (known openings at known phases and levels, the mask's violations and their depth), the
// channel figure's insertion loss against the loss computed elsewhere, and the files they write.
#include "eqbench/plots/si_plots.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "eqbench/datasets/generator.hpp"
#include "eqbench/datasets/touchstone.hpp"
#include "eqbench/plots/eye_margins.hpp"
#include "eqbench/plots/eye_plot.hpp"

namespace eqbench::plots {
namespace {

namespace fs = std::filesystem;

constexpr double kUiPs = 160.0;   // 160 columns of 1 ps
constexpr double kEdgePs = 20.0;  // linear edges centred on the bit boundaries (AnalyticEye's default)

eye::EyeOptions AnalyticOptions() {
  eye::EyeOptions options;
  options.dt_ps = 1.0;
  options.ui_ps = kUiPs;
  return options;
}

// Random NRZ of +-amplitude around `middle_v`, sampled every 1 ps, with linear edges: in an edge
// column at time tau from the bit boundary the traces cross at +-amplitude 2|tau| / t_e.
std::vector<float> AnalyticEye(double amplitude_v, double edge_ps = kEdgePs, double middle_v = 0.8,
                               std::size_t samples = 20000) {
  std::mt19937 rng(5);
  std::vector<double> bits(samples / static_cast<std::size_t>(kUiPs) + 3);
  for (double& bit : bits) bit = (rng() >> 31) != 0 ? 1.0 : -1.0;
  std::vector<float> window(samples);
  for (std::size_t n = 0; n < samples; ++n) {
    const double t = static_cast<double>(n) + 0.5 * kUiPs;  // bit k spans [k UI, (k+1) UI)
    const auto k = static_cast<std::size_t>(t / kUiPs);
    const double into = t - static_cast<double>(k) * kUiPs;
    double level = bits[k];
    if (into < edge_ps / 2) level = bits[k - 1] + (bits[k] - bits[k - 1]) * (0.5 + into / edge_ps);
    if (into > kUiPs - edge_ps / 2) level = bits[k] + (bits[k + 1] - bits[k]) * (into - kUiPs + edge_ps / 2) / edge_ps;
    window[n] = static_cast<float>(middle_v + amplitude_v * level);
  }
  return window;
}

const ColumnOpening& AtPhase(const EyeMargins& m, double phase_ps) {
  return *std::min_element(m.columns.begin(), m.columns.end(), [&](const ColumnOpening& a, const ColumnOpening& b) {
    return std::abs(a.phase_ps - phase_ps) < std::abs(b.phase_ps - phase_ps);
  });
}

const LevelOpening& AtLevel(const EyeMargins& m, double level_mv) {
  return *std::min_element(m.levels.begin(), m.levels.end(), [&](const LevelOpening& a, const LevelOpening& b) {
    return std::abs(a.level_mv - level_mv) < std::abs(b.level_mv - level_mv);
  });
}

TEST(EyeMarginsTest, AnalyticEyeHasItsOpeningAtKnownPhasesAndLevels) {
  const EyeMargins m = MeasureEyeMargins(AnalyticEye(0.1), AnalyticOptions());
  ASSERT_EQ(m.columns.size(), 160u);
  EXPECT_TRUE(m.eye.mask_pass);
  EXPECT_EQ(m.violating_columns, 0);
  EXPECT_NEAR(m.eye.center_mv, 800.0, 0.5);
  // Flat between the edges: +-100 mV from the eye centre.
  for (const double phase : {0.0, -40.0, 60.0}) {
    SCOPED_TRACE(phase);
    EXPECT_NEAR(AtPhase(m, phase).upper_mv, 100.0, 0.5);
    EXPECT_NEAR(AtPhase(m, phase).lower_mv, -100.0, 0.5);
  }
  // In the edge: |tau| = UI/2 - |phase| from the crossing, the opening is +-100 mV 2|tau| / t_e.
  for (const double phase : {75.0, -75.0, 72.0}) {
    SCOPED_TRACE(phase);
    const ColumnOpening& c = AtPhase(m, phase);
    const double expected_mv = 100.0 * 2.0 * (kUiPs / 2 - std::abs(c.phase_ps)) / kEdgePs;
    EXPECT_NEAR(c.upper_mv, expected_mv, 6.0);
    EXPECT_NEAR(c.lower_mv, -expected_mv, 6.0);
  }
  // The mask's 35 columns around the centre, as MaskRectangle lays them out.
  int mask_columns = 0;
  for (const ColumnOpening& c : m.columns) mask_columns += c.in_mask ? 1 : 0;
  EXPECT_EQ(mask_columns, m.eye.mask_columns);
  const EyeRectangle mask = MaskRectangle(m.eye, AnalyticOptions());
  for (const ColumnOpening& c : m.columns)
    EXPECT_EQ(c.in_mask, c.phase_ps > mask.left_ps && c.phase_ps < mask.right_ps) << c.phase_ps;

  // Horizontal: open where 100 mV 2 |tau| / t_e > |y|: the centred width is UI - |y| t_e / 100 mV.
  for (const double level : {0.0, 50.0, -50.0, 90.0}) {
    SCOPED_TRACE(level);
    const LevelOpening& l = AtLevel(m, level);
    EXPECT_NEAR(l.centred_width_ps, kUiPs - std::abs(level) * kEdgePs / 100.0, 3.0);
    EXPECT_LE(l.centred_width_ps, l.width_ps + 1e-9);
    EXPECT_EQ(l.in_mask, std::abs(level) <= 40.0);
    EXPECT_FALSE(l.violates());
  }
  EXPECT_EQ(AtLevel(m, 101.0).width_ps, 0.0) << "above the upper level nothing is open";
}

TEST(EyeMarginsTest, ViolationsAreTheMaskColumnsAndLevelsTheTracesReach) {
  // +-35 mV: every mask column misses the +-40 mV mask by 5 mV on both sides, at every level.
  const EyeMargins low = MeasureEyeMargins(AnalyticEye(0.035), AnalyticOptions());
  EXPECT_FALSE(low.eye.mask_pass);
  EXPECT_EQ(low.violating_columns, low.eye.mask_columns);
  EXPECT_NEAR(low.worst_shortfall_mv, 5.0, 0.5);
  for (const ColumnOpening& c : low.columns) {
    EXPECT_EQ(c.violates, c.in_mask);
    if (c.in_mask) {
      EXPECT_NEAR(c.upper_shortfall_mv, 5.0, 0.5);
    }
    if (c.in_mask) {
      EXPECT_NEAR(c.lower_shortfall_mv, 5.0, 0.5);
    }
  }
  EXPECT_TRUE(AtLevel(low, 38.0).violates()) << "above the traces";
  EXPECT_FALSE(AtLevel(low, 0.0).violates());

  // The case: a centre column open by 90 mV (more than the mask's 80) that fails anyway.
  // With 150 ps edges on a 160 ps UI the flat top is 10 ps wide and the opening falls to
  // +-45 mV 2 (UI/2 - |p|) / t_e beside it, below the mask's 40 mV for |p| > 13.3 ps: the mask's
  // outer columns 14..17 ps on both sides fail, the outermost by 45 (63/75) - 40 = 2.2 mV.
  const EyeMargins slow = MeasureEyeMargins(AnalyticEye(0.045, 150.0), AnalyticOptions());
  EXPECT_NEAR(slow.eye.eye_height_mv, 90.0, 0.5);
  EXPECT_FALSE(slow.eye.mask_pass);
  EXPECT_EQ(slow.violating_columns, 8);
  EXPECT_NEAR(slow.worst_shortfall_mv, 2.2, 0.4);
  EXPECT_NEAR(std::abs(slow.worst_phase_ps), 17.0, 0.5);
  for (const ColumnOpening& c : slow.columns)
    EXPECT_EQ(c.violates, c.in_mask && std::abs(c.phase_ps) >= 13.5) << c.phase_ps;
  // At a level of 39 mV the centred aperture is 2 (80 - 39 x 150 / 90) = 30 ps: the mask does not fit.
  EXPECT_NEAR(AtLevel(slow, 39.0).centred_width_ps, 30.0, 2.5);
  EXPECT_TRUE(AtLevel(slow, 39.0).violates());
  EXPECT_TRUE(AtLevel(slow, -39.0).violates());
  EXPECT_FALSE(AtLevel(slow, 30.0).violates()) << "at 30 mV every mask column is open";
}

TEST(EyeMarginsTest, ViolationsAgreeWithTheMaskTestOnNoisyWindows) {
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<float> window = AnalyticEye(0.03 + 0.0005 * trial);
    const double sigma_v = 0.001 * (1 + trial % 5);
    for (float& v : window) v += static_cast<float>(sigma_v * noise(rng));
    const EyeMargins m = MeasureEyeMargins(window, AnalyticOptions());
    EXPECT_EQ(m.violating_columns == 0, m.eye.mask_pass) << trial;
    EXPECT_EQ(m.violating_columns > 0, m.eye.mask_margin_mv < 40.0) << trial;
    if (!m.eye.mask_pass) {
      EXPECT_NEAR(m.worst_shortfall_mv, 40.0 - m.eye.mask_margin_mv, 1e-6) << trial;
    }
  }
}

TEST(ChannelCurvesTest, InsertionLossAtNyquistIsTheLossComputedElsewhere) {
  const ChannelParams p = DrawChannelParams(4, 2, ProcessCorner::kNominal);
  const ChannelCurves curves = MeasureChannel(UnitChannel(p), 0.5, 156.25);
  EXPECT_DOUBLE_EQ(curves.nyquist_hz, 3.2e9);
  EXPECT_DOUBLE_EQ(curves.s21_db_at_nyquist, -p.LineLossDb(3.2e9));
  EXPECT_NEAR(curves.s21_db[320], -p.LineLossDb(3.2e9), 1e-9) << "the curve's point at 3.2 GHz";
  EXPECT_DOUBLE_EQ(curves.path_db.front(), 0.0);
  EXPECT_NEAR(curves.freq_hz.back(), 20e9, 1.0);
  EXPECT_EQ(curves.freq_hz.size(), curves.path_db.size());
}

TEST(ChannelCurvesTest, SharedTouchstoneThroughAtNyquistIsTheFilesSdd21) {
  const fs::path file = fs::path(EQBENCH_SHARED_DIR) / "channels" / "DPO_4in_Meg7_THRU.s4p";
  if (!fs::exists(file)) GTEST_SKIP() << file << " is absent";
  const ChannelCurves curves = MeasureChannel(UnitChannel(ChannelParams{}, file), 0.5, 156.25);
  const TouchstoneData data = ReadTouchstone(file);
  const auto sdd21 = ThroughResponse(data, ThroughPath::kDifferential);
  const auto k =
      static_cast<std::size_t>(std::find(data.freq_hz.begin(), data.freq_hz.end(), 3.2e9) - data.freq_hz.begin());
  EXPECT_NEAR(curves.s21_db_at_nyquist, 20.0 * std::log10(std::abs(sdd21[k])), 1e-9);
  EXPECT_NEAR(curves.s21_db_at_nyquist, -2.69, 0.01) << "docs/physics.md §2.2";
  EXPECT_TRUE(curves.path_db.empty());
  EXPECT_DOUBLE_EQ(curves.freq_hz.back(), 20e9);
  // The pulse crosses the 4-inch link in about 1.9 ns and arrives at half the drive's area.
  EXPECT_NEAR(curves.pulse.peak_ps, 1900.0 + 100.0, 200.0);
}

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("eqbench-si-plots-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(dir);
  return dir;
}

SiPlots TwoFigures() {
  const ChannelParams p = DrawChannelParams(4, 1, ProcessCorner::kNominal);
  SiPlots plots{.source = "/nowhere/dataset",
                .command = "si_plots_test",
                .heading = "test",
                .channels = {},
                .skipped = {{"channel_unit2", "a capture"}},
                .bathtub = BathtubPlot{.title = "an analytic eye",
                                       .curves = {{"narrow", AnalyticEye(0.035)}, {"wide", AnalyticEye(0.1)}},
                                       .options = AnalyticOptions()}};
  plots.channels.push_back(
      {.unit = 1, .description = "nominal", .channel = UnitChannel(p), .swing_v = 0.5, .ui_ps = 156.25});
  return plots;
}

TEST(SiPlotsTest, WritesScriptsAndDataAndSaysWhatItCouldNotDraw) {
  const fs::path dir = FreshDir("no-gnuplot");
  ReportPlotOptions options;
  options.gnuplot = "/nonexistent/gnuplot";
  const ReportPlots written = WriteSiPlots(TwoFigures(), dir, options);
  EXPECT_TRUE(written.plots.empty());
  ASSERT_EQ(written.skipped.size(), 3u);  // the capture, then both figures without gnuplot
  EXPECT_EQ(written.skipped[0].name, "channel_unit1");
  for (const char* file : {"channel_unit1.gp", "channel_unit1_pulse.dat", "channel_unit1_cursors.dat",
                           "channel_unit1_loss.dat", "bathtub.gp", "bathtub_0_columns.dat", "bathtub_0_violations.dat",
                           "bathtub_0_failing_levels.dat", "bathtub_1_levels.dat", "index.md"})
    EXPECT_TRUE(fs::exists(dir / file)) << file;
  EXPECT_FALSE(fs::exists(dir / "bathtub_1_violations.dat")) << "the wide eye passes";
  // Again with only the wide eye: the narrow one's violations of the first call do not stay behind.
  SiPlots wide_only = TwoFigures();
  wide_only.bathtub->curves.erase(wide_only.bathtub->curves.begin());
  WriteSiPlots(wide_only, dir, options);
  EXPECT_TRUE(fs::exists(dir / "bathtub_0_columns.dat"));
  EXPECT_FALSE(fs::exists(dir / "bathtub_0_violations.dat"));
  EXPECT_FALSE(fs::exists(dir / "bathtub_1_columns.dat"));
  fs::remove_all(dir);
}

TEST(SiPlotsTest, GnuplotDrawsBothFigures) {
  if (access("/usr/bin/gnuplot", X_OK) != 0) GTEST_SKIP() << "no gnuplot";
  const fs::path dir = FreshDir("gnuplot");
  const ReportPlots written = WriteSiPlots(TwoFigures(), dir);
  ASSERT_EQ(written.plots.size(), 2u) << (written.skipped.size() > 1 ? written.skipped[1].reason : "");
  for (const PlotFile& plot : written.plots) {
    EXPECT_GT(fs::file_size(plot.png), 10000u) << plot.name;
    EXPECT_TRUE(fs::exists(plot.svg)) << plot.name;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace eqbench::plots
