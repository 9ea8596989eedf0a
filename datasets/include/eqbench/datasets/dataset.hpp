// A dataset folder: manifest.toml plus per unit d_o.npy and (when known) d_i.npy (float32,
// numpy-readable), generated (`data generate`) or imported from captures (`data import`).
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

// 2: `source` ("generator" or "import"), imported units (no d_i, params or swing), per-unit
// channel files with their SHA-256, through path and loss. Version 1 manifests are still read.
inline constexpr int kDatasetFormatVersion = 2;

inline constexpr const char* kGeneratorSource = "generator";
inline constexpr const char* kImportSource = "import";
inline constexpr const char* kCaptureChannel = "capture";  // channel_source of an imported unit

struct UnitInfo {
  int unit = 0;
  std::string corner;          // "nominal" or "shifted"; "capture" for an imported unit
  std::string channel_source;  // "synthetic", the Touchstone file name, or "capture" (imported)
  ChannelFileInfo channel;     // a Touchstone unit's file checksum, through path and loss
  std::size_t samples = 0;
  std::string d_i_file;  // relative to the dataset folder; empty: no transmitted record
  std::string d_o_file;
  std::string d_i_sha256;  // of the .npy file, as `sha256sum` prints it
  std::string d_o_sha256;
  std::string capture_file;             // imported: the file the d_o record was read from (its name)
  std::string capture_sha256;           // imported: that file's SHA-256
  std::optional<double> tx_swing_v;     // generated: the trained driver swing
  std::optional<ChannelParams> params;  // generated: the drawn parameters

  bool has_input() const { return !d_i_file.empty(); }
};

struct DatasetManifest {
  int format_version = kDatasetFormatVersion;
  std::string source = kGeneratorSource;      // "generator" or "import"
  int generator_version = kGeneratorVersion;  // the generator that wrote it (1 when the manifest predates the key)
  std::string preset;                         // generated only
  std::uint64_t seed = 0;                     // generated only
  double dt_ps = kDefaultDtPs;
  double ui_ps = kDdr5UiPs;
  std::vector<UnitInfo> units;

  bool imported() const { return source == kImportSource; }
  // One checksum for the whole dataset: SHA-256 over the units' file checksums in order; for an
  // imported dataset the time base too (the same samples at another --dt-ps are other data; a
  // generated dataset's time base is the preset's, and its checksum predates this rule).
  std::string Checksum() const;
};

// Generates every unit of `config` and writes the folder `dir` (created if needed). The files are
// written under a temporary folder beside `dir` and renamed into place at the end, so a failure
// leaves nothing half-written. `progress(done, total)` is called after each unit.
// Throws InputError if `dir` exists and is not empty, or cannot be written.
DatasetManifest WriteSyntheticDataset(const std::filesystem::path& dir, const GeneratorConfig& config,
                                      const std::function<void(int, int)>& progress = {});

// What a dataset writer puts in its staging folder: each unit's records (WriteUnitRecord) and
// their UnitInfo in the manifest it returns; WriteDatasetFolder writes the manifest and moves the
// folder into place. Shared by the generator and the importer.
using StagedDatasetWriter = std::function<DatasetManifest(const std::filesystem::path& staging)>;
// Builds `dir` all-or-nothing through `write` (InputError when `dir` exists and is not empty, or
// cannot be written; on any failure the staging folder is removed and `dir` is not created).
DatasetManifest WriteDatasetFolder(const std::filesystem::path& dir, const StagedDatasetWriter& write);
// Writes one record of unit `info.unit` as <staging>/unit<k>/<name> and sets `file` and `sha256`.
void WriteUnitRecord(const std::filesystem::path& staging, int unit, std::span<const float> samples, const char* name,
                     std::string& file, std::string& sha256);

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
  std::span<const float> d_i(int unit) const;  // empty when the unit has no transmitted record
  // The d_i samples beside a d_o window (empty when the unit has no d_i record).
  std::span<const float> InputWindow(int unit, std::size_t offset, std::size_t length) const;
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
