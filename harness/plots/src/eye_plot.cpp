// The eye picture (see eye_plot.hpp) and the folded-eye geometry the report's eye figure shares. Each panel: the window
// folded onto two UIs around its eye centre as a hit-density image, the mask under the traces (so a violation shows as
// traces over it), the maximal window's rectangle, axes with ticks, a colour bar and the eye's numbers.

#include "eqbench/plots/eye_plot.hpp"

#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/plots/eye_margins.hpp"

namespace eqbench::plots {
namespace {

struct Rgb {
  double red, green, blue;
};

constexpr Rgb FromHex(std::uint32_t hex) {
  return {((hex >> 16) & 0xFF) / 255.0, ((hex >> 8) & 0xFF) / 255.0, (hex & 0xFF) / 255.0};
}

// Left edge (ps from the eye centre) of a span of `columns` columns laid out around the centre
// column as the definition does: it starts floor((columns - 1) / 2) columns before it.
double SpanLeftPs(int columns, double column_width_ps) { return (-((columns - 1) / 2) - 0.5) * column_width_ps; }

constexpr Rgb kInk = FromHex(0x222222);
constexpr Rgb kMutedInk = FromHex(0x666666);
constexpr Rgb kGridLine = FromHex(0xE6E6E6);
constexpr Rgb kMaskFill = FromHex(kEyeMaskFillRgb);
constexpr Rgb kMaskEdge = FromHex(0xB03A2E);
constexpr Rgb kWindowEdge = FromHex(0xE07B00);
constexpr Rgb kPass = FromHex(0x1E8449);
constexpr Rgb kViolation = FromHex(kEyeViolationRgb);  // brighter than the mask's edge, so that it shows on it
constexpr double kViolationStripPx = 5.0;              // the strip outside the mask over a violating column
constexpr const char* kFont = "DejaVu Sans";
constexpr std::array<double, 2> kWindowDashes = {6.0, 3.0};

// The plot area within a panel, in pixels.
constexpr int kPlotLeft = 78;
constexpr int kPlotTop = 78;
constexpr int kPlotWidth = 520;
constexpr int kPlotHeight = 380;
constexpr int kColorbarLeft = kPlotLeft + kPlotWidth + 14;
constexpr int kColorbarWidth = 12;

// Viridis at nine stops: perceptually even, and its darkest end keeps rare hits visible on white.
Rgb DensityColour(double level) {
  static constexpr std::array<std::uint32_t, 9> kStops = {0x440154, 0x472D7B, 0x3B528B, 0x2C728E, 0x21918C,
                                                          0x28AE80, 0x5EC962, 0xADDC30, 0xFDE725};
  const double position = std::clamp(level, 0.0, 1.0) * (kStops.size() - 1);
  const auto below = std::min(static_cast<std::size_t>(position), kStops.size() - 2);
  const double above_weight = position - below;
  const Rgb a = FromHex(kStops[below]), b = FromHex(kStops[below + 1]);
  return {a.red + above_weight * (b.red - a.red), a.green + above_weight * (b.green - a.green),
          a.blue + above_weight * (b.blue - a.blue)};
}

// Time (ps from the eye centre, -UI..UI) and voltage (mV) to pixels of the panel.
struct Axes {
  double t_min_ps, t_max_ps, v_min_mv, v_max_mv;
  double X(double t_ps) const { return kPlotLeft + (t_ps - t_min_ps) / (t_max_ps - t_min_ps) * kPlotWidth; }
  double Y(double v_mv) const { return kPlotTop + (v_max_mv - v_mv) / (v_max_mv - v_min_mv) * kPlotHeight; }
};

Axes SharedAxes(std::span<const EyePanel> panels, double ui_ps) {
  std::vector<std::span<const float>> windows;
  for (const EyePanel& panel : panels) windows.push_back(panel.window_v);
  const auto [v_min_mv, v_max_mv] = SharedVoltageRangeMv(windows);
  return {-ui_ps, ui_ps, v_min_mv, v_max_mv};
}

void SetColour(cairo_t* cr, const Rgb& colour) { cairo_set_source_rgb(cr, colour.red, colour.green, colour.blue); }

// The density as an image over the plot area: transparent where nothing was hit, so that the mask
// below shows through; otherwise the colour of log(1 + hits) / log(1 + max hits).
void DrawDensity(cairo_t* cr, const EyeDensityGrid& density, std::uint32_t max_hits, double panel_left) {
  cairo_surface_t* image = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, kPlotWidth, kPlotHeight);
  const int stride = cairo_image_surface_get_stride(image);
  unsigned char* pixels = cairo_image_surface_get_data(image);
  const double log_max = std::log1p(max_hits);
  cairo_surface_flush(image);
  for (int y = 0; y < kPlotHeight; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(pixels + static_cast<std::ptrdiff_t>(y) * stride);
    for (int x = 0; x < kPlotWidth; ++x) {
      const std::uint32_t hits = density.hits[static_cast<std::size_t>(y) * kPlotWidth + x];
      if (hits == 0) {
        row[x] = 0;
        continue;
      }
      const Rgb colour = DensityColour(std::log1p(hits) / log_max);
      const auto channel = [](double value) { return static_cast<std::uint32_t>(std::lround(255.0 * value)); };
      row[x] = 0xFF000000U | channel(colour.red) << 16 | channel(colour.green) << 8 | channel(colour.blue);
    }
  }
  cairo_surface_mark_dirty(image);
  cairo_set_source_surface(cr, image, panel_left + kPlotLeft, kPlotTop);
  cairo_paint(cr);
  cairo_surface_destroy(image);
}

// A step of 1, 2 or 5 x 10^k giving about `target` intervals over `span`.
double NiceStep(double span, int target) {
  const double raw = span / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double multiple : {1.0, 2.0, 5.0}) {
    if (raw <= multiple * magnitude) return multiple * magnitude;
  }
  return 10.0 * magnitude;
}

