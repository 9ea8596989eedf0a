#include "eqbench/datasets/dataset.hpp"

#include <openssl/evp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <system_error>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/waveform_io.hpp"

namespace eqbench {

namespace fs = std::filesystem;

namespace {

constexpr const char* kManifestName = "manifest.toml";
constexpr const char* kFormatName = "eqbench-dataset";

std::string HexDigest(const unsigned char* digest, unsigned length) {
  std::string hex;
  for (unsigned i = 0; i < length; ++i) hex += fmt::format("{:02x}", digest[i]);
  return hex;
}

std::vector<std::byte> ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "cannot open for reading");
  std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(chars.size());
  std::memcpy(bytes.data(), chars.data(), chars.size());
  return bytes;
}

std::string UnitFolder(int unit) { return fmt::format("unit{}", unit); }

toml::table ManifestToToml(const DatasetManifest& m) {
  toml::array units;
  for (const UnitInfo& u : m.units) {
    toml::table unit{{"unit", u.unit},
                     {"corner", u.corner},
                     {"channel_source", u.channel_source},
                     {"samples", static_cast<std::int64_t>(u.samples)},
                     {"d_o", u.d_o_file},
                     {"d_o_sha256", u.d_o_sha256}};
    if (u.has_input()) {
      unit.insert("d_i", u.d_i_file);
      unit.insert("d_i_sha256", u.d_i_sha256);
    }
    if (!u.channel.sha256.empty()) unit.insert("channel_sha256", u.channel.sha256);
    if (!u.channel.through.empty()) unit.insert("through", u.channel.through);
    if (u.channel.loss_db) unit.insert("loss_db_at_3p2ghz", *u.channel.loss_db);
    if (!u.capture_file.empty()) {
      unit.insert("capture", u.capture_file);
      unit.insert("capture_sha256", u.capture_sha256);
    }
    if (u.tx_swing_v) unit.insert("tx_swing_v", *u.tx_swing_v);
    if (u.params) {
      toml::table params;
      for (const ChannelParamDistribution& d : ChannelParamDistributions()) params.insert(d.name, (*u.params).*d.field);
      unit.insert("params", params);
    }
    units.push_back(std::move(unit));
  }
  toml::table root{{"format", kFormatName}, {"format_version", m.format_version}, {"source", m.source}};
  if (!m.imported()) {
    root.insert("generator_version", m.generator_version);
    root.insert("preset", m.preset);
    // TOML integers are signed 64-bit: the seed is stored as its bit pattern.
    root.insert("seed", static_cast<std::int64_t>(m.seed));
  }
  root.insert("dt_ps", m.dt_ps);
  root.insert("ui_ps", m.ui_ps);
  root.insert("checksum", m.Checksum());
  root.insert("unit", units);
  return root;
}

// Typed access to manifest keys with errors that name the file, line and key.
class ManifestReader {
 public:
  explicit ManifestReader(std::string file) : file_(std::move(file)) {}

  template <typename T>
  T Get(const toml::table& table, std::string_view key) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) throw InputError::AtLine(file_, Line(table), fmt::format("missing key '{}'", key));
    if constexpr (std::is_same_v<T, double>) {
      if (auto v = node->value<double>()) return *v;  // integers are accepted as doubles
    } else if (auto v = node->value_exact<T>()) {
      return *v;
    }
    throw InputError::AtLine(file_, Line(*node), fmt::format("key '{}' has the wrong type", key));
  }

  void RefuseUnknown(const toml::table& table, std::initializer_list<std::string_view> known) const {
    for (const auto& [key, node] : table) {
      if (std::find(known.begin(), known.end(), key.str()) == known.end())
        throw InputError::AtLine(file_, Line(node), fmt::format("unknown key '{}'", key.str()));
    }
  }

  std::size_t Line(const toml::node& node) const { return node.source().begin.line; }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

