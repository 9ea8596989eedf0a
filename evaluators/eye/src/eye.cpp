// The true eye diagram (docs/physics.md, section 4), computed in a fast form that gives the
// same numbers as a direct transcription of the definition (eye_test.cpp holds one and compares
// the two on random windows):
//  - time is integer arithmetic on a common tick, so a point's column never depends on rounding;
//  - the interpolation grid repeats its pattern (fraction between samples, column) every
//    lcm(r, dt, UI); the window is cut into rows of that period, and one SIMD loop folds all rows
//    into per-slot extremes, which are then merged into columns;
//  - the search over circular runs scores runs of consecutive starts in SIMD lanes and stops
//    growing them once no lane can still win.

#include "eqbench/eye/eye.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <immintrin.h>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace eqbench::eye {
namespace {

__extension__ using Int128 = __int128;  // products of tick counts, only while planning

constexpr double kTimeRelativeTolerance = 1e-12;
constexpr std::int64_t kMaxDenominator = 1'000'000'000;
constexpr std::int64_t kMaxTicks = std::int64_t{1} << 62;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kMilli = 1000.0;  // volts to millivolts

// The shortest text that reads back as `value`, without an exponent from 1e-4 to 1e16 ("0.1",
// "100000", "1e+30", "nan").
std::string Describe(double value) {
  std::array<char, 400> text{};  // the longest fixed text of a double below 1e16 fits
  const double magnitude = std::abs(value);
  const bool fixed = magnitude == 0.0 || (magnitude >= 1e-4 && magnitude < 1e16);
  const auto end = fixed ? std::to_chars(text.data(), text.data() + text.size(), value, std::chars_format::fixed).ptr
                         : std::to_chars(text.data(), text.data() + text.size(), value).ptr;
  return std::string(text.data(), end);
}

struct Fraction {
  std::int64_t numerator = 0;
  std::int64_t denominator = 1;
};

// The first continued-fraction convergent p/q of x > 0 within 1e-12 x. It is x itself for every
// fraction with a small denominator (156.25 = 625/4, 0.1 = 1/10, 208.333... = 625/3); for other
// values it differs from x by at most 1e-12 x. Empty when no convergent with q <= 1e9 and
// p <= 2^62 is so close.
std::optional<Fraction> SimplestFraction(double x) {
  Int128 previous_p = 1, previous_q = 0;
  Int128 p = static_cast<Int128>(std::floor(x)), q = 1;
  double remainder = x - std::floor(x);
  if (p > kMaxTicks) return std::nullopt;
  while (true) {
    if (std::abs(static_cast<double>(p) / static_cast<double>(q) - x) <= kTimeRelativeTolerance * x) {
      return Fraction{static_cast<std::int64_t>(p), static_cast<std::int64_t>(q)};
    }
    if (remainder <= 0.0) return std::nullopt;
    const double inverse = 1.0 / remainder;
    const double term = std::floor(inverse);
    remainder = inverse - term;
    if (term > static_cast<double>(kMaxDenominator)) return std::nullopt;
    const Int128 next_p = static_cast<Int128>(term) * p + previous_p;
    const Int128 next_q = static_cast<Int128>(term) * q + previous_q;
    if (next_q > kMaxDenominator || next_p > kMaxTicks) return std::nullopt;
    previous_p = p, previous_q = q;
    p = next_p, q = next_q;
  }
}

Int128 Gcd(Int128 a, Int128 b) {
  while (b != 0) a = std::exchange(b, a % b);
  return a;
}

Int128 CeilDiv(Int128 a, Int128 b) { return (a + b - 1) / b; }

// Expresses r, dt, UI and the mask width as integers of one tick (1/D ps, D the least common
// denominator of their SimplestFraction), or explains why that is impossible.
std::optional<detail::TimeBase> MakeTimeBase(const EyeOptions& options, const EyeOptionNames& names,
                                             std::string* error) {
  const std::array<std::pair<const std::string*, double>, 4> fields = {{{&names.resolution_ps, options.resolution_ps},
                                                                        {&names.dt_ps, options.dt_ps},
                                                                        {&names.ui_ps, options.ui_ps},
                                                                        {&names.mask_width_ps, options.mask_width_ps}}};
  std::array<Fraction, 4> fractions;
  Int128 ticks_per_ps = 1;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::optional<Fraction> fraction = SimplestFraction(fields[i].second);
    if (!fraction) {
      *error = *fields[i].first + " = " + Describe(fields[i].second) +
               " is not a fraction p/q with q <= 1e9 and p <= 2^62 (to 12 digits)";
      return std::nullopt;
    }
    fractions[i] = *fraction;
    ticks_per_ps = ticks_per_ps / Gcd(ticks_per_ps, fraction->denominator) * fraction->denominator;
    if (ticks_per_ps > kMaxTicks) break;
  }
  std::array<std::int64_t, 4> ticks{};
  for (std::size_t i = 0; i < fields.size() && ticks_per_ps <= kMaxTicks; ++i) {
    const Int128 value = ticks_per_ps / fractions[i].denominator * fractions[i].numerator;
    if (value > kMaxTicks) ticks_per_ps = kMaxTicks + 1;
    ticks[i] = static_cast<std::int64_t>(value);
  }
  if (ticks_per_ps > kMaxTicks) {
    *error = names.resolution_ps + ", " + names.dt_ps + ", " + names.ui_ps + " and " + names.mask_width_ps +
             " have no common time step below 2^62 ticks";
    return std::nullopt;
  }
  return detail::TimeBase{ticks[0], ticks[1], ticks[2], ticks[3]};
}

