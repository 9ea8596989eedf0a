// Numbers in the eye's error messages (internal to evaluators/eye).
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <string>

namespace eqbench::eye::internal {

// The shortest text that reads back as `value`, without an exponent from 1e-4 to 1e16 ("0.1",
// "100000", "1e+30", "nan").
inline std::string Describe(double value) {
  std::array<char, 400> text{};  // the longest fixed text of a double below 1e16 fits
  const double magnitude = std::abs(value);
  const bool fixed = magnitude == 0.0 || (magnitude >= 1e-4 && magnitude < 1e16);
  const auto end = fixed ? std::to_chars(text.data(), text.data() + text.size(), value, std::chars_format::fixed).ptr
                         : std::to_chars(text.data(), text.data() + text.size(), value).ptr;
  return std::string(text.data(), end);
}

}  // namespace eqbench::eye::internal
