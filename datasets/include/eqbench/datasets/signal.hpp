// Signal conventions shared by every component: volts and picoseconds, and the bounds of the
// signals eqbench accepts (docs/physics.md §4.6 says why each bound is where it is).
#pragma once

#include <cstddef>

namespace eqbench {

inline constexpr double kDefaultDtPs = 10.0;          // sampling interval of every record
inline constexpr double kDdr5UiPs = 156.25;           // 6400 Mbps: 15.625 samples per UI (not an integer)
inline constexpr std::size_t kWindowSamples = 10000;  // n_x of the paper

// Sample spacings eqbench handles: 0.1 ps (a 10 TS/s simulation) to 1 ns (a 1 GS/s scope). A CSV
// time column without a unit is taken as seconds only when its step lies in this range.
inline constexpr double kMinDtPs = 0.1;
inline constexpr double kMaxDtPs = 1000.0;

// Unit intervals: 1 ps to 100 ns (10 Tb/s to 10 Mb/s).
inline constexpr double kMinUiPs = 1.0;
inline constexpr double kMaxUiPs = 100000.0;

// The finest interpolation grid of the eye: 0.01 ps, a hundredth of the paper's 1 ps grid; finer
// grids change the window area by less than 0.005 % and cost ~1/r^2 (docs/physics.md 4.6).
inline constexpr double kMinEyeResolutionPs = 0.01;

// The largest |sample| read as a signal, in volts: a DRAM or SerDes link swings about a volt, so a
// file beyond it is almost surely in millivolts (or not a waveform at all).
inline constexpr double kMaxAbsSignalV = 100.0;

// The longest waveform read: 2^26 samples (671 us at 10 ps), the longest record `data generate`
// makes.
inline constexpr std::size_t kMaxWaveformSamples = std::size_t{1} << 26;

}  // namespace eqbench
