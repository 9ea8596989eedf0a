#include "eqbench/eye/eye_labeler.hpp"

#include <memory>

#include <fmt/format.h>

namespace eqbench::eye {

namespace {
// Bump when the definition in docs/physics.md §4 changes: it invalidates cached labels.
constexpr int kEyeDefinitionVersion = 1;
}  // namespace

WindowLabeler MakeEyeLabeler(const EyeOptions& options) {
  auto analyzer = std::make_shared<EyeAnalyzer>(options);
  const std::string vref = options.vref_v ? fmt::format("{:g}", *options.vref_v * 1e3) : std::string("auto");
  return {
      fmt::format("eye{}-dt{:g}-ui{:g}-r{:g}-vref{}-mask{:g}x{:g}", kEyeDefinitionVersion, options.dt_ps, options.ui_ps,
                  options.resolution_ps, vref, options.mask_width_ps, 2e3 * options.mask_half_height_v),
      [analyzer](std::span<const float> window) {
        const EyeResult r = analyzer->Analyze(window);
        return WindowLabel{static_cast<float>(r.window_area_mv_ps), r.mask_pass};
      }};
}

MaskMarginProbe MakeMaskMarginProbe(const EyeOptions& options) {
  auto analyzer = std::make_shared<EyeAnalyzer>(options);
  return [analyzer](std::span<const float> window) { return analyzer->Analyze(window).mask_margin_mv; };
}

}  // namespace eqbench::eye