void ShowText(cairo_t* cr, double x, double y, const std::string& text, double size, double align_x,
              cairo_font_weight_t weight = CAIRO_FONT_WEIGHT_NORMAL) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, weight);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  cairo_move_to(cr, x - align_x * extents.x_advance, y);
  cairo_show_text(cr, text.c_str());
}

// Calls at(value) for every tick of a 1-2-5 step over [low, high].
template <typename AtTick>
void ForEachTick(double low, double high, AtTick at) {
  const double step = NiceStep(high - low, 8);
  for (double value = std::ceil(low / step) * step; value <= high + 1e-9 * step; value += step) {
    at(std::abs(value) < 1e-9 * step ? 0.0 : value);
  }
}

double PixelCentre(double coordinate) { return std::round(coordinate) + 0.5; }

void DrawGrid(cairo_t* cr, const Axes& axes, double panel_left) {
  SetColour(cr, kGridLine);
  cairo_set_line_width(cr, 1.0);
  ForEachTick(axes.t_min_ps, axes.t_max_ps, [&](double t) {
    cairo_move_to(cr, PixelCentre(panel_left + axes.X(t)), kPlotTop);
    cairo_line_to(cr, PixelCentre(panel_left + axes.X(t)), kPlotTop + kPlotHeight);
  });
  ForEachTick(axes.v_min_mv, axes.v_max_mv, [&](double v) {
    cairo_move_to(cr, panel_left + kPlotLeft, PixelCentre(axes.Y(v)));
    cairo_line_to(cr, panel_left + kPlotLeft + kPlotWidth, PixelCentre(axes.Y(v)));
  });
  cairo_stroke(cr);
}

void DrawTicks(cairo_t* cr, const Axes& axes, double panel_left) {
  SetColour(cr, kInk);
  cairo_set_line_width(cr, 1.0);
  ForEachTick(axes.t_min_ps, axes.t_max_ps, [&](double t) {
    const double x = PixelCentre(panel_left + axes.X(t));
    cairo_move_to(cr, x, kPlotTop + kPlotHeight);
    cairo_line_to(cr, x, kPlotTop + kPlotHeight + 5);
    cairo_stroke(cr);
    ShowText(cr, x, kPlotTop + kPlotHeight + 19, fmt::format("{:g}", t), 11, 0.5);
  });
  ForEachTick(axes.v_min_mv, axes.v_max_mv, [&](double v) {
    const double y = PixelCentre(axes.Y(v));
    cairo_move_to(cr, panel_left + kPlotLeft - 5, y);
    cairo_line_to(cr, panel_left + kPlotLeft, y);
    cairo_stroke(cr);
    ShowText(cr, panel_left + kPlotLeft - 8, y + 4, fmt::format("{:g}", v), 11, 1.0);
  });
}

