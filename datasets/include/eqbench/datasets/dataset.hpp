// A dataset folder: manifest.toml plus per unit d_i.npy and d_o.npy (float32, numpy-readable).
// Layout and manifest keys are documented in docs/datasets.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "eqbench/datasets/generator.hpp"
#include "eqbench/datasets/signal.hpp"

namespace eqbench {

inline constexpr int kDatasetFormatVersion = 1;

struct UnitInfo {
  int unit = 0;
  std::string corner;            // "nominal" or "shifted"
  std::string channel_source;    // "synthetic" or the Touchstone file name
  std::size_t samples = 0;
  std::string d_i_file;          // relative to the dataset folder
  std::string d_o_file;
  std::string d_i_sha256;        // of the .npy file, as `sha256sum` prints it
  std::string d_o_sha256;
  double tx_swing_v = 0.0;       // the trained driver swing
  ChannelParams params;
};

struct DatasetManifest {
  int format_version = kDatasetFormatVersion;
  int generator_version = kGeneratorVersion;  // the generator that wrote it (1 when the manifest predates the key)
  std::string preset;
  std::uint64_t seed = 0;
  double dt_ps = kDefaultDtPs;
  double ui_ps = kDdr5UiPs;
  std::string channel_file;      // empty for the synthetic channel
  std::vector<UnitInfo> units;

  // One checksum for the whole dataset: SHA-256 over the units' file checksums in order.
  std::string Checksum() const;
};

// Generates every unit of `config` and writes the folder `dir` (created if needed). The files are
// written under a temporary folder beside `dir` and renamed into place at the end, so a failure
// leaves nothing half-written. `progress(done, total)` is called after each unit.
// Throws InputError if `dir` exists and is not empty, or cannot be written.
DatasetManifest WriteSyntheticDataset(const std::filesystem::path& dir, const GeneratorConfig& config,
                                      const std::function<void(int, int)>& progress = {});

// The windows a dataset is cut into: zero-copy views of `length` samples starting every `stride`
// samples; `count` = 0 takes every window that fits, otherwise the first `count` of them.
struct WindowSpec {
  std::size_t length = kWindowSamples;
  std::size_t stride = 1;
  std::size_t count = 0;

  bool IsValid(std::string* error) const;
  // Offsets of the windows in a record of `samples` samples.
  std::vector<std::size_t> Offsets(std::size_t samples) const;
  // A short name used to cache per-spec results, e.g. "len10000-stride1-all".
  std::string Key() const;
};

// How each unit's record is cut into three disjoint, consecutive segments (docs/experiments.md,
// "Segments"): training windows of the learning methods in the first `train` fraction of the
// samples, validation windows (early stopping) in the next `validation` fraction, and the scored
// windows in the rest. A window lies wholly inside its segment, so no sample is in two of them.
// train = 0 is the unsegmented layout: training, validation and scored windows all come from the
// whole record (and may share samples); reports say so.
struct RecordSegments {
  double train = 0.0;
  double validation = 0.0;

  struct Range {
    std::size_t begin = 0;  // first sample
    std::size_t end = 0;    // one past the last
    std::size_t size() const { return end - begin; }
  };
  bool segmented() const { return train > 0.0; }
  bool IsValid(std::string* error) const;
  // The segments of a record of `samples` samples (unsegmented: each is the whole record).
  Range Training(std::size_t samples) const;
  Range Validation(std::size_t samples) const;
  Range Scored(std::size_t samples) const;
  bool operator==(const RecordSegments&) const = default;
};

// The offsets of `spec`'s windows inside `range` of a record: range.begin + spec's offsets.
std::vector<std::size_t> OffsetsIn(const WindowSpec& spec, RecordSegments::Range range);

// `count` windows of `length` samples spread evenly over `range` (the first at its start, the last
// ending at its end; distinct start samples), or every start when fewer fit. Empty when none fits.
std::vector<std::size_t> EvenlySpacedOffsets(RecordSegments::Range range, std::size_t length, std::size_t count);

// A loaded dataset. Records are read once and kept in memory; windows are spans into them.
class Dataset {
 public:
  // Reads and checks manifest.toml (keys, types, format version) and every unit file against its
  // checksum. Throws InputError naming the file (and manifest line/key) on any problem.
  static Dataset Load(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  const DatasetManifest& manifest() const { return manifest_; }
  int unit_count() const { return static_cast<int>(manifest_.units.size()); }
  // 1-based unit numbers; throw InputError for an unknown unit.
  const UnitInfo& unit_info(int unit) const;
  std::span<const float> d_o(int unit) const;
  std::span<const float> d_i(int unit) const;
  // The window at `offset` of unit `unit`'s d_o; throws InputError when it does not fit.
  std::span<const float> Window(int unit, std::size_t offset, std::size_t length = kWindowSamples) const;

 private:
  std::filesystem::path dir_;
  DatasetManifest manifest_;
  std::vector<std::vector<float>> d_o_;
  std::vector<std::vector<float>> d_i_;
};

// Hex SHA-256 of a file's bytes (OpenSSL), as `sha256sum` prints it.
std::string Sha256OfFile(const std::filesystem::path& path);
std::string Sha256OfBytes(std::span<const std::byte> bytes);

}  // namespace eqbench
