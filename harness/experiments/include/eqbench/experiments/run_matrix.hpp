// The run matrix of an experiment: one cell per trial, in a canonical order, each with a stable
// run_id and a seed derived from its identity alone (docs/experiments.md, "Run matrix").
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "eqbench/experiments/experiment.hpp"

namespace eqbench::experiments {

// One trial: a method row on an equalizer, for one repetition, objective evaluator and split.
struct RunCell {
  std::size_t index = 0;   // position in the canonical order
  std::string run_id;      // 16 hex digits naming everything the trial's result depends on
  std::uint64_t seed = 0;  // 63 bits: fits a signed 64-bit integer (TOML, SQLite)
  MethodRow row;
  std::string equalizer;
  std::size_t split = 0;  // index into Experiment::splits
  std::string objective;
  std::string scoring;
  std::uint64_t repetition = 0;
  bool plugin_missing = false;  // kept in the matrix (indices and shards stay put), not run
};

// The cells in canonical order: split, objective evaluator, equalizer, row (methods and their
// variants in file order), repetition; the last varies fastest.
std::vector<RunCell> BuildRunMatrix(const Experiment& experiment);

// A cell's seed: SHA-256 of its identity (master seed, row label and canonical options JSON,
// equalizer, train and test units, repetition) and nothing else, so it does not depend on the
// order of the file, of execution, on --jobs or on sharding.
std::uint64_t CellSeed(std::uint64_t master_seed, const MethodRow& row, std::string_view equalizer,
                       const DataSplit& split, std::uint64_t repetition);

// Options as the seed and run_id hash them: compact JSON with object keys sorted.
std::string CanonicalJson(const nlohmann::json& value);

// `--shard k/n`: the cells whose canonical index i satisfies i mod n = k - 1.
struct ShardSpec {
  int index = 1;  // k, 1-based
  int count = 1;  // n

  // Parses "k/n" (decimal, 1 <= k <= n); throws InputError("--shard", reason) otherwise.
  static ShardSpec Parse(std::string_view text);
  bool IsValid(std::string* error) const;
  // The shard (1..n) that runs the cell at `cell_index`.
  int ShardOf(std::size_t cell_index) const { return static_cast<int>(cell_index % count) + 1; }
  bool Takes(std::size_t cell_index) const { return ShardOf(cell_index) == index; }
  std::string ToString() const;  // "k/n"
};

std::vector<RunCell> CellsOfShard(const std::vector<RunCell>& cells, const ShardSpec& shard);

// The `eqbench run --dry-run` table: a summary, the missing plugins, and one line per cell
// (index, run_id, method, variant, equalizer, repetition, seed, shard; split and objective when
// the experiment has more than one), cells outside `shard` marked as skipped.
std::string RenderRunMatrix(const Experiment& experiment, const std::vector<RunCell>& cells,
                            const ShardSpec& shard = {});

}  // namespace eqbench::experiments