void DrawAxisLabels(cairo_t* cr, double panel_left) {
  SetColour(cr, kInk);
  ShowText(cr, panel_left + kPlotLeft + kPlotWidth / 2.0, kPlotTop + kPlotHeight + 42, "time from eye centre (ps)", 13,
           0.5);
  cairo_save(cr);
  cairo_translate(cr, panel_left + 24, kPlotTop + kPlotHeight / 2.0);
  cairo_rotate(cr, -M_PI / 2);
  ShowText(cr, 0, 0, "voltage (mV)", 13, 0.5);
  cairo_restore(cr);
  SetColour(cr, kInk);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, panel_left + kPlotLeft + 0.5, kPlotTop + 0.5, kPlotWidth - 1, kPlotHeight - 1);
  cairo_stroke(cr);
}

void DrawColourbar(cairo_t* cr, std::uint32_t max_hits, double panel_left) {
  const double left = panel_left + kColorbarLeft;
  for (int y = 0; y < kPlotHeight; ++y) {
    SetColour(cr, DensityColour(1.0 - (y + 0.5) / kPlotHeight));
    cairo_rectangle(cr, left, kPlotTop + y, kColorbarWidth, 1);
    cairo_fill(cr);
  }
  SetColour(cr, kInk);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, left + 0.5, kPlotTop + 0.5, kColorbarWidth - 1, kPlotHeight - 1);
  cairo_stroke(cr);
  ShowText(cr, left + kColorbarWidth + 4, kPlotTop + 9, fmt::format("{}", max_hits), 10, 0.0);
  ShowText(cr, left + kColorbarWidth + 4, kPlotTop + kPlotHeight, "1", 10, 0.0);
  cairo_save(cr);
  cairo_translate(cr, left + kColorbarWidth + 14, kPlotTop + kPlotHeight / 2.0);
  cairo_rotate(cr, -M_PI / 2);
  SetColour(cr, kMutedInk);
  ShowText(cr, 0, 0, "hits per pixel (log scale)", 10, 0.5);
  cairo_restore(cr);
}

// A rectangle of the eye's coordinates as a cairo path in the panel.
void EyeRectanglePath(cairo_t* cr, const EyeRectangle& r, const Axes& axes, double panel_left) {
  cairo_rectangle(cr, panel_left + axes.X(r.left_ps), axes.Y(r.top_mv), axes.X(r.right_ps) - axes.X(r.left_ps),
                  axes.Y(r.bottom_mv) - axes.Y(r.top_mv));
}

void DrawMaskFill(cairo_t* cr, const eye::EyeResult& eye, const eye::EyeOptions& options, const Axes& axes,
                  double panel_left) {
  SetColour(cr, kMaskFill);
  EyeRectanglePath(cr, MaskRectangle(eye, options), axes, panel_left);
  cairo_fill(cr);
}

void DrawOutlines(cairo_t* cr, const eye::EyeResult& eye, const eye::EyeOptions& options, const Axes& axes,
                  double panel_left) {
  SetColour(cr, kMaskEdge);
  cairo_set_line_width(cr, 1.5);
  EyeRectanglePath(cr, MaskRectangle(eye, options), axes, panel_left);
  cairo_stroke(cr);
  const std::optional<EyeRectangle> window = MaximalWindowRectangle(eye, options);
  if (!window) return;
  SetColour(cr, kWindowEdge);
  cairo_set_line_width(cr, 2.0);
  cairo_set_dash(cr, kWindowDashes.data(), kWindowDashes.size(), 0.0);
  EyeRectanglePath(cr, *window, axes, panel_left);
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0.0);
}

