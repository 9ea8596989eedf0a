// The eye's hot loops (simd_kernels.hpp): the fold of a window's rows into per-slot extremes, the
// search over circular runs, and the window's sums.

#include "simd_kernels.hpp"

#include <immintrin.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <utility>

namespace eqbench::eye::internal {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// The hot loops are written once on GCC vector types and built three times: with 16-byte vectors
// for the x86-64 baseline (SSE2), 32-byte vectors in functions compiled for AVX2 and 64-byte ones
// for AVX-512; the widest the CPU has runs. Arithmetic is lane by lane and never fused, so both give the same
// numbers. The kernels are always inlined into their callers so that they are compiled for the
// caller's instruction set; GCC's ABI note about returning vectors (-Wpsabi) concerns no real call.
#pragma GCC diagnostic ignored "-Wpsabi"

// One interpolated value into the extremes of its slot: the smallest value >= the threshold and
// the largest below it. A NaN value is neither.
template <typename Floats>
[[gnu::always_inline]] inline void FoldWithSelects(const Floats& value, const Floats& threshold, Floats& upper,
                                                   Floats& lower) {
  const Floats inf = Floats{} + kInf;
  const auto above = value >= threshold;
  const Floats upper_candidate = above ? value : inf, lower_candidate = above ? -inf : value;
  upper = upper_candidate < upper ? upper_candidate : upper;
  lower = lower_candidate > lower ? lower_candidate : lower;
}

struct Sse2 {
  using Floats = float __attribute__((vector_size(16)));
  using Ints = std::int32_t __attribute__((vector_size(16)));
  using Doubles = double __attribute__((vector_size(16)));
  static constexpr std::size_t kLanes = 4;
  static constexpr std::size_t kDoubleLanes = 2;
  static constexpr int kPointsPerPass = 4;  // of the fold: 8 accumulators, 4 fractions in 16 registers
  static void Fold(const Floats& value, const Floats& threshold, Floats& upper, Floats& lower) {
    FoldWithSelects(value, threshold, upper, lower);
  }
  static Doubles LowHalf(const Floats& v) {
    return __builtin_convertvector(__builtin_shufflevector(v, v, 0, 1), Doubles);
  }
  static Doubles HighHalf(const Floats& v) {
    return __builtin_convertvector(__builtin_shufflevector(v, v, 2, 3), Doubles);
  }
};
struct Avx2 {
  using Floats = float __attribute__((vector_size(32)));
  using Ints = std::int32_t __attribute__((vector_size(32)));
  using Doubles = double __attribute__((vector_size(32)));
  static constexpr std::size_t kLanes = 8;
  static constexpr std::size_t kDoubleLanes = 4;
  static constexpr int kPointsPerPass = 4;
  static void Fold(const Floats& value, const Floats& threshold, Floats& upper, Floats& lower) {
    FoldWithSelects(value, threshold, upper, lower);
  }
  static Doubles LowHalf(const Floats& v) {
    return __builtin_convertvector(__builtin_shufflevector(v, v, 0, 1, 2, 3), Doubles);
  }
  static Doubles HighHalf(const Floats& v) {
    return __builtin_convertvector(__builtin_shufflevector(v, v, 4, 5, 6, 7), Doubles);
  }
};
struct Avx512 {
  using Floats = float __attribute__((vector_size(64)));
  using Ints = std::int32_t __attribute__((vector_size(64)));
  using Doubles = double __attribute__((vector_size(64)));
  static constexpr std::size_t kLanes = 16;
  static constexpr std::size_t kDoubleLanes = 8;
  static constexpr int kPointsPerPass =
      10;  // 20 accumulators in registers (the default 10 points per segment in one pass)
  // As FoldWithSelects, in three instructions: a compare and a masked min and max (which, like
  // the selects, keep the old extreme when `value` is NaN or equal).
  [[gnu::target("avx512f")]] static void Fold(const Floats& value, const Floats& threshold, Floats& upper,
                                              Floats& lower) {
    const __mmask16 above = _mm512_cmp_ps_mask(__m512(value), __m512(threshold), _CMP_GE_OQ);
    upper = Floats(_mm512_mask_min_ps(__m512(upper), above, __m512(value), __m512(upper)));
    lower = Floats(_mm512_mask_max_ps(__m512(lower), _mm512_knot(above), __m512(value), __m512(lower)));
  }
  static Doubles LowHalf(const Floats& v) {
    return __builtin_convertvector(__builtin_shufflevector(v, v, 0, 1, 2, 3, 4, 5, 6, 7), Doubles);
  }
  static Doubles HighHalf(const Floats& v) {
    return __builtin_convertvector(__builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15), Doubles);
  }
};
static_assert(kMaxLanes == Avx512::kLanes && kMaxDoubleLanes == Avx512::kDoubleLanes);