// The column of a point at `ticks` from the first sample: floor(((t mod UI) / UI) N), exactly.
std::int32_t ColumnOf(Int128 ticks, const detail::TimeBase& base, int n_columns) {
  return static_cast<std::int32_t>((ticks % base.ui) * n_columns / base.ui);
}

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
  static Doubles LowHalf(const Floats& v) { return __builtin_convertvector(__builtin_shufflevector(v, v, 0, 1), Doubles); }
  static Doubles HighHalf(const Floats& v) { return __builtin_convertvector(__builtin_shufflevector(v, v, 2, 3), Doubles); }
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
  static constexpr int kPointsPerPass = 10;  // 20 accumulators in registers (the default 10 points per segment in one pass)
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
constexpr std::size_t kMaxLanes = Avx512::kLanes;  // slot rows are padded to this
constexpr std::size_t kMaxDoubleLanes = Avx512::kDoubleLanes;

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

struct SampleSummary {
  double sum = 0.0;
  float min = 0.0F;
  float max = 0.0F;
};

template <typename Simd>
[[gnu::always_inline]] inline SampleSummary SumMinMax(const float* v, std::size_t n) {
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
[[gnu::target("avx2")]] SampleSummary SumMinMaxAvx2(const float* v, std::size_t n) { return SumMinMax<Avx2>(v, n); }
[[gnu::target("avx512f")]] SampleSummary SumMinMaxAvx512(const float* v, std::size_t n) {
  return SumMinMax<Avx512>(v, n);
}

// Sum, minimum and maximum of the window; throws for an empty window or a non-finite sample.
SampleSummary Summarize(std::span<const float> window_v) {
  if (window_v.empty()) throw std::invalid_argument("eye: the window is empty");
  const float* v = window_v.data();
  const std::size_t n = window_v.size();
  const SampleSummary summary = Path() == SimdPath::kAvx512 ? SumMinMaxAvx512(v, n)
                                : Path() == SimdPath::kAvx2 ? SumMinMaxAvx2(v, n)
                                                            : SumMinMax<Sse2>(v, n);
  // Any NaN or infinity makes the double sum non-finite (finite floats cannot overflow it).
  if (!std::isfinite(summary.sum)) {
    const auto bad = std::find_if(window_v.begin(), window_v.end(), [](float v) { return !std::isfinite(v); });
    throw std::invalid_argument("eye: sample " + std::to_string(bad - window_v.begin()) + " is " +
                                Describe(*bad) + " (samples must be finite)");
  }
  if (static_cast<double>(summary.max) - summary.min > std::numeric_limits<float>::max()) {
    throw std::invalid_argument("eye: the window spans more than the float range (" + Describe(summary.min) +
                                " V to " + Describe(summary.max) + " V)");
  }
  return summary;
}

// The smallest float >= vref: for a float x, x >= vref exactly when x >= this threshold.
float ThresholdAsFloat(double vref_v) {
  const float rounded = static_cast<float>(vref_v);
  return static_cast<double>(rounded) >= vref_v ? rounded : std::nextafter(rounded, kInf);
}

struct SumAbove {
  double sum = 0.0;  // of the samples >= the threshold
  std::int64_t count = 0;
};

template <typename Simd>
[[gnu::always_inline]] inline SumAbove SumAboveThreshold(const float* v, std::size_t n, float threshold) {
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
  return SumAboveThreshold<Avx2>(v, n, threshold);
}
[[gnu::target("avx512f")]] SumAbove SumAboveThresholdAvx512(const float* v, std::size_t n, float threshold) {
  return SumAboveThreshold<Avx512>(v, n, threshold);
}

// Step 1 from the window's sum: the samples below the mean sum to the rest.
LevelStats LevelsFromSum(std::span<const float> window_v, double sum) {
  const double mean = sum / static_cast<double>(window_v.size());
  const float threshold = ThresholdAsFloat(mean);
  const float* v = window_v.data();
  const std::size_t n = window_v.size();
  const SumAbove above = Path() == SimdPath::kAvx512 ? SumAboveThresholdAvx512(v, n, threshold)
                         : Path() == SimdPath::kAvx2 ? SumAboveThresholdAvx2(v, n, threshold)
                                                     : SumAboveThreshold<Sse2>(v, n, threshold);
  const auto count_below = static_cast<std::int64_t>(window_v.size()) - above.count;
  if (above.count == 0 || count_below == 0) return LevelStats{mean, 0.0};  // a constant window
  const double mean_above = above.sum / static_cast<double>(above.count);
  const double mean_below = (sum - above.sum) / static_cast<double>(count_below);
  return LevelStats{0.5 * (mean_above + mean_below), mean_above - mean_below};
}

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
  float* slot_upper;       // per slot: smallest value >= the threshold so far
  float* slot_lower;       // per slot: largest value below it so far
};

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

