// How stable a table's ordering is: the bootstrap probability that each row keeps the rank of its
// Mean when the DRAM units and the seeds behind the table are resampled (docs/reports.md, "Rank
// stability"). A reader sees which orderings the data support and which are noise.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "comparisons.hpp"

namespace eqbench::report::internal {

// One row's windows grouped by (unit, repetition): their improvements' sum and count.
struct GroupSums {
  std::map<GroupKey, std::pair<double, std::size_t>> groups;
};

struct RankStability {
  std::vector<std::optional<int>> rank;          // 1 = best Mean; empty for a row without windows
  std::vector<std::optional<double>> keep_rank;  // the fraction of resamples in which it holds that rank
};

// Ranks the rows by their pooled Mean (ties share the better rank) and, over `resamples` bootstrap
// draws of the units (with replacement) and, independently, of the repetitions (with replacement),
// counts how often each row holds its rank among the rows with results. A draw pools every window
// of the drawn (unit, repetition) pairs, counted with multiplicity; a row with no window in a draw
// ranks last. Needs at least two rows with results; otherwise every keep_rank is empty.
RankStability BootstrapRanks(const std::vector<GroupSums>& rows, std::size_t resamples, std::uint64_t seed);

}  // namespace eqbench::report::internal