// Where the traces reach into the mask, a bar per column from the mask's edge to the traces: the
// columns that make the mask fail (the eye height is only the centre column's opening).
void DrawViolations(cairo_t* cr, const EyeMargins& margins, const eye::EyeOptions& options, const Axes& axes,
                    double panel_left) {
  const double w = options.ui_ps / margins.eye.n_columns, half_mv = 1e3 * options.mask_half_height_v;
  const double y_c = margins.eye.center_mv;
  SetColour(cr, kViolation);
  for (const ColumnOpening& column : margins.columns) {
    const double left = panel_left + axes.X(column.phase_ps - w / 2),
                 right = panel_left + axes.X(column.phase_ps + w / 2);
    // The reach into the mask, and a strip just outside the mask's edge so that a shallow reach shows.
    const auto mark = [&](double edge_mv, double traces_mv, double outward_px) {
      const double edge = axes.Y(edge_mv), traces = axes.Y(traces_mv);
      cairo_rectangle(cr, left, std::min(edge, traces), right - left, std::abs(traces - edge));
      cairo_rectangle(cr, left, outward_px < 0 ? edge + outward_px : edge, right - left, std::abs(outward_px));
      cairo_fill(cr);
    };
    if (column.upper_shortfall_mv > 0.0) mark(y_c + half_mv, y_c + column.upper_mv, -kViolationStripPx);
    if (column.lower_shortfall_mv > 0.0) mark(y_c - half_mv, y_c + column.lower_mv, kViolationStripPx);
  }
}

void DrawViolationNote(cairo_t* cr, const EyeMargins& margins, double panel_left) {
  if (margins.violating_columns == 0) return;
  SetColour(cr, kViolation);
  ShowText(cr, panel_left + kPlotLeft, 66,
           fmt::format("{} of {} mask columns hit, up to {:.1f} mV in", margins.violating_columns,
                       margins.eye.mask_columns, margins.worst_shortfall_mv),
           11, 0.0, CAIRO_FONT_WEIGHT_BOLD);
}

void DrawHeader(cairo_t* cr, const std::string& title, const eye::EyeResult& eye, double panel_left) {
  const double middle = panel_left + kPlotLeft + kPlotWidth / 2.0;
  SetColour(cr, kInk);
  ShowText(cr, middle, 28, title, 16, 0.5, CAIRO_FONT_WEIGHT_BOLD);
  const std::string numbers = eye.run_length == 0
                                  ? std::string("constant window: no eye   mask ")
                                  : fmt::format("area {:.0f} mV\u00b7ps   height {:.1f} mV   width {:.1f} ps   mask ",
                                                eye.window_area_mv_ps, eye.eye_height_mv, eye.eye_width_ps);
  const std::string verdict = eye.mask_pass ? "PASS" : "FAIL";
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 13);
  cairo_text_extents_t numbers_extents, verdict_extents;
  cairo_text_extents(cr, numbers.c_str(), &numbers_extents);
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_text_extents(cr, verdict.c_str(), &verdict_extents);
  const double left = middle - (numbers_extents.x_advance + verdict_extents.x_advance) / 2;
  SetColour(cr, kMutedInk);
  ShowText(cr, left, 50, numbers, 13, 0.0);
  SetColour(cr, eye.mask_pass ? kPass : kMaskEdge);
  ShowText(cr, left + numbers_extents.x_advance, 50, verdict, 13, 0.0, CAIRO_FONT_WEIGHT_BOLD);
}

void DrawLegend(cairo_t* cr, double panel_left) {
  const double y = 66;
  double x = panel_left + kPlotLeft + kPlotWidth;
  const auto entry = [&](const std::string& label, auto draw_swatch) {
    cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 11);
    cairo_text_extents_t extents;
    cairo_text_extents(cr, label.c_str(), &extents);
    x -= extents.x_advance;
    SetColour(cr, kMutedInk);
    ShowText(cr, x, y, label, 11, 0.0);
    x -= 24;
    draw_swatch(x);
    x -= 14;
  };
  entry("mask", [&](double at) {
    SetColour(cr, kMaskFill);
    cairo_rectangle(cr, at, y - 9, 18, 10);
    cairo_fill_preserve(cr);
    SetColour(cr, kMaskEdge);
    cairo_set_line_width(cr, 1.5);
    cairo_stroke(cr);
  });
  entry("maximal window", [&](double at) {
    SetColour(cr, kWindowEdge);
    cairo_set_line_width(cr, 2.0);
    cairo_set_dash(cr, kWindowDashes.data(), kWindowDashes.size(), 0.0);
    cairo_move_to(cr, at, y - 4);
    cairo_line_to(cr, at + 18, y - 4);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
  });
}

