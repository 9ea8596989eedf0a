#include "eqbench/stats/alternative.hpp"

#include "tails.hpp"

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
  return detail::ParseName(text, {Alternative::kTwoSided, Alternative::kLess, Alternative::kGreater});
}

}  // namespace eqbench::stats
