// Steps 2-4 of the eye's definition in its fast form (internal to evaluators/eye): the window's
// interpolated points folded into the N columns' extremes U_j (smallest value >= vref) and L_j
// (largest value below it), through a plan of where every point lands that is built once per
// window length.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "eqbench/eye/eye.hpp"
#include "time_base.hpp"

namespace eqbench::eye::internal {

class WindowFold {
 public:
  // `ticks` and `n_columns` of options that passed EyeOptions::IsValid.
  WindowFold(const EyeOptions& options, const TimeBase& ticks, int n_columns);

  // U_j and L_j of every column into `upper` and `lower` (N each): +inf or -inf where a column has
  // no value on that side of `threshold_v`. Throws std::invalid_argument, before allocating, when
  // the window's plan would need more than kMaxFoldSlots interpolation slots.
  void Fold(std::span<const float> window_v, float threshold_v, std::span<float> upper_out, std::span<float> lower_out);

 private:
  // Where every interpolated point of a window of one length lands. The window's segments
  // (sample i to i+1) are cut into rows of `segments_per_row`; the pattern (interpolation
  // fraction, column) of the points repeats from row to row, so a point is addressed by its
  // slot = (k-th point of a segment, segment within the row), stored k-major with the segments
  // padded to a multiple of the SIMD width.
  struct FoldPlan {
    std::size_t window_samples = 0;                  // n the plan was built for (0: none yet)
    std::size_t segments_per_row = 0;                // S
    std::size_t padded_segments = 0;                 // S rounded up to the SIMD width
    std::size_t points_per_segment = 0;              // K, the most points one segment holds
    std::size_t direct_rows = 0;                     // rows folded in place
    std::size_t copied_rows = 0;                     // rows folded from the padded copy of the window's end
    std::vector<float> slot_fraction;                // K x padded S; NaN where the segment has no k-th point
    std::vector<std::int32_t> slots_by_column;       // the slots with a point, column by column
    std::vector<std::int32_t> column_first_slot;     // N + 1: column j's are [first[j], first[j+1])
    std::optional<std::int32_t> last_sample_column;  // column of the grid point on v[n-1], if any
  };

  void BuildFoldPlan(std::size_t window_samples);

  double dt_ps_;          // for messages
  double resolution_ps_;  // for messages
  TimeBase ticks_;
  int n_columns_;
  FoldPlan plan_;
  std::vector<float> slot_upper_;  // per slot: smallest value >= vref seen (+inf: none)
  std::vector<float> slot_lower_;  // per slot: largest value < vref seen (-inf: none)
  std::vector<float> fold_tail_;   // the window's last rows, padded with NaN
};

}  // namespace eqbench::eye::internal
