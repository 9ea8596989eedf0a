// The alternative hypothesis of a test, shared by the t-test, the Wilcoxon test and Pearson's r.
#pragma once

#include <optional>
#include <string_view>

namespace eqbench::stats {

// For paired tests the location is that of d = a - b: kLess tests "a tends to be smaller than b".
enum class Alternative {
  kTwoSided,  // location != 0
  kLess,      // location < 0
  kGreater,   // location > 0
};

// "two-sided", "less", "greater" (scipy's and R's spelling).
std::string_view ToString(Alternative alternative);
// The inverse of ToString; nullopt for any other text.
std::optional<Alternative> ParseAlternative(std::string_view text);

}  // namespace eqbench::stats
