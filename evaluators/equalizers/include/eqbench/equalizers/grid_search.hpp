// An exhaustive coarse grid over [0,1]^d scored by the true eye: the reference point for dataset
// calibration and the eye report. (Optimizers are plugins; this is a measuring tool.)
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "eqbench/equalizers/equalizer.hpp"
#include "eqbench/eye/eye.hpp"

namespace eqbench::equalizers {

struct GridSearchResult {
  std::vector<double> params;   // the best grid point
  double area_mv_ps = 0.0;      // its equalized window area
  std::size_t evaluations = 0;  // levels^d
};

// Tries every point of the grid {0, 1/(levels-1), ..., 1}^d (odd `levels` include 0.5, the
// no-equalization tap) and keeps the largest window area; ties keep the first point in
// lexicographic order. Throws std::invalid_argument for levels < 2 or more than 10^6 points.
GridSearchResult CoarseGridSearch(Equalizer& equalizer, std::span<const float> window, int levels,
                                  eye::EyeAnalyzer& analyzer);

}  // namespace eqbench::equalizers
