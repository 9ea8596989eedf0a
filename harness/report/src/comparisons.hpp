// The tests below a table: every row against the baseline, paired by DRAM unit or by (unit,
// seed), with Bonferroni and Holm adjustment over the comparisons of the block and notes on what
// the number of pairs allows (docs/reports.md, "Tests").
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "eqbench/report/report.hpp"

namespace eqbench::report::internal {

// A pair's key: (unit, repetition); the repetition is 0 when pairing by unit alone.
using GroupKey = std::pair<int, std::uint64_t>;
// The mean improvement of each group of one row.
using GroupMeans = std::map<GroupKey, double>;

struct RowGroups {
  std::string label;
  GroupMeans means;
};

// The block of tests of `rows` (table order, without the baseline) against `baseline`: pairs are
// the keys both have; differences are row minus baseline.
TestBlock PairedTests(Pairing pairing, const GroupMeans& baseline, const std::vector<RowGroups>& rows);

// The smallest two-sided p the exact Wilcoxon signed-rank test can give with n pairs (every
// difference of one sign, no ties): computed by the test itself, 2 / 2^n.
double SmallestExactWilcoxonP(std::size_t n);

}  // namespace eqbench::report::internal
