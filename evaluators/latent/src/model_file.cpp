#include "eqbench/latent/model_file.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <span>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/dataset.hpp"
#include "eqbench/datasets/input_error.hpp"

namespace eqbench::latent {

static_assert(std::endian::native == std::endian::little, "the model payload is little-endian float32");

namespace {

using nlohmann::json;

// The longest header we accept: a corrupt length line must not make us allocate gigabytes.
constexpr std::size_t kMaxHeaderBytes = 64u << 20;

// The value of `key` in `object` as T, or an InputError naming the key.
template <typename T>
T Get(const json& object, std::string_view key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end()) throw InputError(where, fmt::format("model header: missing key '{}'", key));
  try {
    return it->get<T>();
  } catch (const json::exception&) {
    throw InputError(where, fmt::format("model header: key '{}' has the wrong type", key));
  }
}

const json& GetObject(const json& object, std::string_view key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_object())
    throw InputError(where, fmt::format("model header: '{}' is missing or not an object", key));
  return *it;
}

json ConfigJson(const EncoderConfig& c) {
  return {{"kind", KindName(c.kind)},
          {"input", InputTransformName(c.input)},
          {"input_length", c.input_length},
          {"latent_dim", c.latent_dim},
          {"hidden1", c.hidden1},
          {"hidden2", c.hidden2},
          {"classifier_hidden", c.classifier_hidden},
          {"beta", c.beta},
          {"lambda_rec", c.lambda_rec},
          {"lambda_contractive", c.lambda_contractive},
          {"lambda_area", c.lambda_area},
          {"dropout", c.dropout},
          {"spectral_norm", c.spectral_norm},
          {"spectral_norm_every", c.spectral_norm_every},
          {"learning_rate", c.learning_rate},
          {"batch_size", c.batch_size},
          {"epochs", c.epochs},
          {"seed", c.seed},
          {"projections", c.projections},
          {"mmd_reference", c.mmd_reference},
          {"threads", c.threads}};
}

EncoderConfig ConfigFromJson(const json& j, const std::string& where) {
  EncoderConfig c;
  const std::string kind = Get<std::string>(j, "kind", where);
  const std::optional<EncoderKind> parsed = KindFromName(kind);
  if (!parsed) throw InputError(where, fmt::format("model header: unknown encoder kind '{}'", kind));
  c.kind = *parsed;
  const std::string input = Get<std::string>(j, "input", where);
  const std::optional<InputTransform> transform = InputTransformFromName(input);
  if (!transform) throw InputError(where, fmt::format("model header: unknown input transform '{}'", input));
  c.input = *transform;
  c.input_length = Get<std::size_t>(j, "input_length", where);
  c.latent_dim = Get<std::size_t>(j, "latent_dim", where);
  c.hidden1 = Get<std::size_t>(j, "hidden1", where);
  c.hidden2 = Get<std::size_t>(j, "hidden2", where);
  c.classifier_hidden = Get<std::size_t>(j, "classifier_hidden", where);
  c.beta = Get<double>(j, "beta", where);
  c.lambda_rec = Get<double>(j, "lambda_rec", where);
  c.lambda_contractive = Get<double>(j, "lambda_contractive", where);
  c.lambda_area = Get<double>(j, "lambda_area", where);
  c.dropout = Get<double>(j, "dropout", where);
  c.spectral_norm = Get<bool>(j, "spectral_norm", where);
  c.spectral_norm_every = Get<int>(j, "spectral_norm_every", where);
  c.learning_rate = Get<double>(j, "learning_rate", where);
  c.batch_size = Get<std::size_t>(j, "batch_size", where);
  c.epochs = Get<int>(j, "epochs", where);
  c.seed = Get<std::uint64_t>(j, "seed", where);
  c.projections = Get<std::size_t>(j, "projections", where);
  c.mmd_reference = Get<std::size_t>(j, "mmd_reference", where);
  c.threads = Get<int>(j, "threads", where);
  std::string error;
  if (!c.IsValid(&error)) throw InputError(where, "model header: " + error);
  return c;
}

json MetricsJson(const EpochMetrics& m) {
  json j = json::object();
  const std::vector<std::string> columns = EpochMetrics::CsvColumns();
  const std::vector<double> values = m.CsvValues();
  for (std::size_t i = 0; i < columns.size(); ++i)
    j[columns[i]] = std::isfinite(values[i]) ? json(values[i]) : json(nullptr);  // JSON has no NaN
  return j;
}

