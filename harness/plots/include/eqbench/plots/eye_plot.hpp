// The eye picture: folded-eye density plots of one or more windows side by side (PNG, cairo).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "eqbench/eye/eye.hpp"

namespace eqbench::plots {

struct EyePanel {
  std::string title;                // e.g. "raw: unit 3, offset 1200"
  std::span<const float> window_v;  // the window in volts
};

// Size of one panel; a picture of P panels is P x kEyePanelWidthPx by kEyePanelHeightPx.
inline constexpr int kEyePanelWidthPx = 680;
inline constexpr int kEyePanelHeightPx = 540;
// Fill of the mask rectangle (0xRRGGBB). Traces are drawn over it, so a pixel inside the mask
// keeps this colour exactly when no trace crosses it.
inline constexpr std::uint32_t kEyeMaskFillRgb = 0xF4C2BC;
// Colour of the marks where the traces reach into the mask (and of the note saying how far).
inline constexpr std::uint32_t kEyeViolationRgb = 0xE8000B;

// The folded eye over two UIs around its centre as a grid of hit counts: each segment between two
// samples is walked in steps of at most one cell, at its phase from the eye centre and one UI to
// either side, so that every point of the folded eye shows at both of its places in the view.
// Cell (column c, row r) covers time t_min_ps + [c, c+1) (t_max_ps - t_min_ps) / columns (ps from
// the eye centre) and voltage v_max_mv - [r, r+1) (v_max_mv - v_min_mv) / rows (mV): row 0 is
// the top. The cairo picture and the report's gnuplot eye figure both draw this grid.
struct EyeDensityGrid {
  double t_min_ps = 0.0, t_max_ps = 0.0;  // -UI .. UI
  double v_min_mv = 0.0, v_max_mv = 0.0;
  int columns = 0, rows = 0;
  std::vector<std::uint32_t> hits;  // rows x columns, row-major
  std::uint32_t max_hits = 0;
};
// `center_ps` is EyeResult::center_ps of the window; throws std::invalid_argument for an empty grid
// or voltage range.
EyeDensityGrid FoldedEyeDensity(std::span<const float> window_v, const eye::EyeOptions& options, double center_ps,
                                double v_min_mv, double v_max_mv, int columns, int rows);

// The voltage range (mV) that shows every window with a margin: one range for all panels, so that
// raw and equalized eyes compare at a glance. Throws std::invalid_argument without windows.
std::pair<double, double> SharedVoltageRangeMv(std::span<const std::span<const float>> windows_v);

// A rectangle drawn over an eye, in ps from the eye centre and mV.
struct EyeRectangle {
  double left_ps = 0.0, right_ps = 0.0, bottom_mv = 0.0, top_mv = 0.0;
};
// The mask: its columns around the centre column, +-mask_half_height_v around the run's centre.
EyeRectangle MaskRectangle(const eye::EyeResult& eye, const eye::EyeOptions& options);
// The maximal window: the run's columns between max L and min U (opening = A / (run length x
// column width)); nothing for a window without an eye (run_length 0).
std::optional<EyeRectangle> MaximalWindowRectangle(const eye::EyeResult& eye, const eye::EyeOptions& options);

// One density plot per panel side by side, each the folded eye over two UIs (time axis in ps,
// relative to the eye centre; voltage in mV; log-scaled hit density), with the maximal window
// (the run's rectangle between max L and min U) and the mask rectangle drawn, and area, height,
// width and mask verdict written under the title. Where the traces reach into the mask, a red bar
// per column from the mask's edge to the traces, and a line says how many columns and by how much
// (eye_margins.hpp): the columns that fail the mask, which the centre column's height does not show. Writes atomically.
// Throws eqbench::InputError on failure (no panels, a window the eye refuses, a file that cannot be written).
void WriteEyePng(const std::filesystem::path& png, std::span<const EyePanel> panels, const eye::EyeOptions& options);

}  // namespace eqbench::plots
