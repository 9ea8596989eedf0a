#include "rank_stability.hpp"

#include <algorithm>
#include <limits>
#include <set>

#include "eqbench/sdk/rng.hpp"

namespace eqbench::report::internal {

namespace {

// Rank 1 for the largest mean; equal means share the better rank; rows without a mean are unranked.
std::vector<std::optional<int>> Ranks(const std::vector<std::optional<double>>& means) {
  std::vector<std::optional<int>> ranks(means.size());
  for (std::size_t i = 0; i < means.size(); ++i) {
    if (!means[i]) continue;
    int better = 0;
    for (const std::optional<double>& other : means)
      if (other && *other > *means[i]) ++better;
    ranks[i] = better + 1;
  }
  return ranks;
}

}  // namespace

RankStability BootstrapRanks(const std::vector<GroupSums>& rows, std::size_t resamples, std::uint64_t seed) {
  std::set<int> unit_set;
  std::set<std::uint64_t> seed_set;
  std::vector<std::optional<double>> observed(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    double sum = 0.0;
    std::size_t count = 0;
    for (const auto& [key, value] : rows[r].groups) {
      unit_set.insert(key.first);
      seed_set.insert(key.second);
      sum += value.first;
      count += value.second;
    }
    if (count > 0) observed[r] = sum / static_cast<double>(count);
  }
  RankStability result;
  result.rank = Ranks(observed);
  result.keep_rank.assign(rows.size(), std::nullopt);
  const auto ranked = std::count_if(observed.begin(), observed.end(), [](const auto& m) { return m.has_value(); });
  if (ranked < 2 || resamples == 0) return result;

  const std::vector<int> units(unit_set.begin(), unit_set.end());
  const std::vector<std::uint64_t> seeds(seed_set.begin(), seed_set.end());
  std::vector<std::size_t> kept(rows.size(), 0);
  sdk::Rng rng(seed);
  std::map<int, int> unit_weight;
  std::map<std::uint64_t, int> seed_weight;
  std::vector<std::optional<double>> means(rows.size());
  for (std::size_t b = 0; b < resamples; ++b) {
    unit_weight.clear();
    seed_weight.clear();
    for (std::size_t i = 0; i < units.size(); ++i) ++unit_weight[units[rng.UniformInt(units.size())]];
    for (std::size_t i = 0; i < seeds.size(); ++i) ++seed_weight[seeds[rng.UniformInt(seeds.size())]];
    for (std::size_t r = 0; r < rows.size(); ++r) {
      if (!observed[r]) {
        means[r].reset();
        continue;
      }
      double sum = 0.0, count = 0.0;
      for (const auto& [key, value] : rows[r].groups) {
        const auto u = unit_weight.find(key.first);
        const auto s = seed_weight.find(key.second);
        if (u == unit_weight.end() || s == seed_weight.end()) continue;
        const double weight = static_cast<double>(u->second * s->second);
        sum += weight * value.first;
        count += weight * static_cast<double>(value.second);
      }
      // A row with no window in this draw ranks below every row that has one.
      means[r] = count > 0.0 ? sum / count : -std::numeric_limits<double>::infinity();
    }
    const std::vector<std::optional<int>> ranks = Ranks(means);
    for (std::size_t r = 0; r < rows.size(); ++r)
      if (result.rank[r] && ranks[r] == result.rank[r]) ++kept[r];
  }
  for (std::size_t r = 0; r < rows.size(); ++r)
    if (result.rank[r]) result.keep_rank[r] = static_cast<double>(kept[r]) / static_cast<double>(resamples);
  return result;
}

}  // namespace eqbench::report::internal