EpochMetrics MetricsFromJson(const json& j, const std::string& where) {
  auto number = [&](std::string_view key) {
    const auto it = j.find(key);
    if (it == j.end()) throw InputError(where, fmt::format("model header: last_epoch has no '{}'", key));
    return it->is_null() ? std::numeric_limits<double>::quiet_NaN() : it->get<double>();
  };
  EpochMetrics m;
  m.epoch = static_cast<int>(number("epoch"));
  m.loss = number("loss");
  m.bce = number("bce");
  m.kl = number("kl");
  m.reconstruction = number("reconstruction");
  m.contractive = number("contractive");
  m.area = number("area");
  m.validation_bce = number("validation_bce");
  m.validation_accuracy = number("validation_accuracy");
  m.validation_reconstruction = number("validation_reconstruction");
  m.seconds = number("seconds");
  m.diverged = number("diverged") != 0.0;
  return m;
}

json GeometryJson(const LatentGeometry& g) {
  return {{"dim", g.dim},
          {"anchor", g.anchor},
          {"projections", g.projections},
          {"valid_covariance", g.valid_covariance},
          {"mmd_reference", g.mmd_reference},
          {"mmd_bandwidth", g.mmd_bandwidth}};
}

LatentGeometry GeometryFromJson(const json& j, const std::string& where) {
  LatentGeometry g;
  g.dim = Get<std::size_t>(j, "dim", where);
  g.anchor = Get<std::vector<double>>(j, "anchor", where);
  g.projections = Get<std::vector<double>>(j, "projections", where);
  g.valid_covariance = Get<std::vector<double>>(j, "valid_covariance", where);
  g.mmd_reference = Get<std::vector<double>>(j, "mmd_reference", where);
  g.mmd_bandwidth = Get<double>(j, "mmd_bandwidth", where);
  std::string error;
  if (!g.IsValid(&error)) throw InputError(where, "model header: geometry: " + error);
  return g;
}

std::string FirstLine(std::istream& in, std::size_t max_chars) {
  std::string line;
  char c = 0;
  while (line.size() < max_chars && in.get(c) && c != '\n') line.push_back(c);
  return line;
}

std::string Printable(const std::string& text) {
  std::string out;
  for (char c : text) out.push_back(c >= 0x20 && c < 0x7f ? c : '?');
  return out;
}

std::string ModelFileLine() { return fmt::format("{} {}", kModelMagic, kModelFormatVersion); }

// The header and where the payload starts, from the file's first lines.
struct FramedHeader {
  ModelHeader header;
  std::size_t payload_offset = 0;
};

FramedHeader ReadFramedHeader(const std::filesystem::path& file) {
  const std::string where = file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(where, "cannot open the model file for reading");
  const std::string magic = FirstLine(in, 64);
  if (!magic.starts_with(kModelMagic))
    throw InputError(where,
                     fmt::format("not an eqbench latent model (it starts with '{}')", Printable(magic.substr(0, 24))));
  if (magic != ModelFileLine())
    throw InputError(where,
                     fmt::format("model format '{}', this eqbench reads '{}'", Printable(magic), ModelFileLine()));
  const std::string length_line = FirstLine(in, 24);
  std::size_t header_bytes = 0;
  try {
    std::size_t used = 0;
    header_bytes = std::stoull(length_line, &used);
    if (used != length_line.size()) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw InputError(where, fmt::format("line 2: '{}' is not the header's length", Printable(length_line)));
  }
  if (header_bytes == 0 || header_bytes > kMaxHeaderBytes)
    throw InputError(where, fmt::format("line 2: a header of {} bytes is not plausible", header_bytes));
  std::string text(header_bytes, '\0');
  in.read(text.data(), static_cast<std::streamsize>(header_bytes));
  if (static_cast<std::size_t>(in.gcount()) != header_bytes)
    throw InputError(
        where, fmt::format("truncated: the header is {} bytes, the file ends after {}", header_bytes, in.gcount()));
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(where, fmt::format("model header: not JSON (byte {})", e.byte));
  }
  FramedHeader framed;
  framed.header = ModelHeader::FromJson(j, where);
  framed.payload_offset = magic.size() + 1 + length_line.size() + 1 + header_bytes;
  return framed;
}

}  // namespace

std::vector<std::string> EpochMetrics::CsvColumns() {
  return {"epoch",
          "loss",
          "bce",
          "kl",
          "reconstruction",
          "contractive",
          "area",
          "validation_bce",
          "validation_accuracy",
          "validation_reconstruction",
          "seconds",
          "diverged"};
}