// The widest instruction set the CPU has, or the one EQBENCH_EYE_SIMD (sse2, avx2, avx512) asks
// for when the CPU has it: the tests run every path the machine can.
enum class SimdPath { kSse2, kAvx2, kAvx512 };
SimdPath ChooseSimdPath() {
  SimdPath best = SimdPath::kSse2;
  if (__builtin_cpu_supports("avx2")) best = SimdPath::kAvx2;
  if (__builtin_cpu_supports("avx512f")) best = SimdPath::kAvx512;
  const char* asked = std::getenv("EQBENCH_EYE_SIMD");
  if (asked == nullptr) return best;
  const std::string name(asked);
  const SimdPath wanted = name == "sse2" ? SimdPath::kSse2 : name == "avx2" ? SimdPath::kAvx2 : SimdPath::kAvx512;
  return std::min(wanted, best);
}
SimdPath Path() {
  static const SimdPath path = ChooseSimdPath();
  return path;
}

template <typename Vector, typename Scalar>
[[gnu::always_inline]] inline Vector Load(const Scalar* p) {
  Vector v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <typename Vector>
[[gnu::always_inline]] inline void Store(float* p, const Vector& v) {
  std::memcpy(p, &v, sizeof v);
}
template <typename Vector>
[[gnu::always_inline]] inline double SumOfLanes(const Vector& v) {
  double sum = 0.0;
  for (std::size_t lane = 0; lane < sizeof v / sizeof v[0]; ++lane) sum += v[lane];
  return sum;
}

// Lane by lane a < b ? a : b and a > b ? a : b (the second operand on ties).
template <typename Vector>
[[gnu::always_inline]] inline Vector Min(const Vector& a, const Vector& b) {
  return a < b ? a : b;
}
template <typename Vector>
[[gnu::always_inline]] inline Vector Max(const Vector& a, const Vector& b) {
  return a > b ? a : b;
}
// v with its lanes rotated by kShift: lane i holds lane (i + kShift) mod lanes.
template <std::size_t kShift, typename Vector, std::size_t... kLane>
[[gnu::always_inline]] inline Vector Rotated(const Vector& v, std::index_sequence<kLane...> /*lanes*/) {
  return __builtin_shufflevector(v, v, ((kLane + kShift) % sizeof...(kLane))...);
}
// The largest lane, by halving: log2(lanes) rotations and maxima.
template <typename Vector, std::size_t kShift = sizeof(Vector) / sizeof(double) / 2>
[[gnu::always_inline]] inline double MaxOfLanes(const Vector& v) {
  if constexpr (kShift == 0) {
    return v[0];
  } else {
    constexpr std::size_t kLanes = sizeof(Vector) / sizeof(double);
    return MaxOfLanes<Vector, kShift / 2>(Max(Rotated<kShift>(v, std::make_index_sequence<kLanes>()), v));
  }
}

template <typename Simd>
[[gnu::always_inline]] inline SampleSummary SumMinMaxWith(const float* v, std::size_t n) {
  using Floats = typename Simd::Floats;
  using Doubles = typename Simd::Doubles;
  const std::size_t full = n - n % Simd::kLanes;
  Doubles low_sum{}, high_sum{};
  Floats min = Floats{} + v[0], max = min;
  for (std::size_t i = 0; i < full; i += Simd::kLanes) {
    const Floats x = Load<Floats>(v + i);
    low_sum += Simd::LowHalf(x);
    high_sum += Simd::HighHalf(x);
    min = x < min ? x : min;
    max = x > max ? x : max;
  }
  SampleSummary summary{SumOfLanes(low_sum) + SumOfLanes(high_sum), min[0], max[0]};
  for (std::size_t lane = 1; lane < Simd::kLanes; ++lane) {
    summary.min = std::min(summary.min, min[lane]);
    summary.max = std::max(summary.max, max[lane]);
  }
  for (std::size_t i = full; i < n; ++i) {
    summary.sum += v[i];
    summary.min = std::min(summary.min, v[i]);
    summary.max = std::max(summary.max, v[i]);
  }
  return summary;
}
[[gnu::target("avx2")]] SampleSummary SumMinMaxAvx2(const float* v, std::size_t n) { return SumMinMaxWith<Avx2>(v, n); }
[[gnu::target("avx512f")]] SampleSummary SumMinMaxAvx512(const float* v, std::size_t n) {
  return SumMinMaxWith<Avx512>(v, n);
}

template <typename Simd>
[[gnu::always_inline]] inline SumAbove SumAboveThresholdWith(const float* v, std::size_t n, float threshold) {
  using Floats = typename Simd::Floats;
  using Ints = typename Simd::Ints;
  using Doubles = typename Simd::Doubles;
  const std::size_t full = n - n % Simd::kLanes;
  Doubles low_sum{}, high_sum{};
  Ints counts{};
  for (std::size_t i = 0; i < full; i += Simd::kLanes) {
    const Floats x = Load<Floats>(v + i);
    const Ints above = x >= threshold;  // -1 where true
    const Floats x_above = above ? x : 0.0F;
    low_sum += Simd::LowHalf(x_above);
    high_sum += Simd::HighHalf(x_above);
    counts -= above;
  }
  SumAbove result{SumOfLanes(low_sum) + SumOfLanes(high_sum), 0};
  for (std::size_t lane = 0; lane < Simd::kLanes; ++lane) result.count += counts[lane];
  for (std::size_t i = full; i < n; ++i) {
    if (v[i] >= threshold) result.sum += v[i], ++result.count;
  }
  return result;
}
[[gnu::target("avx2")]] SumAbove SumAboveThresholdAvx2(const float* v, std::size_t n, float threshold) {
  return SumAboveThresholdWith<Avx2>(v, n, threshold);
}
[[gnu::target("avx512f")]] SumAbove SumAboveThresholdAvx512(const float* v, std::size_t n, float threshold) {
  return SumAboveThresholdWith<Avx512>(v, n, threshold);
}

// Folds `kPoints` consecutive points (k = first_point ...) of one vector of segments over all
// rows: their extremes stay in registers, and each segment's difference right − left is computed
// once per row for all its points (the value is left + fraction (right − left), as in the
// definition). A slot without a point has a NaN fraction, so its value is NaN, which Simd::Fold
// never takes.
template <typename Simd, int kPoints>
[[gnu::always_inline]] inline void FoldPoints(const FoldJob& job, std::size_t segment, std::size_t first_point) {
  using Floats = typename Simd::Floats;
  const Floats threshold = Floats{} + job.threshold_v;
  std::array<Floats, kPoints> fraction, upper, lower;
  for (int c = 0; c < kPoints; ++c) {
    const std::size_t slot = (first_point + c) * job.padded_segments + segment;
    fraction[c] = Load<Floats>(job.fractions + slot);
    upper[c] = Load<Floats>(job.slot_upper + slot);
    lower[c] = Load<Floats>(job.slot_lower + slot);
  }
  const float* row = job.first_row + segment;
  for (std::size_t r = 0; r < job.n_rows; ++r, row += job.row_stride) {
    const Floats left = Load<Floats>(row), difference = Load<Floats>(row + 1) - left;
    for (int c = 0; c < kPoints; ++c) Simd::Fold(left + fraction[c] * difference, threshold, upper[c], lower[c]);
  }
  for (int c = 0; c < kPoints; ++c) {
    const std::size_t slot = (first_point + c) * job.padded_segments + segment;
    Store(job.slot_upper + slot, upper[c]);
    Store(job.slot_lower + slot, lower[c]);
  }
}

// The remaining 1 .. kPoints − 1 points of a segment vector, with as many registers as points.
template <typename Simd, int kPoints>
[[gnu::always_inline]] inline void FoldLastPoints(const FoldJob& job, std::size_t segment, std::size_t first_point,
                                                  std::size_t count) {
  if constexpr (kPoints > 1) {
    if (count == kPoints - 1) return FoldPoints<Simd, kPoints - 1>(job, segment, first_point);
    FoldLastPoints<Simd, kPoints - 1>(job, segment, first_point, count);
  }
}

// FoldRows, Simd::kPointsPerPass points of a vector of segments at a time.
template <typename Simd>
[[gnu::always_inline]] inline void FoldRowsWith(const FoldJob& job) {
  constexpr int kPass = Simd::kPointsPerPass;
  for (std::size_t segment = 0; segment < job.padded_segments; segment += Simd::kLanes) {
    std::size_t point = 0;
    for (; point + kPass <= job.points_per_segment; point += kPass) FoldPoints<Simd, kPass>(job, segment, point);
    FoldLastPoints<Simd, kPass>(job, segment, point, job.points_per_segment - point);
  }
}
[[gnu::target("avx2")]] void FoldRowsAvx2(const FoldJob& job) { FoldRowsWith<Avx2>(job); }
// flatten: Avx512::Fold (built for AVX-512) is inlined here, where the target allows it.
[[gnu::target("avx512f"), gnu::flatten]] void FoldRowsAvx512(const FoldJob& job) { FoldRowsWith<Avx512>(job); }

template <typename Simd>
[[gnu::always_inline]] inline BestStart FindBestStartWith(const double* upper, const double* lower, int n) {
  using Doubles = typename Simd::Doubles;
  constexpr int kLanes = static_cast<int>(Simd::kDoubleLanes);
  constexpr int kLengthsPerCheck = 4;  // how often a block tests whether it can stop
  const Doubles inf = Doubles{} + std::numeric_limits<double>::infinity();
  BestStart best;
  for (int first = 0; first < n; first += kLanes) {
    const Doubles upper_before = Load<Doubles>(upper + first + n - 1),
                  lower_before = Load<Doubles>(lower + first + n - 1);
    Doubles min_upper = inf, max_lower = -inf, lane_best = -inf, run_length = Doubles{};
    for (int length = 1; length < n; ++length) {
      const Doubles u = Load<Doubles>(upper + first + length - 1), l = Load<Doubles>(lower + first + length - 1);
      min_upper = Min(u, min_upper);
      max_lower = Max(l, max_lower);
      run_length += 1.0;  // = length, exactly
      const Doubles opening = min_upper - max_lower;
      lane_best = Max(run_length * opening, lane_best);
      if ((length - 1) % kLengthsPerCheck == 0) {
        // A lane can still win where both of these are positive (differences of finite values
        // are positive exactly when the first is larger). Written as min and max, which every
        // SIMD build keeps in vector registers.
        const Doubles narrows = Max(min_upper - upper_before, lower_before - max_lower);
        const Doubles earlier = Doubles{} + best.key;
        const Doubles beats = static_cast<double>(n) * opening - Max(earlier, lane_best);
        if (!(MaxOfLanes(Min(narrows, beats)) > 0.0)) break;
      }
    }
    for (int lane = 0; lane < kLanes && first + lane < n; ++lane) {
      if (lane_best[lane] > best.key) best = BestStart{lane_best[lane], first + lane};
    }
  }
  // The full circle comes right after start 0's shorter runs: it wins ties with any other start.
  const double full_circle = n * (*std::min_element(upper, upper + n) - *std::max_element(lower, lower + n));
  if (full_circle >= best.key) best = BestStart{full_circle, 0};
  return best;
}
[[gnu::target("avx2")]] BestStart FindBestStartAvx2(const double* upper, const double* lower, int n) {
  return FindBestStartWith<Avx2>(upper, lower, n);
}
[[gnu::target("avx512f")]] BestStart FindBestStartAvx512(const double* upper, const double* lower, int n) {
  return FindBestStartWith<Avx512>(upper, lower, n);
}

}  // namespace