// Folds rows of segments into per-slot extremes, Simd::kPointsPerPass points of a vector of
// segments at a time.
template <typename Simd>
[[gnu::always_inline]] inline void FoldRows(const FoldJob& job) {
  constexpr int kPass = Simd::kPointsPerPass;
  for (std::size_t segment = 0; segment < job.padded_segments; segment += Simd::kLanes) {
    std::size_t point = 0;
    for (; point + kPass <= job.points_per_segment; point += kPass) FoldPoints<Simd, kPass>(job, segment, point);
    FoldLastPoints<Simd, kPass>(job, segment, point, job.points_per_segment - point);
  }
}
[[gnu::target("avx2")]] void FoldRowsAvx2(const FoldJob& job) { FoldRows<Avx2>(job); }
// flatten: Avx512::Fold (built for AVX-512) is inlined here, where the target allows it.
[[gnu::target("avx512f"), gnu::flatten]] void FoldRowsAvx512(const FoldJob& job) { FoldRows<Avx512>(job); }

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

template <typename Simd>
[[gnu::always_inline]] inline BestStart FindBestStart(const double* upper, const double* lower, int n) {
  using Doubles = typename Simd::Doubles;
  constexpr int kLanes = static_cast<int>(Simd::kDoubleLanes);
  constexpr int kLengthsPerCheck = 4;  // how often a block tests whether it can stop
  const Doubles inf = Doubles{} + std::numeric_limits<double>::infinity();
  BestStart best;
  for (int first = 0; first < n; first += kLanes) {
    const Doubles upper_before = Load<Doubles>(upper + first + n - 1), lower_before = Load<Doubles>(lower + first + n - 1);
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
  return FindBestStart<Avx2>(upper, lower, n);
}
[[gnu::target("avx512f")]] BestStart FindBestStartAvx512(const double* upper, const double* lower, int n) {
  return FindBestStart<Avx512>(upper, lower, n);
}

struct Run {
  int start = 0;
  int length = 0;
  double min_upper = 0.0;
  double max_lower = 0.0;
  double length_times_opening = -1.0;  // the area in units of w x volts
};

// The maximal circular run of step 5 with its tie-breaking (smallest start, then shortest): the
// best start, then its shortest run that reaches the best key, found as the definition scores it.
Run FindMaximalRun(std::span<const double> upper, std::span<const double> lower, int n) {
  const BestStart best = Path() == SimdPath::kAvx512 ? FindBestStartAvx512(upper.data(), lower.data(), n)
                         : Path() == SimdPath::kAvx2 ? FindBestStartAvx2(upper.data(), lower.data(), n)
                                                     : FindBestStart<Sse2>(upper.data(), lower.data(), n);
  Run run{.start = best.start, .length = 0, .length_times_opening = best.key};
  double min_upper = std::numeric_limits<double>::infinity(), max_lower = -min_upper;
  for (int length = 1; length <= n; ++length) {
    min_upper = std::min(min_upper, upper[best.start + length - 1]);
    max_lower = std::max(max_lower, lower[best.start + length - 1]);
    if (length * (min_upper - max_lower) == best.key) {
      run.length = length;
      run.min_upper = min_upper;
      run.max_lower = max_lower;
      break;
    }
  }
  return run;
}

}  // namespace

