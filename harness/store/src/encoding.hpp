// How record values are written to columns and read back (docs/store.md, "Encodings").
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "eqbench/store/store.hpp"

namespace eqbench::store::detail {

// ISO 8601 UTC with milliseconds: "2024-05-01T12:34:56.789Z".
std::string FormatTimestamp(Timestamp time);
std::optional<Timestamp> ParseTimestamp(std::string_view text);

std::optional<TrialStatus> ParseTrialStatus(std::string_view text);

// `text` as a canonical JSON object (sorted keys, no spaces), or nothing when it is not one.
std::optional<std::string> CanonicalJsonObject(std::string_view text);

// The params column: a BLOB of the doubles' IEEE 754 bytes, little-endian (the file format on
// every machine eqbench builds on); nothing when its length is not a whole number of doubles.
std::optional<std::vector<double>> DoublesFromBlob(std::span<const std::byte> blob);

// The best_so_far column: the same BLOB of doubles, (evaluation, best area) pairs in order; nothing
// when its length is not a whole number of pairs or an evaluation is not a whole number.
std::vector<double> TraceToDoubles(const std::vector<TracePoint>& trace);
std::optional<std::vector<TracePoint>> TraceFromBlob(std::span<const std::byte> blob);

}  // namespace eqbench::store::detail
