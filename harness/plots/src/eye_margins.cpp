// The eye's openings against phase and level (eye_margins.hpp), from the analyzer's U_j and L_j.
#include "eqbench/plots/eye_margins.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace eqbench::plots {

EyeMargins MeasureEyeMargins(std::span<const float> window_v, const eye::EyeOptions& options, double level_step_mv) {
  if (!(level_step_mv > 0.0)) throw std::invalid_argument(fmt::format("level step {} mV", level_step_mv));
  eye::EyeAnalyzer analyzer(options);
  EyeMargins margins{.eye = analyzer.Analyze(window_v)};
  const eye::EyeResult& eye = margins.eye;
  if (eye.run_length == 0) return margins;
  const int n = eye.n_columns, c = eye.center_column, k = eye.mask_columns;
  const double w = options.ui_ps / n, half_mv = 1e3 * options.mask_half_height_v, y_c_v = 1e-3 * eye.center_mv;
  const std::span<const float> upper = analyzer.upper(), lower = analyzer.lower();
  const auto column = [&](int offset) { return ((c + offset) % n + n) % n; };
  // The mask's columns are offsets first..first+k-1 from c, as the definition lays them out.
  const int first_mask = -((k - 1) / 2);
  const auto in_mask = [&](int offset) { return offset >= first_mask && offset < first_mask + k; };

  for (int offset = -(n / 2); offset < n - n / 2; ++offset) {
    const int j = column(offset);
    ColumnOpening opening{.phase_ps = offset * w,
                          .upper_mv = 1e3 * (upper[j] - y_c_v),
                          .lower_mv = 1e3 * (lower[j] - y_c_v),
                          .in_mask = in_mask(offset)};
    if (opening.in_mask) {
      // The definition's own comparisons, so that a column violates exactly when the test fails on it.
      const bool upper_fails = !(upper[j] >= y_c_v + options.mask_half_height_v);
      const bool lower_fails = !(lower[j] <= y_c_v - options.mask_half_height_v);
      if (upper_fails) opening.upper_shortfall_mv = std::max(0.0, half_mv - opening.upper_mv);
      if (lower_fails) opening.lower_shortfall_mv = std::max(0.0, opening.lower_mv + half_mv);
      opening.violates = upper_fails || lower_fails;
      const double reach = std::max(opening.upper_shortfall_mv, opening.lower_shortfall_mv);
      if (opening.violates && (margins.violating_columns++ == 0 || reach > margins.worst_shortfall_mv)) {
        margins.worst_shortfall_mv = reach;
        margins.worst_phase_ps = opening.phase_ps;
        margins.worst_is_upper = opening.upper_shortfall_mv >= opening.lower_shortfall_mv;
      }
    }
    margins.columns.push_back(opening);
  }

  // Levels: over the centre column's opening and the mask's levels, each with a step to spare.
  const double low_mv = std::min(1e3 * (lower[c] - y_c_v), -half_mv) - level_step_mv;
  const double high_mv = std::max(1e3 * (upper[c] - y_c_v), half_mv) + level_step_mv;
  const auto first_step = static_cast<long>(std::floor(low_mv / level_step_mv));
  const auto last_step = static_cast<long>(std::ceil(high_mv / level_step_mv));
  for (long step = first_step; step <= last_step; ++step) {
    const double level_mv = step * level_step_mv, y_v = y_c_v + 1e-3 * level_mv;
    const auto open = [&](int offset) { return lower[column(offset)] < y_v && y_v < upper[column(offset)]; };
    LevelOpening opening{.level_mv = level_mv, .in_mask = std::abs(level_mv) <= half_mv, .mask_open = true};
    for (int offset = first_mask; offset < first_mask + k; ++offset) {
      const int j = column(offset);
      opening.mask_open = opening.mask_open && lower[j] <= y_v && y_v <= upper[j];
    }
    if (open(0)) {
      int left = 0, right = 0;
      while (left + right + 1 < n && open(-(left + 1))) ++left;
      while (left + right + 1 < n && open(right + 1)) ++right;
      opening.left_ps = -(left + 0.5) * w;
      opening.right_ps = (right + 0.5) * w;
      opening.width_ps = (left + right + 1) * w;
      opening.centred_width_ps = 2.0 * std::min(-opening.left_ps, opening.right_ps);
    } else {
      opening.left_ps = opening.right_ps = std::numeric_limits<double>::quiet_NaN();
    }
    margins.levels.push_back(opening);
  }
  return margins;
}

}  // namespace eqbench::plots
