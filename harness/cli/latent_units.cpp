#include "latent_units.hpp"

#include <algorithm>
#include <charconv>
#include <sstream>

#include <fmt/format.h>

#include "eqbench/datasets/input_error.hpp"

namespace eqbench::cli {

namespace {

bool ParseInt(const std::string& text, int* value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *value);
  return ec == std::errc() && ptr == end;
}

}  // namespace

std::vector<int> ParseUnitList(const std::string& text, const std::string& flag, int unit_count) {
  std::vector<int> units;
  std::stringstream in(text);
  std::string item;
  auto bad = [&] {
    return InputError(flag, fmt::format("'{}' is not a list of units (like 1-6, 7,8 or 1-3,5)", text));
  };
  while (std::getline(in, item, ',')) {
    const std::size_t dash = item.find('-');
    int first = 0;
    int last = 0;
    if (dash == std::string::npos) {
      if (!ParseInt(item, &first)) throw bad();
      last = first;
    } else if (!ParseInt(item.substr(0, dash), &first) || !ParseInt(item.substr(dash + 1), &last) || last < first) {
      throw bad();
    }
    for (int unit = first; unit <= last; ++unit) {
      if (unit < 1 || unit > unit_count)
        throw InputError(flag, fmt::format("unit {} is not in the dataset (units 1..{})", unit, unit_count));
      if (std::find(units.begin(), units.end(), unit) != units.end())
        throw InputError(flag, fmt::format("unit {} is listed twice", unit));
      units.push_back(unit);
    }
  }
  if (units.empty()) throw bad();
  return units;
}

}  // namespace eqbench::cli