bool EyeOptions::IsValid(std::string* error, const EyeOptionNames& names) const {
  const auto fail = [&](const std::string& problem) {
    *error = problem;
    return false;
  };
  const auto outside = [](const std::string& name, double value, double lo, double hi, const std::string& why) {
    return name + " = " + Describe(value) + " is outside [" + Describe(lo) + ", " + Describe(hi) + "] ps" + why;
  };
  // Negated comparisons: NaN is outside every range.
  if (!(dt_ps >= kMinDtPs && dt_ps <= kMaxDtPs)) return fail(outside(names.dt_ps, dt_ps, kMinDtPs, kMaxDtPs, ""));
  if (!(ui_ps >= kMinUiPs && ui_ps <= kMaxUiPs)) return fail(outside(names.ui_ps, ui_ps, kMinUiPs, kMaxUiPs, ""));
  if (!(resolution_ps >= kMinEyeResolutionPs && resolution_ps <= ui_ps)) {
    return fail(outside(names.resolution_ps, resolution_ps, kMinEyeResolutionPs, ui_ps,
                        resolution_ps < kMinEyeResolutionPs ? " (the eye's floor, docs/physics.md 4.6)"
                                                            : " (at most " + names.ui_ps + ")"));
  }
  if (!(mask_width_ps > 0.0 && std::isfinite(mask_width_ps))) {
    return fail(names.mask_width_ps + " must be a positive finite number, got " + Describe(mask_width_ps));
  }
  if (mask_width_ps > ui_ps) {
    return fail(names.ui_ps + " = " + Describe(ui_ps) + " ps is narrower than " + names.mask_width_ps + " (" +
                Describe(mask_width_ps) + " ps): the UI must be at least the mask width");
  }
  if (!(mask_half_height_v > 0.0 && std::isfinite(mask_half_height_v))) {
    return fail(names.mask_half_height_v + " must be a positive finite number, got " + Describe(mask_half_height_v));
  }
  if (vref_v && !std::isfinite(*vref_v)) return fail(names.vref + " must be finite, got " + Describe(*vref_v));
  const std::optional<detail::TimeBase> base = MakeTimeBase(*this, names, error);
  if (!base) return false;
  if (CeilDiv(base->ui, base->resolution) > kMaxEyeColumns) {
    return fail(names.ui_ps + " / " + names.resolution_ps + " = " + Describe(ui_ps) + " / " + Describe(resolution_ps) +
                " gives more than " + std::to_string(kMaxEyeColumns) + " columns: the resolution must be at least " +
                Describe(ui_ps / kMaxEyeColumns) + " ps");
  }
  return true;
}