// Reads the manifest of either format version: 1 (generated, one channel_file for every unit) or 2
// (`source`; imported units; per-unit channel keys). Generated units need their swing and
// parameters, imported units must not have them.
DatasetManifest ManifestFromToml(const toml::table& root, const ManifestReader& r) {
  if (r.Get<std::string>(root, "format") != kFormatName)
    throw InputError::AtLine(r.file(), r.Line(*root.get("format")), "not an eqbench dataset manifest");
  DatasetManifest m;
  m.format_version = static_cast<int>(r.Get<std::int64_t>(root, "format_version"));
  if (m.format_version != 1 && m.format_version != kDatasetFormatVersion)
    throw InputError::AtLine(r.file(), r.Line(*root.get("format_version")),
                             fmt::format("format_version {} is not supported (this eqbench reads 1 and {})",
                                         m.format_version, kDatasetFormatVersion));
  if (m.format_version == 1) {
    r.RefuseUnknown(root, {"format", "format_version", "generator_version", "preset", "seed", "dt_ps", "ui_ps",
                           "channel_file", "checksum", "unit"});
    r.Get<std::string>(root, "channel_file");  // the units' channel_source names it
  } else {
    r.RefuseUnknown(root, {"format", "format_version", "source", "generator_version", "preset", "seed", "dt_ps",
                           "ui_ps", "checksum", "unit"});
    m.source = r.Get<std::string>(root, "source");
    if (m.source != kGeneratorSource && m.source != kImportSource)
      throw InputError::AtLine(r.file(), r.Line(*root.get("source")),
                               fmt::format("source '{}' is neither 'generator' nor 'import'", m.source));
  }
  if (m.imported()) {
    for (const char* key : {"generator_version", "preset", "seed"})
      if (const toml::node* node = root.get(key))
        throw InputError::AtLine(r.file(), r.Line(*node), fmt::format("key '{}' is for generated datasets only", key));
  } else {
    m.generator_version =
        root.contains("generator_version") ? static_cast<int>(r.Get<std::int64_t>(root, "generator_version")) : 1;
    m.preset = r.Get<std::string>(root, "preset");
    m.seed = static_cast<std::uint64_t>(r.Get<std::int64_t>(root, "seed"));
  }
  m.dt_ps = r.Get<double>(root, "dt_ps");
  m.ui_ps = r.Get<double>(root, "ui_ps");
  // The ranges of every signal eqbench reads (signal.hpp): an edited manifest is input too.
  const auto check_range = [&](const char* key, double value, double lo, double hi) {
    if (!(value >= lo && value <= hi))
      throw InputError::AtLine(r.file(), r.Line(*root.get(key)),
                               fmt::format("{} = {} is outside [{}, {}] ps", key, value, lo, hi));
  };
  check_range("dt_ps", m.dt_ps, kMinDtPs, kMaxDtPs);
  check_range("ui_ps", m.ui_ps, kMinUiPs, kMaxUiPs);
  const std::string checksum = r.Get<std::string>(root, "checksum");
  const toml::array* units = root.get_as<toml::array>("unit");
  if (units == nullptr || units->empty()) throw InputError::AtLine(r.file(), r.Line(root), "no [[unit]] tables");
  for (const toml::node& node : *units) {
    const toml::table* t = node.as_table();
    if (t == nullptr) throw InputError::AtLine(r.file(), r.Line(node), "'unit' must be an array of tables");
    if (m.format_version == 1) {
      r.RefuseUnknown(*t, {"unit", "corner", "channel_source", "samples", "d_i", "d_o", "d_i_sha256", "d_o_sha256",
                           "tx_swing_v", "params"});
    } else {
      r.RefuseUnknown(
          *t, {"unit", "corner", "channel_source", "channel_sha256", "through", "loss_db_at_3p2ghz", "samples", "d_i",
               "d_o", "d_i_sha256", "d_o_sha256", "capture", "capture_sha256", "tx_swing_v", "params"});
    }
    UnitInfo u;
    u.unit = static_cast<int>(r.Get<std::int64_t>(*t, "unit"));
    if (u.unit != static_cast<int>(m.units.size()) + 1)
      throw InputError::AtLine(r.file(), r.Line(*t), fmt::format("units must be numbered 1, 2, ... in order"));
    u.corner = r.Get<std::string>(*t, "corner");
    u.channel_source = r.Get<std::string>(*t, "channel_source");
    if (t->contains("channel_sha256")) u.channel.sha256 = r.Get<std::string>(*t, "channel_sha256");
    if (t->contains("through")) {
      u.channel.through = r.Get<std::string>(*t, "through");
      if (u.channel.through != "single-ended" && u.channel.through != "differential")
        throw InputError::AtLine(
            r.file(), r.Line(*t->get("through")),
            fmt::format("through '{}' is neither 'single-ended' nor 'differential'", u.channel.through));
    }
    if (t->contains("loss_db_at_3p2ghz")) u.channel.loss_db = r.Get<double>(*t, "loss_db_at_3p2ghz");
    const auto samples = r.Get<std::int64_t>(*t, "samples");
    if (samples <= 0) throw InputError::AtLine(r.file(), r.Line(*t->get("samples")), "samples must be positive");
    u.samples = static_cast<std::size_t>(samples);
    u.d_o_file = r.Get<std::string>(*t, "d_o");
    u.d_o_sha256 = r.Get<std::string>(*t, "d_o_sha256");
    // A transmitted record is optional for a capture only; its file and checksum come together.
    if (!m.imported() || t->contains("d_i") || t->contains("d_i_sha256")) {
      u.d_i_file = r.Get<std::string>(*t, "d_i");
      u.d_i_sha256 = r.Get<std::string>(*t, "d_i_sha256");
      if (u.d_i_file.empty()) throw InputError::AtLine(r.file(), r.Line(*t->get("d_i")), "d_i must not be empty");
    }
    if (m.imported()) {
      u.capture_file = r.Get<std::string>(*t, "capture");
      u.capture_sha256 = r.Get<std::string>(*t, "capture_sha256");
      for (const char* key : {"tx_swing_v", "params"})
        if (const toml::node* generated = t->get(key))
          throw InputError::AtLine(r.file(), r.Line(*generated),
                                   fmt::format("key '{}' is for generated units only", key));
    } else {
      u.tx_swing_v = r.Get<double>(*t, "tx_swing_v");
      const toml::table* params = t->get_as<toml::table>("params");
      if (params == nullptr) throw InputError::AtLine(r.file(), r.Line(*t), "missing table 'params'");
      u.params.emplace();
      for (const ChannelParamDistribution& d : ChannelParamDistributions())
        (*u.params).*d.field = r.Get<double>(*params, d.name);
    }
    m.units.push_back(std::move(u));
  }
  // The files are checked against their own checksums on load; this one must agree with them.
  if (checksum != m.Checksum())
    throw InputError::AtLine(r.file(), r.Line(*root.get("checksum")),
                             fmt::format("checksum {} does not match the units' file checksums ({}): the manifest was "
                                         "edited",
                                         checksum, m.Checksum()));
  return m;
}