void DrawFootnote(cairo_t* cr, const eye::EyeResult& eye, const eye::EyeOptions& options, double panel_left) {
  SetColour(cr, kMutedInk);
  ShowText(cr, panel_left + kPlotLeft, kEyePanelHeightPx - 12,
           fmt::format("UI {:g} ps, samples every {:g} ps, grid {:g} ps, vref {:.1f} mV, mask {:g} ps \u00d7 {:g} mV",
                       options.ui_ps, options.dt_ps, options.resolution_ps, eye.vref_mv, options.mask_width_ps,
                       2000.0 * options.mask_half_height_v),
           10, 0.0);
}

struct AnalyzedPanel {
  EyeMargins margins;  // the eye and its openings
  EyeDensityGrid density;
};

void DrawPanel(cairo_t* cr, const EyePanel& panel, const AnalyzedPanel& analyzed, std::uint32_t max_hits,
               const eye::EyeOptions& options, const Axes& axes, double panel_left) {
  const eye::EyeResult& eye = analyzed.margins.eye;
  const bool has_eye = eye.run_length > 0;
  DrawGrid(cr, axes, panel_left);
  cairo_save(cr);
  cairo_rectangle(cr, panel_left + kPlotLeft, kPlotTop, kPlotWidth, kPlotHeight);
  cairo_clip(cr);
  if (has_eye) DrawMaskFill(cr, eye, options, axes, panel_left);
  DrawDensity(cr, analyzed.density, max_hits, panel_left);
  if (has_eye) DrawOutlines(cr, eye, options, axes, panel_left);
  DrawViolations(cr, analyzed.margins, options, axes, panel_left);
  cairo_restore(cr);
  DrawTicks(cr, axes, panel_left);
  DrawAxisLabels(cr, panel_left);
  DrawColourbar(cr, max_hits, panel_left);
  DrawHeader(cr, panel.title, eye, panel_left);
  DrawLegend(cr, panel_left);
  DrawViolationNote(cr, analyzed.margins, panel_left);
  DrawFootnote(cr, eye, options, panel_left);
}

cairo_status_t AppendToString(void* bytes, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(bytes)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

EyeDensityGrid FoldedEyeDensity(std::span<const float> window_v, const eye::EyeOptions& options, double center_ps,
                                double v_min_mv, double v_max_mv, int columns, int rows) {
  if (columns < 1 || rows < 1)
    throw std::invalid_argument(fmt::format("eye density grid of {} x {} cells", columns, rows));
  if (!(v_max_mv > v_min_mv))
    throw std::invalid_argument(fmt::format("eye density voltage range [{}, {}] mV", v_min_mv, v_max_mv));
  const double ui = options.ui_ps;
  EyeDensityGrid density{.t_min_ps = -ui,
                         .t_max_ps = ui,
                         .v_min_mv = v_min_mv,
                         .v_max_mv = v_max_mv,
                         .columns = columns,
                         .rows = rows,
                         .hits = std::vector<std::uint32_t>(static_cast<std::size_t>(columns) * rows, 0)};
  const double x_scale = columns / (2.0 * ui), y_scale = rows / (v_max_mv - v_min_mv);
  for (std::size_t i = 0; i + 1 < window_v.size(); ++i) {
    const double phase = std::fmod(static_cast<double>(i) * options.dt_ps - center_ps, ui);
    const double start_ps = phase < -ui / 2 ? phase + ui : phase >= ui / 2 ? phase - ui : phase;
    const double y0 = (v_max_mv - 1000.0 * window_v[i]) * y_scale, y1 = (v_max_mv - 1000.0 * window_v[i + 1]) * y_scale;
    for (const double shift_ps : {-ui, 0.0, ui}) {
      const double x0 = (start_ps + shift_ps + ui) * x_scale, x1 = (start_ps + shift_ps + options.dt_ps + ui) * x_scale;
      if (std::max(x0, x1) < 0.0 || std::min(x0, x1) >= columns) continue;
      const int steps = std::max(1, static_cast<int>(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))));
      for (int step = 0; step < steps; ++step) {  // the end point is the next segment's start
        const double along = static_cast<double>(step) / steps;
        const auto x = static_cast<int>(std::floor(x0 + along * (x1 - x0)));
        const auto y = static_cast<int>(std::floor(y0 + along * (y1 - y0)));
        if (x < 0 || x >= columns || y < 0 || y >= rows) continue;
        density.max_hits = std::max(density.max_hits, ++density.hits[static_cast<std::size_t>(y) * columns + x]);
      }
    }
  }
  return density;
}

