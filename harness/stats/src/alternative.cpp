#include "eqbench/stats/alternative.hpp"

namespace eqbench::stats {

std::string_view ToString(Alternative alternative) {
  switch (alternative) {
    case Alternative::kTwoSided: return "two-sided";
    case Alternative::kLess: return "less";
    case Alternative::kGreater: return "greater";
  }
  return "two-sided";
}

std::optional<Alternative> ParseAlternative(std::string_view text) {
  for (Alternative a : {Alternative::kTwoSided, Alternative::kLess, Alternative::kGreater}) {
    if (text == ToString(a)) return a;
  }
  return std::nullopt;
}

}  // namespace eqbench::stats
