#include "window_fold.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "describe.hpp"
#include "simd_kernels.hpp"

namespace eqbench::eye::internal {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

}  // namespace

WindowFold::WindowFold(const EyeOptions& options, const TimeBase& ticks, int n_columns)
    : dt_ps_(options.dt_ps), resolution_ps_(options.resolution_ps), ticks_(ticks), n_columns_(n_columns) {}

void WindowFold::BuildFoldPlan(std::size_t window_samples) {
  const Int128 r = ticks_.resolution, dt = ticks_.dt;
  const std::size_t segments = window_samples - 1;
  // The pattern repeats after lcm(r, dt, UI); a period longer than the window is one row.
  Int128 period = r;
  for (const Int128 step : {dt, Int128{ticks_.ui}}) {
    period = period / Gcd(period, step) * step;
    if (period > Int128(segments) * dt) break;
  }
  FoldPlan& plan = plan_;
  plan.window_samples = window_samples;
  plan.segments_per_row = period > Int128(segments) * dt ? segments : static_cast<std::size_t>(period / dt);
  plan.padded_segments = (plan.segments_per_row + kMaxLanes - 1) / kMaxLanes * kMaxLanes;
  plan.points_per_segment = static_cast<std::size_t>(CeilDiv(dt, r));
  // Refused before anything is allocated: a long window whose grid pattern never repeats.
  const Int128 n_slots_needed = Int128(plan.points_per_segment) * Int128(plan.padded_segments);
  if (n_slots_needed > Int128(kMaxFoldSlots)) {
    plan = FoldPlan{};
    throw std::invalid_argument(
        "eye: a window of " + std::to_string(window_samples) + " samples at dt = " + Describe(dt_ps_) + " ps needs " +
        Describe(static_cast<double>(n_slots_needed)) + " interpolation slots on the " + Describe(resolution_ps_) +
        " ps grid, more than " + std::to_string(kMaxFoldSlots) + ": use a shorter window or a coarser resolution");
  }
  // Rows whose padded reads stay inside the window are folded in place; the rest (the last full
  // rows and the partial row) from a copy of the window's end padded with NaN.
  const std::size_t rows = (segments + plan.segments_per_row - 1) / plan.segments_per_row;
  const std::size_t full_rows = segments / plan.segments_per_row;
  plan.direct_rows = segments < plan.padded_segments
                         ? 0
                         : std::min(full_rows, (segments - plan.padded_segments) / plan.segments_per_row + 1);
  plan.copied_rows = rows - plan.direct_rows;
  fold_tail_.assign(plan.copied_rows * plan.segments_per_row + plan.padded_segments + 1,
                    std::numeric_limits<float>::quiet_NaN());

  const std::size_t n_slots = plan.points_per_segment * plan.padded_segments;
  plan.slot_fraction.assign(n_slots, std::numeric_limits<float>::quiet_NaN());
  std::vector<std::int32_t> slot_column(n_slots, -1);  // -1: the slot has no point
  for (std::size_t s = 0; s < plan.segments_per_row; ++s) {
    const Int128 segment_start = Int128(s) * dt;
    const Int128 first_point = CeilDiv(segment_start, r);
    for (std::size_t k = 0; k < plan.points_per_segment; ++k) {
      const Int128 t = (first_point + Int128(k)) * r;
      if (t >= segment_start + dt) break;
      const std::size_t slot = k * plan.padded_segments + s;
      plan.slot_fraction[slot] = static_cast<float>(static_cast<double>(t - segment_start) / static_cast<double>(dt));
      slot_column[slot] = ColumnOf(t, ticks_, n_columns_);
    }
  }
  // The slots of each column, in increasing slot order (a counting sort), for the merge.
  plan.column_first_slot.assign(n_columns_ + 1, 0);
  for (const std::int32_t column : slot_column) {
    if (column >= 0) ++plan.column_first_slot[column + 1];
  }
  std::partial_sum(plan.column_first_slot.begin(), plan.column_first_slot.end(), plan.column_first_slot.begin());
  plan.slots_by_column.resize(plan.column_first_slot.back());
  std::vector<std::int32_t> next = plan.column_first_slot;
  for (std::size_t slot = 0; slot < n_slots; ++slot) {
    if (slot_column[slot] >= 0) plan.slots_by_column[next[slot_column[slot]]++] = static_cast<std::int32_t>(slot);
  }
  const Int128 last_sample_time = Int128(segments) * dt;
  plan.last_sample_column.reset();
  if (last_sample_time % r == 0) plan.last_sample_column = ColumnOf(last_sample_time, ticks_, n_columns_);
  slot_upper_.resize(n_slots);
  slot_lower_.resize(n_slots);
}

void WindowFold::Fold(std::span<const float> window_v, float threshold_v, std::span<float> upper_out,
                      std::span<float> lower_out) {
  if (plan_.window_samples != window_v.size()) BuildFoldPlan(window_v.size());
  const FoldPlan& plan = plan_;
  std::fill(slot_upper_.begin(), slot_upper_.end(), kInf);
  std::fill(slot_lower_.begin(), slot_lower_.end(), -kInf);
  const auto fold = [&](const float* first_row, std::size_t n_rows) {
    FoldRows(FoldJob{.first_row = first_row,
                     .row_stride = plan.segments_per_row,
                     .n_rows = n_rows,
                     .padded_segments = plan.padded_segments,
                     .points_per_segment = plan.points_per_segment,
                     .fractions = plan.slot_fraction.data(),
                     .threshold_v = threshold_v,
                     .slot_upper = slot_upper_.data(),
                     .slot_lower = slot_lower_.data()});
  };
  fold(window_v.data(), plan.direct_rows);
  if (plan.copied_rows > 0) {
    std::copy(window_v.begin() + static_cast<std::ptrdiff_t>(plan.direct_rows * plan.segments_per_row), window_v.end(),
              fold_tail_.begin());
    fold(fold_tail_.data(), plan.copied_rows);
  }

  // Each column's extremes over its slots, in slot order (which keeps the first of equal values,
  // as a merge slot by slot would).
  for (int column = 0; column < n_columns_; ++column) {
    float upper = kInf, lower = -kInf;
    for (std::int32_t i = plan.column_first_slot[column]; i < plan.column_first_slot[column + 1]; ++i) {
      const std::int32_t slot = plan.slots_by_column[i];
      upper = std::min(upper, slot_upper_[slot]);
      lower = std::max(lower, slot_lower_[slot]);
    }
    upper_out[column] = upper;
    lower_out[column] = lower;
  }
  // The grid point on the last sample (if any) belongs to no segment.
  if (plan.last_sample_column) {
    const float value = window_v.back();
    float& upper = upper_out[*plan.last_sample_column];
    float& lower = lower_out[*plan.last_sample_column];
    if (value >= threshold_v)
      upper = std::min(upper, value);
    else
      lower = std::max(lower, value);
  }
}

}  // namespace eqbench::eye::internal
