// The eye's exact time base (docs/physics.md, "Exact time base"): r, dt, UI and the mask width as
// integers of one common tick, so that a point's column never depends on rounding. Internal to
// evaluators/eye.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "eqbench/eye/eye.hpp"

namespace eqbench::eye::internal {

__extension__ using Int128 = __int128;  // products of tick counts, only while planning

struct TimeBase {
  std::int64_t resolution = 0;
  std::int64_t dt = 0;
  std::int64_t ui = 0;
  std::int64_t mask_width = 0;
};

// Expresses r, dt, UI and the mask width as integers of one tick (1/D ps, D the least common
// denominator of their SimplestFraction), or explains why that is impossible.
std::optional<TimeBase> MakeTimeBase(const EyeOptions& options, const EyeOptionNames& names, std::string* error);

inline Int128 Gcd(Int128 a, Int128 b) {
  while (b != 0) a = std::exchange(b, a % b);
  return a;
}

inline Int128 CeilDiv(Int128 a, Int128 b) { return (a + b - 1) / b; }

// The column of a point at `ticks` from the first sample: floor(((t mod UI) / UI) N), exactly.
inline std::int32_t ColumnOf(Int128 ticks, const TimeBase& base, int n_columns) {
  return static_cast<std::int32_t>((ticks % base.ui) * n_columns / base.ui);
}

}  // namespace eqbench::eye::internal