EyeAnalyzer::EyeAnalyzer(const EyeOptions& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  std::string unused;
  ticks_ = *MakeTimeBase(options_, {}, &unused);
  n_columns_ = static_cast<int>(CeilDiv(ticks_.ui, ticks_.resolution));
  // k = ceil(mask width / w) with w = UI / N.
  mask_columns_ = static_cast<int>(CeilDiv(Int128{ticks_.mask_width} * n_columns_, ticks_.ui));
  upper_.resize(n_columns_);
  lower_.resize(n_columns_);
  run_upper_.resize(2 * n_columns_ + kMaxDoubleLanes);
  run_lower_.resize(2 * n_columns_ + kMaxDoubleLanes);
}

void EyeAnalyzer::BuildFoldPlan(std::size_t window_samples) {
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
        "eye: a window of " + std::to_string(window_samples) + " samples at dt = " + Describe(options_.dt_ps) +
        " ps needs " + Describe(static_cast<double>(n_slots_needed)) + " interpolation slots on the " +
        Describe(options_.resolution_ps) + " ps grid, more than " + std::to_string(kMaxFoldSlots) +
        ": use a shorter window or a coarser resolution");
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
      plan.slot_fraction[slot] =
          static_cast<float>(static_cast<double>(t - segment_start) / static_cast<double>(dt));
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

void EyeAnalyzer::FoldWindow(std::span<const float> window_v, float threshold_v) {
  const FoldPlan& plan = plan_;
  std::fill(slot_upper_.begin(), slot_upper_.end(), kInf);
  std::fill(slot_lower_.begin(), slot_lower_.end(), -kInf);
  const auto fold = [&](const float* first_row, std::size_t n_rows) {
    const FoldJob job{.first_row = first_row,
                      .row_stride = plan.segments_per_row,
                      .n_rows = n_rows,
                      .padded_segments = plan.padded_segments,
                      .points_per_segment = plan.points_per_segment,
                      .fractions = plan.slot_fraction.data(),
                      .threshold_v = threshold_v,
                      .slot_upper = slot_upper_.data(),
                      .slot_lower = slot_lower_.data()};
    Path() == SimdPath::kAvx512 ? FoldRowsAvx512(job) : Path() == SimdPath::kAvx2 ? FoldRowsAvx2(job) : FoldRows<Sse2>(job);
  };
  fold(window_v.data(), plan.direct_rows);
  if (plan.copied_rows > 0) {
    std::copy(window_v.begin() + static_cast<std::ptrdiff_t>(plan.direct_rows * plan.segments_per_row),
              window_v.end(), fold_tail_.begin());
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
    upper_[column] = upper;
    lower_[column] = lower;
  }
  // The grid point on the last sample (if any) belongs to no segment.
  if (plan.last_sample_column) {
    const float value = window_v.back();
    float& upper = upper_[*plan.last_sample_column];
    float& lower = lower_[*plan.last_sample_column];
    if (value >= threshold_v) upper = std::min(upper, value);
    else lower = std::max(lower, value);
  }
}

