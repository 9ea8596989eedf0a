// The eye picture: written atomically with the documented size, the mask drawn in its colour,
// and failures reported as InputError without leaving a file behind.

#include "eqbench/plots/eye_plot.hpp"

#include <cairo/cairo.h>  // eqbench_plots links cairo; its headers sit in the system include path
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "eqbench/datasets/input_error.hpp"

namespace eqbench::plots {
namespace {

namespace fs = std::filesystem;

// A clean, well-open NRZ eye (±250 mV, 30 ps ISI time constant, 4 mV noise): it passes the mask.
std::vector<float> OpenEyeWindow(unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution bit(0.5);
  std::normal_distribution<double> noise(0.0, 0.004);
  std::vector<float> v(4000);
  double level = 0.0, target = 0.25;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto ui_index = static_cast<std::size_t>(i * kDefaultDtPs / kDdr5UiPs);
    if (i == 0 || ui_index != static_cast<std::size_t>((i - 1) * kDefaultDtPs / kDdr5UiPs)) {
      target = bit(rng) ? 0.25 : -0.25;
    }
    level += (1.0 - std::exp(-kDefaultDtPs / 30.0)) * (target - level);
    v[i] = static_cast<float>(level + noise(rng));
  }
  return v;
}

fs::path FreshFolder(const std::string& name) {
  const fs::path folder = fs::temp_directory_path() / ("eqbench_eye_plot_" + name);
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

class DecodedPng {
 public:
  explicit DecodedPng(const fs::path& path) : surface_(cairo_image_surface_create_from_png(path.c_str())) {}
  ~DecodedPng() { cairo_surface_destroy(surface_); }
  DecodedPng(const DecodedPng&) = delete;
  DecodedPng& operator=(const DecodedPng&) = delete;

  bool ok() const { return cairo_surface_status(surface_) == CAIRO_STATUS_SUCCESS; }
  int width() const { return cairo_image_surface_get_width(surface_); }
  int height() const { return cairo_image_surface_get_height(surface_); }
  std::uint32_t Rgb(int x, int y) const {
    const unsigned char* row = cairo_image_surface_get_data(surface_) + y * cairo_image_surface_get_stride(surface_);
    return reinterpret_cast<const std::uint32_t*>(row)[x] & 0xFFFFFFU;
  }

 private:
  cairo_surface_t* surface_;
};

TEST(EyePlot, WritesTwoPanelsWithTheMaskInItsColour) {
  const fs::path png = FreshFolder("write") / "eye.png";
  const std::vector<float> raw = OpenEyeWindow(1), equalized = OpenEyeWindow(2);
  const EyePanel panels[] = {{"raw", raw}, {"equalized", equalized}};
  const eye::EyeOptions options;
  ASSERT_TRUE(eye::AnalyzeEye(raw, options).mask_pass);
  WriteEyePng(png, panels, options);

  const DecodedPng image(png);
  ASSERT_TRUE(image.ok());
  EXPECT_EQ(image.width(), 2 * kEyePanelWidthPx);
  EXPECT_EQ(image.height(), kEyePanelHeightPx);
  EXPECT_EQ(std::distance(fs::directory_iterator(png.parent_path()), fs::directory_iterator{}), 1);

  // The mask rectangle of the first panel: the rows holding a long run of mask-coloured pixels
  // (the legend swatch is shorter). Inside its bounding box every pixel has the mask colour,
  // since no trace of a passing eye crosses it.
  int left = image.width(), right = -1, top = image.height(), bottom = -1;
  for (int y = 0; y < image.height(); ++y) {
    int in_row = 0;
    for (int x = 0; x < kEyePanelWidthPx; ++x) in_row += image.Rgb(x, y) == kEyeMaskFillRgb ? 1 : 0;
    if (in_row < 30) continue;
    top = std::min(top, y), bottom = std::max(bottom, y);
    for (int x = 0; x < kEyePanelWidthPx; ++x) {
      if (image.Rgb(x, y) == kEyeMaskFillRgb) left = std::min(left, x), right = std::max(right, x);
    }
  }
  ASSERT_GE(right, left);
  ASSERT_GE(bottom, top);
  EXPECT_GT(bottom - top, 20);
  EXPECT_GT(right - left, 30);
  EXPECT_LT(right - left, kEyePanelWidthPx / 4);                                      // 35 ps of a two-UI axis
  EXPECT_NEAR((left + right) / 2.0, kEyePanelWidthPx / 2.0, kEyePanelWidthPx / 6.0);  // at the eye centre
  for (int y = top; y <= bottom; ++y) {
    for (int x = left; x <= right; ++x) ASSERT_EQ(image.Rgb(x, y), kEyeMaskFillRgb) << x << "," << y;
  }
  fs::remove_all(png.parent_path());
}

TEST(EyePlot, FailureToWriteThrowsAndLeavesNoFile) {
  const fs::path png = fs::temp_directory_path() / "eqbench_no_such_folder" / "sub" / "eye.png";
  fs::remove_all(png.parent_path().parent_path());
  const std::vector<float> raw = OpenEyeWindow(1);
  const EyePanel panel{"raw", raw};
  EXPECT_THROW(WriteEyePng(png, std::span(&panel, 1), {}), InputError);
  EXPECT_FALSE(fs::exists(png));
  EXPECT_FALSE(fs::exists(png.parent_path()));
}

TEST(EyePlot, RefusedInputThrowsInputErrorNamingThePanel) {
  const fs::path png = FreshFolder("refused") / "eye.png";
  EXPECT_THROW(WriteEyePng(png, {}, {}), InputError);
  const std::vector<float> too_short(20, 0.1F);
  const EyePanel panel{"short one", too_short};
  try {
    WriteEyePng(png, std::span(&panel, 1), {});
    ADD_FAILURE() << "a window shorter than two UIs was drawn";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("short one"), std::string::npos) << error.what();
  }
  EXPECT_FALSE(fs::exists(png));
  fs::remove_all(png.parent_path());
}

}  // namespace
}  // namespace eqbench::plots

namespace eqbench::plots {
namespace {

// Pixels of `rgb` in the panel's plot area.
int CountInPlot(const DecodedPng& image, int panel, std::uint32_t rgb) {
  int count = 0;
  for (int y = 78; y < 78 + 380; ++y)
    for (int x = panel * kEyePanelWidthPx + 78; x < panel * kEyePanelWidthPx + 78 + 520; ++x)
      count += image.Rgb(x, y) == rgb;
  return count;
}

TEST(EyePlot, MarksTheMaskColumnsTheTracesReachOnlyWhenTheMaskFails) {
  const fs::path png = FreshFolder("violations") / "eye.png";
  const std::vector<float> open = OpenEyeWindow(3);
  std::vector<float> shallow(open.size());  // +-35 mV: every mask column misses by about 5 mV
  std::transform(open.begin(), open.end(), shallow.begin(), [](float v) { return 0.14f * v; });
  const eye::EyeOptions options;
  ASSERT_TRUE(eye::AnalyzeEye(open, options).mask_pass);
  ASSERT_FALSE(eye::AnalyzeEye(shallow, options).mask_pass);
  const EyePanel panels[] = {{"open", open}, {"shallow", shallow}};
  WriteEyePng(png, panels, options);
  const DecodedPng image(png);
  ASSERT_TRUE(image.ok());
  EXPECT_EQ(CountInPlot(image, 0, kEyeViolationRgb), 0);
  EXPECT_GT(CountInPlot(image, 1, kEyeViolationRgb), 200) << "the shallow eye's mask columns are marked";
}

}  // namespace
}  // namespace eqbench::plots
