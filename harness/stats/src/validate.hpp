// Input checks shared by the statistics (internal): precise std::invalid_argument messages.
#pragma once

#include <cstddef>
#include <span>
#include <string_view>

namespace eqbench::stats::detail {

// Throws unless x has at least `min_size` values, all finite: "<what>: needs at least 2 values, got 1".
void RequireSample(std::string_view what, std::span<const double> x, std::size_t min_size);

// Throws unless a and b have the same length (>= min_pairs) and only finite values.
void RequirePairs(std::string_view what, std::span<const double> a, std::span<const double> b, std::size_t min_pairs);

}  // namespace eqbench::stats::detail
