// A list of 1-based units as a user writes it on the command line: "1-6", "7,8", "1-3,5".
#pragma once

#include <string>
#include <vector>

namespace eqbench::cli {

// The units of `text`, in order, each in 1..unit_count and none twice. Throws InputError(flag, ...)
// otherwise.
std::vector<int> ParseUnitList(const std::string& text, const std::string& flag, int unit_count);

}  // namespace eqbench::cli
