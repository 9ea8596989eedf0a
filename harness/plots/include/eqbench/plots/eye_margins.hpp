// The eye's opening column by column (against sampling phase) and level by level (against the
// decision level), and where it violates the mask: the numbers behind the bathtub figure and the
// violation marks of the eye picture (docs/reports.md, "Signal-integrity figures").
#pragma once

#include <span>
#include <vector>

#include "eqbench/eye/eye.hpp"

namespace eqbench::plots {

// One column of the eye (docs/physics.md §4.1 step 4), at its phase from the centre column.
struct ColumnOpening {
  double phase_ps = 0.0;  // (j - c) w, in [-UI/2, UI/2): the middle of the column
  double upper_mv = 0.0;  // U_j - y_c: the bottom of the upper traces above the eye-centre level
  double lower_mv = 0.0;  // L_j - y_c: the top of the lower traces (negative in an open eye)
  bool in_mask = false;   // one of the mask's k columns
  // How far the traces reach into the mask at this column (mask columns only, else 0):
  double upper_shortfall_mv = 0.0;  // max(0, mask half height - (U_j - y_c))
  double lower_shortfall_mv = 0.0;  // max(0, (L_j - y_c) + mask half height)
  bool violates = false;            // the mask test fails on this column (§4.1 step 7)
};

// The horizontal opening at one decision level y: the run of columns around c open at y
// (L_j < y < U_j, as §4.2's eye width is at y_c).
struct LevelOpening {
  double level_mv = 0.0;  // y - y_c
  double left_ps = 0.0;   // left edge of the open run, ps from the eye centre (NaN: c closed at y)
  double right_ps = 0.0;  // right edge (NaN: c closed at y)
  double width_ps = 0.0;  // right - left, 0 when c is closed at y
  // 2 min(-left, right): the widest aperture centred on the eye centre that is open at y, which
  // the mask's width must fit (within a column: the mask's columns are laid out around c).
  double centred_width_ps = 0.0;
  bool in_mask = false;    // |y - y_c| <= the mask half height
  bool mask_open = false;  // every mask column has L_j <= y <= U_j (the mask test at this level)
  bool violates() const { return in_mask && !mask_open; }
};

struct EyeMargins {
  eye::EyeResult eye;
  std::vector<ColumnOpening> columns;  // every column, by phase from -UI/2
  std::vector<LevelOpening> levels;    // by level, every level_step_mv over the centre column's
                                       // opening and the mask's levels with a margin
  int violating_columns = 0;           // mask columns the traces reach into
  double worst_shortfall_mv = 0.0;     // the deepest reach into the mask (0 when none)
  double worst_phase_ps = 0.0;         // where it is
  bool worst_is_upper = false;         // from the upper traces (else the lower)
};

// Analyzes the window with `options` (throws what EyeAnalyzer::Analyze throws) and measures its
// openings; level_step_mv > 0 (std::invalid_argument otherwise). A window without an eye
// (run_length 0) has no columns or levels.
EyeMargins MeasureEyeMargins(std::span<const float> window_v, const eye::EyeOptions& options,
                             double level_step_mv = 0.5);

}  // namespace eqbench::plots
