// A label as a name part of table ids and export folders: lower-case letters and digits, every
// other run of characters one '-', none at either end; `fallback` when nothing is left.
#pragma once

#include <cctype>
#include <string>

namespace eqbench::report::internal {

inline std::string Slug(const std::string& label, const std::string& fallback) {
  std::string slug;
  for (char c : label) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      slug += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else if (!slug.empty() && slug.back() != '-') {
      slug += '-';
    }
  }
  while (!slug.empty() && slug.back() == '-') slug.pop_back();
  return slug.empty() ? fallback : slug;
}

}  // namespace eqbench::report::internal
