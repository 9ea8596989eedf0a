// Parameters in physical units: a DFE tap in mV is the step the feedback subtracts from the window
// (measured on the equalized output), the identity CTLE is 0 dB, and the CTLE's map in dB and GHz.
#include "eqbench/equalizers/physical_params.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "eqbench/equalizers/equalizer.hpp"

namespace eqbench::equalizers {
namespace {

// A noisy NRZ window of 10,000 samples: bits of 156.25 ps, 30 ps linear edges, levels 0.5 V apart.
std::vector<float> NrzWindow() {
  std::mt19937 rng(11);
  std::vector<int> bits(kWindowSamples / 15 + 4);
  for (int& b : bits) b = static_cast<int>(rng() >> 31);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<float> window(kWindowSamples);
  for (std::size_t n = 0; n < window.size(); ++n) {
    const double t = n * kDefaultDtPs + 40.0, k = std::floor(t / kDdr5UiPs), into = t - k * kDdr5UiPs;
    const double now = bits[static_cast<std::size_t>(k)], before = bits[static_cast<std::size_t>(k) - 1];
    const double level = into < 30.0 ? before + (now - before) * into / 30.0 : now;
    window[n] = static_cast<float>(0.7 + 0.5 * level + noise(rng));
  }
  return window;
}

TEST(PhysicalParamsTest, TapInMillivoltsIsTheStepTheFeedbackSubtracts) {
  const std::vector<float> window = NrzWindow();
  for (const double t1 : {0.9, 0.25}) {
    SCOPED_TRACE(t1);
    const std::vector<double> params = {t1, 0.5, 0.5, 0.5};
    const std::vector<PhysicalParam> rows = PhysicalParams("dfe4", window, params);
    ASSERT_EQ(rows.size(), 4u);
    EXPECT_EQ(rows[0].name, "t1");
    EXPECT_EQ(rows[0].unit, "mV");
    EXPECT_DOUBLE_EQ(rows[0].normalized, t1);
    for (int i = 1; i < 4; ++i) EXPECT_EQ(rows[i].value, 0.0) << "t = 0.5 is no tap";
    // w_1 = (2 t_1 - 1) f_1 swing, f_1 = 0.30 and the swing of the window's own levels.
    EXPECT_NEAR(rows[0].value, (2 * t1 - 1) * 0.30 * 1e3 * eye::ComputeLevels(window).swing_v, 1e-9);

    Dfe4 dfe;
    std::vector<float> out(window.size());
    dfe.Apply(window, params, out);
    double step_mv = 0.0;
    for (std::size_t n = 0; n < window.size(); ++n) step_mv = std::max(step_mv, 1e3 * std::abs(out[n] - window[n]));
    EXPECT_NEAR(step_mv, std::abs(rows[0].value), 1e-3) << "y = x - w_1 b: every equalized sample moves by |w_1|";
  }
}

TEST(PhysicalParamsTest, CtleRowsComeFirstAndTheIdentityCtleKeepsTheDfeTaps) {
  const std::vector<float> window = NrzWindow();
  const std::vector<double> identity = {1.0, 0.3, 0.6, 0.0, 0.8, 0.6, 0.5, 0.4};
  const std::vector<PhysicalParam> rows = PhysicalParams("ctle-dfe4", window, identity);
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_EQ(rows[0].name, "G_dc");
  EXPECT_NEAR(rows[0].value, 0.0, 1e-12) << "G_dc = 1 is 0 dB";
  EXPECT_NEAR(rows[1].value, 0.2 * std::pow(10.0, 0.3), 1e-12) << "f_z = 0.2 GHz 10^p";
  EXPECT_NEAR(rows[2].value, 2.0 * std::pow(5.0, 0.6), 1e-12) << "f_p = 2 GHz 5^p";
  EXPECT_EQ(rows[3].value, 0.0);
  const std::vector<PhysicalParam> dfe_rows =
      PhysicalParams("dfe4", window, std::vector<double>(identity.begin() + 4, identity.end()));
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(rows[4 + i].value, dfe_rows[i].value, 1e-3) << rows[4 + i].name;

  // Full peaking at G_dc = 1 reaches the +6 dB bound of docs/physics.md §3.3.
  const std::vector<PhysicalParam> peaked =
      PhysicalParams("ctle-dfe4", window, std::vector<double>{1.0, 0.0, 0.0, 1.0, 0.5, 0.5, 0.5, 0.5});
  EXPECT_NE(peaked[3].meaning.find("+6.02 dB"), std::string::npos) << peaked[3].meaning;
}

TEST(PhysicalParamsTest, RefusesWhatTheEqualizerRefuses) {
  const std::vector<float> window = NrzWindow();
  EXPECT_THROW(PhysicalParams("ffe", window, std::vector<double>(4, 0.5)), std::invalid_argument);
  EXPECT_THROW(PhysicalParams("dfe4", window, std::vector<double>(3, 0.5)), std::invalid_argument);
  EXPECT_THROW(PhysicalParams("ctle-dfe4", window, std::vector<double>(8, 1.5)), std::invalid_argument);
  EXPECT_THROW(PhysicalParams("dfe4", std::span(window).first(10), std::vector<double>(4, 0.5)), std::invalid_argument);
}

}  // namespace
}  // namespace eqbench::equalizers
