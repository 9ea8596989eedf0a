// The eye's hot loops (internal to evaluators/eye), each built for SSE2, AVX2 and AVX-512 in
// simd_kernels.cpp and run on the widest instruction set the CPU has (EQBENCH_EYE_SIMD = sse2,
// avx2 or avx512 asks for a narrower one, so the tests run every path the machine can). Every path
// gives the same numbers: arithmetic is lane by lane and never fused.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace eqbench::eye::internal {

inline constexpr std::size_t kMaxLanes = 16;       // floats per vector of the widest path: slot rows are padded to this
inline constexpr std::size_t kMaxDoubleLanes = 8;  // doubles per vector of the widest path

struct SampleSummary {
  double sum = 0.0;
  float min = 0.0F;
  float max = 0.0F;
};
// Sum (in double), minimum and maximum of a non-empty window, samples as they are (NaN included).
SampleSummary SumMinMax(std::span<const float> window_v);

struct SumAbove {
  double sum = 0.0;  // of the samples >= the threshold
  std::int64_t count = 0;
};

// The sum and count of the samples >= `threshold`.
SumAbove SumAboveThreshold(std::span<const float> window_v, float threshold);

// The arguments of FoldRows: row i starts at first_row + i * row_stride, and slot (k, s) (k-major,
// padded_segments per k) takes the k-th point of segment s of every row.
struct FoldJob {
  const float* first_row;
  std::size_t row_stride;
  std::size_t n_rows;
  std::size_t padded_segments;
  std::size_t points_per_segment;
  const float* fractions;  // per slot
  float threshold_v;
  float* slot_upper;  // per slot: smallest value >= the threshold so far
  float* slot_lower;  // per slot: largest value below it so far
};

// Folds rows of segments into per-slot extremes: the smallest value >= the threshold and the largest
// below it, where a value is left + fraction (right − left) of its segment; a NaN fraction (a slot
// without a point) is neither.
void FoldRows(const FoldJob& job);

// The best start of step 5: the largest key (length x opening) over every run, and the smallest
// start that reaches it. Runs are scored as in the definition, with SIMD lanes across consecutive
// starts and the lengths in order, so each lane keeps a running min U and max L. A block of
// starts stops growing its runs once no lane can still win, which happens to lane s at length l
// (for every longer run short of the full circle) when
//  - N x opening is not above its own best or the best of the smaller starts before it: the
//    opening only shrinks as a run grows; or
//  - column s − 1 does not narrow the run: then (s − 1, l' + 1) has the same opening as (s, l')
//    and is longer, for every l' >= l (an opening is never negative: U_j >= L_j in every column).
// The full circle, the same run from every start, is start 0's. upper/lower hold U_j and L_j for
// j = 0 .. N + N + lanes − 1 (indices mod N), so that every run of every lane is a plain slice.
struct BestStart {
  double key = -1.0;  // the area in units of w x volts (every real run scores >= 0)
  int start = 0;
};

BestStart FindBestStart(const double* upper, const double* lower, int n);

}  // namespace eqbench::eye::internal