SampleSummary SumMinMax(std::span<const float> window_v) {
  const float* v = window_v.data();
  const std::size_t n = window_v.size();
  return Path() == SimdPath::kAvx512 ? SumMinMaxAvx512(v, n)
         : Path() == SimdPath::kAvx2 ? SumMinMaxAvx2(v, n)
                                     : SumMinMaxWith<Sse2>(v, n);
}

SumAbove SumAboveThreshold(std::span<const float> window_v, float threshold) {
  const float* v = window_v.data();
  const std::size_t n = window_v.size();
  return Path() == SimdPath::kAvx512 ? SumAboveThresholdAvx512(v, n, threshold)
         : Path() == SimdPath::kAvx2 ? SumAboveThresholdAvx2(v, n, threshold)
                                     : SumAboveThresholdWith<Sse2>(v, n, threshold);
}

void FoldRows(const FoldJob& job) {
  Path() == SimdPath::kAvx512 ? FoldRowsAvx512(job)
  : Path() == SimdPath::kAvx2 ? FoldRowsAvx2(job)
                              : FoldRowsWith<Sse2>(job);
}

BestStart FindBestStart(const double* upper, const double* lower, int n) {
  return Path() == SimdPath::kAvx512 ? FindBestStartAvx512(upper, lower, n)
         : Path() == SimdPath::kAvx2 ? FindBestStartAvx2(upper, lower, n)
                                     : FindBestStartWith<Sse2>(upper, lower, n);
}

}  // namespace eqbench::eye::internal