// Loads one unit record and checks it against the manifest.
std::vector<float> LoadRecord(const fs::path& dir, const std::string& file, const std::string& sha256,
                              std::size_t samples) {
  const fs::path path = dir / file;
  const std::vector<std::byte> bytes = ReadBytes(path);
  if (Sha256OfBytes(bytes) != sha256)
    throw InputError(path.string(), "checksum does not match manifest.toml (file changed or corrupted)");
  Waveform wave = ParseNpy(bytes, path.string());
  if (wave.samples_v.size() != samples)
    throw InputError(path.string(),
                     fmt::format("holds {} samples, manifest.toml says {}", wave.samples_v.size(), samples));
  return std::move(wave.samples_v);
}

}  // namespace

std::string Sha256OfBytes(std::span<const std::byte> bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned length = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(), nullptr) != 1)
    throw std::runtime_error("SHA-256 failed");
  return HexDigest(digest, length);
}

std::string Sha256OfFile(const fs::path& path) { return Sha256OfBytes(ReadBytes(path)); }

std::string DatasetManifest::Checksum() const {
  std::string all;
  for (const UnitInfo& u : units) all += u.d_i_sha256 + u.d_o_sha256;
  if (imported()) all += fmt::format("import dt_ps={} ui_ps={}", dt_ps, ui_ps);
  return Sha256OfBytes(std::as_bytes(std::span(all.data(), all.size())));
}