std::pair<double, double> SharedVoltageRangeMv(std::span<const std::span<const float>> windows_v) {
  if (windows_v.empty() || windows_v[0].empty()) throw std::invalid_argument("no window to take a voltage range from");
  float low = windows_v[0][0], high = low;
  for (const std::span<const float> window : windows_v) {
    if (window.empty()) continue;
    const auto [window_low, window_high] = std::minmax_element(window.begin(), window.end());
    low = std::min(low, *window_low);
    high = std::max(high, *window_high);
  }
  const double margin_mv = std::max(10.0, 0.08 * 1000.0 * (high - low));
  return {1000.0 * low - margin_mv, 1000.0 * high + margin_mv};
}

EyeRectangle MaskRectangle(const eye::EyeResult& eye, const eye::EyeOptions& options) {
  const double w = options.ui_ps / eye.n_columns, left = SpanLeftPs(eye.mask_columns, w);
  const double half_mv = 1000.0 * options.mask_half_height_v;
  return {left, left + eye.mask_columns * w, eye.center_mv - half_mv, eye.center_mv + half_mv};
}

std::optional<EyeRectangle> MaximalWindowRectangle(const eye::EyeResult& eye, const eye::EyeOptions& options) {
  if (eye.run_length == 0) return std::nullopt;
  const double w = options.ui_ps / eye.n_columns, left = SpanLeftPs(eye.run_length, w);
  const double opening_mv = eye.window_area_mv_ps / (eye.run_length * w);
  return EyeRectangle{left, left + eye.run_length * w, eye.center_mv - opening_mv / 2, eye.center_mv + opening_mv / 2};
}

void WriteEyePng(const std::filesystem::path& png, std::span<const EyePanel> panels, const eye::EyeOptions& options) {
  if (panels.empty()) throw InputError(png.string(), "no eye panels to draw");
  cairo_surface_t* surface = cairo_image_surface_create(
      CAIRO_FORMAT_RGB24, kEyePanelWidthPx * static_cast<int>(panels.size()), kEyePanelHeightPx);
  cairo_t* cr = cairo_create(surface);
  std::string bytes;
  try {
    cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
    cairo_paint(cr);
    // Analyze every panel first: the voltage axis and the colour scale are shared.
    std::vector<AnalyzedPanel> analyzed;
    for (const EyePanel& panel : panels) {
      try {
        analyzed.push_back({MeasureEyeMargins(panel.window_v, options), {}});
      } catch (const std::invalid_argument& error) {
        throw InputError(png.string(), "panel \"" + panel.title + "\": " + error.what());
      }
    }
    const Axes axes = SharedAxes(panels, options.ui_ps);
    std::uint32_t max_hits = 1;
    for (std::size_t i = 0; i < panels.size(); ++i) {
      analyzed[i].density = FoldedEyeDensity(panels[i].window_v, options, analyzed[i].margins.eye.center_ps,
                                             axes.v_min_mv, axes.v_max_mv, kPlotWidth, kPlotHeight);
      max_hits = std::max(max_hits, analyzed[i].density.max_hits);
    }
    for (std::size_t i = 0; i < panels.size(); ++i) {
      DrawPanel(cr, panels[i], analyzed[i], max_hits, options, axes, static_cast<double>(i) * kEyePanelWidthPx);
    }
    cairo_surface_flush(surface);
    const cairo_status_t status = cairo_surface_write_to_png_stream(surface, AppendToString, &bytes);
    if (cairo_status(cr) != CAIRO_STATUS_SUCCESS || status != CAIRO_STATUS_SUCCESS) {
      throw InputError(png.string(),
                       std::string("cannot render the eye picture: ") +
                           cairo_status_to_string(status != CAIRO_STATUS_SUCCESS ? status : cairo_status(cr)));
    }
  } catch (...) {
    cairo_destroy(cr);
    cairo_surface_destroy(surface);
    throw;
  }
  cairo_destroy(cr);
  cairo_surface_destroy(surface);
  WriteFileAtomically(png, bytes);
}

}  // namespace eqbench::plots