EyeResult EyeAnalyzer::Analyze(std::span<const float> window_v) {
  const std::size_t n_samples = window_v.size();
  if (n_samples < 2 || Int128(n_samples - 1) * ticks_.dt < Int128{2} * ticks_.ui) {
    throw std::invalid_argument("eye: the window of " + std::to_string(n_samples) + " samples spans " +
                                Describe(n_samples < 2 ? 0.0 : static_cast<double>(n_samples - 1) * options_.dt_ps) +
                                " ps, shorter than two UIs (" + Describe(2.0 * options_.ui_ps) + " ps)");
  }
  const SampleSummary summary = Summarize(window_v);
  EyeResult result;
  result.n_columns = n_columns_;
  result.mask_columns = mask_columns_;
  if (summary.min == summary.max) {  // a constant window has no eye
    std::fill(upper_.begin(), upper_.end(), summary.max);
    std::fill(lower_.begin(), lower_.end(), summary.min);
    result.levels = LevelStats{summary.min, 0.0};
    result.vref_mv = kMilli * options_.vref_v.value_or(summary.min);
    result.center_mv = result.vref_mv;
    return result;
  }
  result.levels = LevelsFromSum(window_v, summary.sum);
  const double vref_v = options_.vref_v.value_or(result.levels.vref_v);
  result.vref_mv = kMilli * vref_v;

  if (plan_.window_samples != n_samples) BuildFoldPlan(n_samples);
  FoldWindow(window_v, ThresholdAsFloat(vref_v));
  // Step 4's fallbacks: no value on one side of vref leaves that bound at the window's extreme.
  for (int j = 0; j < n_columns_; ++j) {
    if (upper_[j] == kInf) upper_[j] = summary.max;
    if (lower_[j] == -kInf) lower_[j] = summary.min;
  }

  for (std::size_t copy = 0; copy < run_upper_.size(); copy += upper_.size()) {
    const auto count = static_cast<std::ptrdiff_t>(std::min(upper_.size(), run_upper_.size() - copy));
    std::copy(upper_.begin(), upper_.begin() + count, run_upper_.begin() + static_cast<std::ptrdiff_t>(copy));
    std::copy(lower_.begin(), lower_.begin() + count, run_lower_.begin() + static_cast<std::ptrdiff_t>(copy));
  }
  const Run run = FindMaximalRun(run_upper_, run_lower_, n_columns_);
  const double column_width_ps = options_.ui_ps / n_columns_;
  const int n = n_columns_;
  const int center = (run.start + (run.length - 1) / 2) % n;
  const double center_v = 0.5 * (run.min_upper + run.max_lower);
  result.window_area_mv_ps = kMilli * column_width_ps * run.length_times_opening;
  result.run_start = run.start;
  result.run_length = run.length;
  result.center_column = center;
  result.center_ps = (center + 0.5) * column_width_ps;
  result.center_mv = kMilli * center_v;
  result.eye_height_mv = kMilli * (static_cast<double>(upper_[center]) - lower_[center]);

  // Eye width: the longest circular run of columns around the centre that stays open at y_c.
  const auto open_at_center = [&](int j) { return lower_[j] < center_v && center_v < upper_[j]; };
  const auto next = [n](int j) { return j + 1 == n ? 0 : j + 1; };  // circular neighbours
  const auto previous = [n](int j) { return j == 0 ? n - 1 : j - 1; };
  int open_columns = 0;
  if (open_at_center(center)) {
    open_columns = 1;
    for (int j = next(center); open_columns < n && open_at_center(j); j = next(j)) ++open_columns;
    for (int j = previous(center); open_columns < n && open_at_center(j); j = previous(j)) ++open_columns;
  }
  result.eye_width_ps = open_columns * column_width_ps;

  // Mask: k columns centred on c must clear y_c ± the mask half height. The margin is the half
  // height the mask could have and still pass (the drive-strength training aims at it).
  const int first_mask_column = ((center - (mask_columns_ - 1) / 2) % n + n) % n;
  bool mask_clear = result.window_area_mv_ps > 0.0;
  double margin_v = std::numeric_limits<double>::infinity();
  for (int i = 0, j = first_mask_column; i < mask_columns_; ++i, j = next(j)) {
    mask_clear = mask_clear && lower_[j] <= center_v - options_.mask_half_height_v &&
                 upper_[j] >= center_v + options_.mask_half_height_v;
    margin_v = std::min({margin_v, upper_[j] - center_v, center_v - lower_[j]});
  }
  result.mask_pass = mask_clear;
  result.mask_margin_mv = 1e3 * margin_v;
  return result;
}

EyeResult AnalyzeEye(std::span<const float> window_v, const EyeOptions& options) {
  EyeAnalyzer analyzer(options);
  return analyzer.Analyze(window_v);
}

LevelStats ComputeLevels(std::span<const float> window_v) {
  const SampleSummary summary = Summarize(window_v);
  if (summary.min == summary.max) return LevelStats{summary.min, 0.0};
  return LevelsFromSum(window_v, summary.sum);
}

std::optional<double> ImprovementPercent(double raw_area_mv_ps, double equalized_area_mv_ps) {
  if (!(raw_area_mv_ps >= kMinRawAreaMvPs)) return std::nullopt;
  return 100.0 * (equalized_area_mv_ps - raw_area_mv_ps) / raw_area_mv_ps;
}

}  // namespace eqbench::eye
