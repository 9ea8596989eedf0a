// The bootstrap probability that a row keeps its rank (harness/report/src/rank_stability.cpp).
#include "rank_stability.hpp"

#include <gtest/gtest.h>

namespace eqbench::report::internal {
namespace {

// Units 1..8 x seeds 1..2, each (unit, seed) one window of `value(unit, seed)`.
template <typename Value>
GroupSums Row(Value value) {
  GroupSums row;
  for (int unit = 1; unit <= 8; ++unit)
    for (std::uint64_t seed = 1; seed <= 2; ++seed) row.groups[{unit, seed}] = {value(unit, seed), 1};
  return row;
}

TEST(RankStabilityTest, ARowBetterOnEveryUnitAlwaysKeepsItsRank) {
  const std::vector<GroupSums> rows = {Row([](int unit, std::uint64_t) { return 10.0 + unit; }),
                                       Row([](int unit, std::uint64_t) { return 50.0 + unit; }), GroupSums{}};
  const RankStability s = BootstrapRanks(rows, 2000, 7);
  ASSERT_EQ(s.rank.size(), 3u);
  EXPECT_EQ(s.rank[0], 2);
  EXPECT_EQ(s.rank[1], 1);
  EXPECT_FALSE(s.rank[2].has_value());  // no windows: unranked
  EXPECT_DOUBLE_EQ(*s.keep_rank[0], 1.0);
  EXPECT_DOUBLE_EQ(*s.keep_rank[1], 1.0);
  EXPECT_FALSE(s.keep_rank[2].has_value());
}

TEST(RankStabilityTest, RowsThatTradePlacesUnitByUnitAreACoinToss) {
  // A is ahead on odd units, B on even ones, by the same margin; A leads overall by a hair.
  const std::vector<GroupSums> rows = {Row([](int unit, std::uint64_t) { return unit % 2 == 1 ? 20.001 : 0.0; }),
                                       Row([](int unit, std::uint64_t) { return unit % 2 == 0 ? 20.0 : 0.0; })};
  const RankStability s = BootstrapRanks(rows, 4000, 11);
  EXPECT_EQ(s.rank[0], 1);
  EXPECT_EQ(s.rank[1], 2);
  EXPECT_GT(*s.keep_rank[0], 0.3);
  EXPECT_LT(*s.keep_rank[0], 0.7);
  // Two rows: A keeps first place exactly when B keeps second.
  EXPECT_NEAR(*s.keep_rank[0], *s.keep_rank[1], 1e-12);
}

TEST(RankStabilityTest, SeedsAreResampledToo) {
  // Equal on every unit; A wins under seed 1, B under seed 2: only the seed draw decides.
  const std::vector<GroupSums> rows = {Row([](int, std::uint64_t seed) { return seed == 1 ? 30.0 : 9.0; }),
                                       Row([](int, std::uint64_t seed) { return seed == 2 ? 30.0 : 10.0; })};
  const RankStability s = BootstrapRanks(rows, 4000, 3);
  EXPECT_EQ(s.rank[1], 1);  // 20.0 against 19.5
  // Seed draws {1,1}, {1,2}, {2,1}, {2,2}: B keeps first place in three of four.
  EXPECT_NEAR(*s.keep_rank[1], 0.75, 0.03);
}

TEST(RankStabilityTest, SameSeedSameProbabilities) {
  const std::vector<GroupSums> rows = {Row([](int unit, std::uint64_t seed) { return unit * 1.5 + seed; }),
                                       Row([](int unit, std::uint64_t seed) { return 12.0 - unit + seed; })};
  const RankStability a = BootstrapRanks(rows, 500, 9), b = BootstrapRanks(rows, 500, 9);
  EXPECT_EQ(a.keep_rank, b.keep_rank);
  EXPECT_FALSE(BootstrapRanks({rows[0]}, 500, 9).keep_rank[0].has_value());  // one row: nothing to rank against
}

}  // namespace
}  // namespace eqbench::report::internal