std::vector<double> EpochMetrics::CsvValues() const {
  return {static_cast<double>(epoch),
          loss,
          bce,
          kl,
          reconstruction,
          contractive,
          area,
          validation_bce,
          validation_accuracy,
          validation_reconstruction,
          seconds,
          diverged ? 1.0 : 0.0};
}

std::size_t TensorEntry::elements() const {
  std::size_t n = 1;
  for (std::int64_t d : shape) n *= static_cast<std::size_t>(d);
  return n;
}

json ModelHeader::ToJson() const {
  json tensor_list = json::array();
  for (const TensorEntry& t : tensors) tensor_list.push_back({{"name", t.name}, {"shape", t.shape}});
  return {{"format", kModelMagic},
          {"version", kModelFormatVersion},
          {"config", ConfigJson(config)},
          {"dataset",
           {{"checksum", dataset.checksum},
            {"train_units", dataset.train_units},
            {"windows_per_unit", dataset.windows_per_unit},
            {"equalized_per_window", dataset.equalized_per_window},
            {"validation_fraction", dataset.validation_fraction},
            {"record_samples", dataset.record_samples},
            {"dt_ps", dataset.dt_ps},
            {"ui_ps", dataset.ui_ps}}},
          {"normalization", {{"mean", input_mean}, {"std", input_std}}},
          {"geometry", GeometryJson(geometry)},
          {"training",
           {{"training_version", training_version},
            {"epochs_completed", epochs_completed},
            {"diverged_at_epoch", diverged_at_epoch ? json(*diverged_at_epoch) : json(nullptr)},
            {"train_windows", train_windows},
            {"validation_windows", validation_windows},
            {"last_epoch", last_epoch ? MetricsJson(*last_epoch) : json(nullptr)}}},
          {"tensors", tensor_list},
          {"payload_bytes", payload_bytes},
          {"payload_sha256", payload_sha256}};
}

ModelHeader ModelHeader::FromJson(const json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "model header: not a JSON object");
  ModelHeader h;
  h.config = ConfigFromJson(GetObject(j, "config", where), where);
  const json& dataset = GetObject(j, "dataset", where);
  h.dataset.checksum = Get<std::string>(dataset, "checksum", where);
  h.dataset.train_units = Get<std::vector<int>>(dataset, "train_units", where);
  h.dataset.windows_per_unit = Get<std::size_t>(dataset, "windows_per_unit", where);
  h.dataset.equalized_per_window = Get<std::size_t>(dataset, "equalized_per_window", where);
  h.dataset.validation_fraction = Get<double>(dataset, "validation_fraction", where);
  // Files written before the key trained on whole records.
  h.dataset.record_samples =
      dataset.contains("record_samples") ? Get<std::size_t>(dataset, "record_samples", where) : 0;
  h.dataset.dt_ps = Get<double>(dataset, "dt_ps", where);
  h.dataset.ui_ps = Get<double>(dataset, "ui_ps", where);
  const json& normalization = GetObject(j, "normalization", where);
  h.input_mean = Get<double>(normalization, "mean", where);
  h.input_std = Get<double>(normalization, "std", where);
  if (!std::isfinite(h.input_mean) || !(h.input_std > 0.0) || !std::isfinite(h.input_std))
    throw InputError(where, "model header: the normalization is not a finite mean and a positive std");
  h.geometry = GeometryFromJson(GetObject(j, "geometry", where), where);
  if (h.geometry.dim != h.config.latent_dim)
    throw InputError(where, fmt::format("model header: the geometry has dimension {}, the encoder {}", h.geometry.dim,
                                        h.config.latent_dim));
  const json& training = GetObject(j, "training", where);
  h.training_version = Get<int>(training, "training_version", where);
  h.epochs_completed = Get<int>(training, "epochs_completed", where);
  if (const auto it = training.find("diverged_at_epoch"); it != training.end() && !it->is_null())
    h.diverged_at_epoch = it->get<int>();
  h.train_windows = Get<std::size_t>(training, "train_windows", where);
  h.validation_windows = Get<std::size_t>(training, "validation_windows", where);
  if (const auto it = training.find("last_epoch"); it != training.end() && !it->is_null())
    h.last_epoch = MetricsFromJson(*it, where);
  const auto tensors = j.find("tensors");
  if (tensors == j.end() || !tensors->is_array()) throw InputError(where, "model header: 'tensors' is not a list");
  std::size_t elements = 0;
  for (const json& t : *tensors) {
    if (!t.is_object()) throw InputError(where, "model header: a tensor entry is not an object");
    TensorEntry entry{Get<std::string>(t, "name", where), Get<std::vector<std::int64_t>>(t, "shape", where)};
    for (std::int64_t d : entry.shape)
      if (d < 1) throw InputError(where, fmt::format("model header: tensor '{}' has a dimension {}", entry.name, d));
    elements += entry.elements();
    h.tensors.push_back(std::move(entry));
  }
  h.payload_bytes = Get<std::size_t>(j, "payload_bytes", where);
  h.payload_sha256 = Get<std::string>(j, "payload_sha256", where);
  if (h.payload_bytes != elements * sizeof(float))
    throw InputError(where, fmt::format("model header: payload_bytes {} disagrees with the tensors' {} float32 values",
                                        h.payload_bytes, elements));
  return h;
}