DatasetManifest WriteDatasetFolder(const fs::path& dir, const StagedDatasetWriter& write) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !(fs::is_directory(dir, ec) && fs::is_empty(dir, ec)))
    throw InputError(dir.string(), "already exists and is not an empty folder (choose another --out)");
  const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) throw InputError(parent.string(), "cannot create folder: " + ec.message());
  const fs::path staging = parent / fmt::format(".{}.tmp-{}", dir.filename().string(), std::random_device{}());
  try {
    fs::create_directories(staging, ec);
    if (ec) throw InputError(staging.string(), "cannot create folder: " + ec.message());
    const DatasetManifest manifest = write(staging);
    std::ostringstream text;
    text << "# eqbench dataset manifest: see docs/datasets.md\n" << ManifestToToml(manifest) << "\n";
    WriteFileAtomically(staging / kManifestName, text.str());
    if (fs::exists(dir, ec)) fs::remove(dir, ec);  // the empty folder the user named
    fs::rename(staging, dir, ec);
    if (ec) throw InputError(dir.string(), "cannot move the finished dataset into place: " + ec.message());
    return manifest;
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
}

void WriteUnitRecord(const fs::path& staging, int unit, std::span<const float> samples, const char* name,
                     std::string& file, std::string& sha256) {
  std::error_code ec;
  fs::create_directories(staging / UnitFolder(unit), ec);
  if (ec) throw InputError((staging / UnitFolder(unit)).string(), "cannot create folder: " + ec.message());
  file = UnitFolder(unit) + "/" + name;
  const std::string bytes = EncodeNpy(samples);
  sha256 = Sha256OfBytes(std::as_bytes(std::span(bytes.data(), bytes.size())));
  WriteFileAtomically(staging / file, bytes);
}

DatasetManifest WriteSyntheticDataset(const fs::path& dir, const GeneratorConfig& config,
                                      const std::function<void(int, int)>& progress) {
  std::string error;
  if (!config.IsValid(&error)) throw InputError("", error);
  return WriteDatasetFolder(dir, [&](const fs::path& staging) {
    DatasetManifest manifest;
    manifest.preset = config.preset;
    manifest.seed = config.seed;
    manifest.dt_ps = config.dt_ps;
    manifest.ui_ps = config.ui_ps;
    for (int unit = 1; unit <= config.total_units(); ++unit) {
      UnitRecord record = GenerateUnit(config, unit);
      UnitInfo info;
      info.unit = unit;
      info.corner = CornerName(record.corner);
      info.channel_source = record.channel_source;
      info.channel = record.channel;
      info.samples = record.d_o.size();
      info.tx_swing_v = record.tx_swing_v;
      info.params = record.params;
      WriteUnitRecord(staging, unit, record.d_i, "d_i.npy", info.d_i_file, info.d_i_sha256);
      WriteUnitRecord(staging, unit, record.d_o, "d_o.npy", info.d_o_file, info.d_o_sha256);
      manifest.units.push_back(std::move(info));
      if (progress) progress(unit, config.total_units());
    }
    return manifest;
  });
}

bool WindowSpec::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error != nullptr) *error = why;
    return false;
  };
  if (length < 2) return fail("window length must be at least 2 samples");
  if (stride < 1) return fail("window stride must be at least 1");
  return true;
}

std::vector<std::size_t> WindowSpec::Offsets(std::size_t samples) const {
  std::vector<std::size_t> offsets;
  if (samples < length) return offsets;
  const std::size_t fitting = (samples - length) / stride + 1;
  const std::size_t n = count == 0 ? fitting : std::min(count, fitting);
  offsets.reserve(n);
  for (std::size_t k = 0; k < n; ++k) offsets.push_back(k * stride);
  return offsets;
}

bool RecordSegments::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error != nullptr) *error = why;
    return false;
  };
  if (!(train >= 0.0 && train < 1.0)) return fail(fmt::format("train: {} is not a fraction in [0, 1)", train));
  if (!(validation >= 0.0 && validation < 1.0))
    return fail(fmt::format("validation: {} is not a fraction in [0, 1)", validation));
  if (train == 0.0 && validation > 0.0) return fail("validation: needs a training segment (train > 0)");
  if (train > 0.0 && !(validation > 0.0)) return fail("validation: must be above 0 when train is set");
  if (!(train + validation < 1.0))
    return fail(fmt::format("train + validation = {} leaves no samples for the scored windows", train + validation));
  return true;
}