void CheckExpectations(const ModelHeader& header, const ModelExpectations& expected, const std::string& where) {
  if (expected.kind && *expected.kind != header.config.kind)
    throw InputError(where, fmt::format("an encoder of kind '{}', not '{}' as asked", KindName(header.config.kind),
                                        KindName(*expected.kind)));
  if (expected.input_length && *expected.input_length != header.config.input_length)
    throw InputError(where, fmt::format("trained on windows of {} samples, not {}", header.config.input_length,
                                        *expected.input_length));
  if (expected.dataset_checksum && *expected.dataset_checksum != header.dataset.checksum)
    throw InputError(where,
                     fmt::format("trained on another dataset (checksum {}), not this one ({})",
                                 header.dataset.checksum.substr(0, 16), expected.dataset_checksum->substr(0, 16)));
}

ModelHeader ReadModelHeader(const std::filesystem::path& file, const ModelExpectations& expected, bool verify_payload) {
  const std::string where = file.string();
  const FramedHeader framed = ReadFramedHeader(file);
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) throw InputError(where, "cannot read the model file's size: " + ec.message());
  const std::size_t have = size > framed.payload_offset ? static_cast<std::size_t>(size - framed.payload_offset) : 0;
  if (have < framed.header.payload_bytes)
    throw InputError(where, fmt::format("truncated: the header announces {} bytes of weights, the file holds {}",
                                        framed.header.payload_bytes, have));
  if (have > framed.header.payload_bytes)
    throw InputError(where, fmt::format("{} bytes of weights where the header announces {} (data after the end)", have,
                                        framed.header.payload_bytes));
  if (verify_payload) ReadModelPayload(file, framed.header);
  CheckExpectations(framed.header, expected, where);
  return framed.header;
}

std::vector<float> ReadModelPayload(const std::filesystem::path& file, const ModelHeader& header) {
  const std::string where = file.string();
  const std::size_t offset = ReadFramedHeader(file).payload_offset;
  std::ifstream in(file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  std::vector<float> payload(header.payload_bytes / sizeof(float));
  in.read(reinterpret_cast<char*>(payload.data()), static_cast<std::streamsize>(header.payload_bytes));
  if (static_cast<std::size_t>(in.gcount()) != header.payload_bytes)
    throw InputError(where, fmt::format("truncated: the header announces {} bytes of weights, the file holds {}",
                                        header.payload_bytes, in.gcount()));
  if (Sha256OfBytes(std::as_bytes(std::span(payload))) != header.payload_sha256)
    throw InputError(where, "the weights do not match their checksum (a damaged file)");
  for (float v : payload)
    if (!std::isfinite(v)) throw InputError(where, "a weight is not finite");
  return payload;
}

void WriteModelFile(const std::filesystem::path& file, ModelHeader header, const std::vector<float>& payload) {
  std::size_t elements = 0;
  for (const TensorEntry& t : header.tensors) elements += t.elements();
  if (elements != payload.size())
    throw std::invalid_argument(fmt::format("WriteModelFile: {} values for tensors of {}", payload.size(), elements));
  header.payload_bytes = payload.size() * sizeof(float);
  header.payload_sha256 = Sha256OfBytes(std::as_bytes(std::span(payload)));
  const std::string text = header.ToJson().dump();
  WriteFileAtomically(file, [&](std::ostream& out) {
    out << ModelFileLine() << '\n' << text.size() << '\n' << text;
    out.write(reinterpret_cast<const char*>(payload.data()), static_cast<std::streamsize>(header.payload_bytes));
  });
}

}  // namespace eqbench::latent