namespace {
std::size_t FractionOf(std::size_t samples, double fraction) {
  return static_cast<std::size_t>(std::floor(fraction * static_cast<double>(samples)));
}
}  // namespace

RecordSegments::Range RecordSegments::Training(std::size_t samples) const {
  return segmented() ? Range{0, FractionOf(samples, train)} : Range{0, samples};
}

RecordSegments::Range RecordSegments::Validation(std::size_t samples) const {
  return segmented() ? Range{Training(samples).end, FractionOf(samples, train + validation)} : Range{0, samples};
}

RecordSegments::Range RecordSegments::Scored(std::size_t samples) const {
  return segmented() ? Range{Validation(samples).end, samples} : Range{0, samples};
}

std::vector<std::size_t> OffsetsIn(const WindowSpec& spec, RecordSegments::Range range) {
  std::vector<std::size_t> offsets = spec.Offsets(range.size());
  for (std::size_t& offset : offsets) offset += range.begin;
  return offsets;
}

std::vector<std::size_t> EvenlySpacedOffsets(RecordSegments::Range range, std::size_t length, std::size_t count) {
  std::vector<std::size_t> offsets;
  if (range.size() < length || count == 0) return offsets;
  const std::size_t starts = range.size() - length + 1;
  const std::size_t n = std::min(count, starts);
  offsets.reserve(n);
  for (std::size_t i = 0; i < n; ++i) offsets.push_back(range.begin + (n == 1 ? 0 : i * (starts - 1) / (n - 1)));
  return offsets;
}

std::string WindowSpec::Key() const {
  return fmt::format("len{}-stride{}-{}", length, stride, count == 0 ? std::string("all") : std::to_string(count));
}

Dataset Dataset::Load(const fs::path& dir) {
  const fs::path manifest_path = dir / kManifestName;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string(), "is not a dataset folder (no such folder)");
  if (!fs::exists(manifest_path, ec)) throw InputError(manifest_path.string(), "missing: not a dataset folder");
  toml::table root;
  try {
    root = toml::parse_file(manifest_path.string());
  } catch (const toml::parse_error& e) {
    throw InputError::AtLine(manifest_path.string(), e.source().begin.line, std::string(e.description()));
  }
  Dataset dataset;
  dataset.dir_ = dir;
  dataset.manifest_ = ManifestFromToml(root, ManifestReader(manifest_path.string()));
  for (const UnitInfo& u : dataset.manifest_.units) {
    dataset.d_o_.push_back(LoadRecord(dir, u.d_o_file, u.d_o_sha256, u.samples));
    dataset.d_i_.push_back(u.has_input() ? LoadRecord(dir, u.d_i_file, u.d_i_sha256, u.samples) : std::vector<float>());
  }
  return dataset;
}

const UnitInfo& Dataset::unit_info(int unit) const {
  if (unit < 1 || unit > unit_count())
    throw InputError("--unit", fmt::format("unit {} does not exist (the dataset has units 1..{})", unit, unit_count()));
  return manifest_.units[unit - 1];
}

std::span<const float> Dataset::d_o(int unit) const {
  unit_info(unit);
  return d_o_[unit - 1];
}

std::span<const float> Dataset::d_i(int unit) const {
  unit_info(unit);
  return d_i_[unit - 1];
}

std::span<const float> Dataset::InputWindow(int unit, std::size_t offset, std::size_t length) const {
  const std::span<const float> record = d_i(unit);
  if (record.empty()) return record;
  if (offset > record.size() || record.size() - offset < length)
    throw InputError("--offset", fmt::format("a window of {} samples at offset {} does not fit unit {} ({} samples)",
                                             length, offset, unit, record.size()));
  return record.subspan(offset, length);
}

std::span<const float> Dataset::Window(int unit, std::size_t offset, std::size_t length) const {
  const std::span<const float> record = d_o(unit);
  if (offset > record.size() || record.size() - offset < length)
    throw InputError("--offset", fmt::format("a window of {} samples at offset {} does not fit unit {} ({} samples)",
                                             length, offset, unit, record.size()));
  return record.subspan(offset, length);
}

}  // namespace eqbench
