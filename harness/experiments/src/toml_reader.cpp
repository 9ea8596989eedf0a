#include "toml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "eqbench/datasets/input_error.hpp"

namespace eqbench::experiments::internal {

namespace {

bool IsBareKey(std::string_view key) {
  return !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

// Keys and labels go into one-line messages: control characters are shown escaped.
std::string Printable(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      out += fmt::format("\\x{:02x}", static_cast<unsigned char>(c));
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

KeyPath KeyPath::Key(std::string_view key) const {
  const std::string part = IsBareKey(key) ? std::string(key) : fmt::format("\"{}\"", Printable(key));
  return KeyPath(text_.empty() ? part : text_ + "." + part);
}

KeyPath KeyPath::Index(std::size_t zero_based) const { return KeyPath(fmt::format("{}[{}]", text_, zero_based + 1)); }

std::size_t TomlReader::Line(const toml::node& node) {
  // The document's root table has no position of its own: its problems are reported at line 1.
  return std::max<std::size_t>(node.source().begin.line, 1);
}

void TomlReader::Fail(const toml::node& node, const KeyPath& path, std::string_view problem) const {
  throw InputError::AtLine(file_, Line(node),
                           path.str().empty() ? std::string(problem) : fmt::format("{}: {}", path.str(), problem));
}

void TomlReader::FailType(const toml::node& node, const KeyPath& path, std::string_view expected) const {
  Fail(node, path, fmt::format("must be {}", expected));
}

void TomlReader::RefuseUnknownKeys(const toml::table& table, const KeyPath& path,
                                   std::initializer_list<std::string_view> known) const {
  for (const auto& [key, node] : table) {
    if (std::find(known.begin(), known.end(), key.str()) == known.end())
      Fail(node, path.Key(key.str()), fmt::format("unknown key (known here: {})", fmt::join(known, ", ")));
  }
}

const toml::node& TomlReader::NodeOrTable(const toml::table& table, std::string_view key) {
  const toml::node* node = table.get(key);
  return node != nullptr ? *node : table;
}

std::optional<std::string> TomlReader::OptionalString(const toml::table& table, const KeyPath& path,
                                                      std::string_view key) const {
  return Optional(table, path, key, "a string", [](const toml::node& n) { return n.value_exact<std::string>(); });
}

std::optional<std::int64_t> TomlReader::OptionalInteger(const toml::table& table, const KeyPath& path,
                                                        std::string_view key) const {
  return Optional(table, path, key, "an integer", [](const toml::node& n) { return n.value_exact<std::int64_t>(); });
}

std::optional<double> TomlReader::OptionalNumber(const toml::table& table, const KeyPath& path,
                                                 std::string_view key) const {
  const std::optional<double> value = Optional(table, path, key, "a number", [](const toml::node& n) {
    return n.is_number() ? n.value<double>() : std::nullopt;  // an integer is a number too
  });
  if (value && !std::isfinite(*value)) Fail(*table.get(key), path.Key(key), "must be finite");
  return value;
}

std::optional<bool> TomlReader::OptionalBoolean(const toml::table& table, const KeyPath& path,
                                                std::string_view key) const {
  return Optional(table, path, key, "true or false", [](const toml::node& n) { return n.value_exact<bool>(); });
}

const toml::table* TomlReader::OptionalTable(const toml::table& table, const KeyPath& path,
                                             std::string_view key) const {
  return Optional(table, path, key, "a table", [](const toml::node& n) { return n.as_table(); });
}

const toml::array* TomlReader::OptionalArray(const toml::table& table, const KeyPath& path,
                                             std::string_view key) const {
  return Optional(table, path, key, "an array", [](const toml::node& n) { return n.as_array(); });
}

std::string TomlReader::RequiredString(const toml::table& table, const KeyPath& path, std::string_view key) const {
  if (auto value = OptionalString(table, path, key)) return *value;
  Fail(table, path.Key(key), "missing (a string)");
}

std::int64_t TomlReader::RequiredInteger(const toml::table& table, const KeyPath& path, std::string_view key) const {
  if (auto value = OptionalInteger(table, path, key)) return *value;
  Fail(table, path.Key(key), "missing (an integer)");
}

const toml::array& TomlReader::RequiredArray(const toml::table& table, const KeyPath& path,
                                             std::string_view key) const {
  if (const toml::array* value = OptionalArray(table, path, key)) return *value;
  Fail(table, path.Key(key), "missing (an array)");
}

std::string TomlReader::RequiredText(const toml::table& table, const KeyPath& path, std::string_view key) const {
  const std::string text = RequiredString(table, path, key);
  const toml::node& node = *table.get(key);
  if (text.empty()) Fail(node, path.Key(key), "must not be empty");
  if (std::any_of(text.begin(), text.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }))
    Fail(node, path.Key(key), "must not contain control characters");
  return text;
}

std::string TomlReader::RequiredLabel(const toml::table& table, const KeyPath& path, std::string_view key) const {
  const std::string label = RequiredText(table, path, key);
  if (label.find('/') != std::string::npos)
    Fail(*table.get(key), path.Key(key), "must not contain '/' (it joins a method's label to its variant's)");
  return label;
}

std::int64_t TomlReader::IntegerInRange(const toml::table& table, const KeyPath& path, std::string_view key,
                                        std::int64_t lo, std::int64_t hi, std::optional<std::int64_t> fallback) const {
  const std::optional<std::int64_t> value = OptionalInteger(table, path, key);
  if (!value) {
    if (fallback) return *fallback;
    Fail(table, path.Key(key), "missing (an integer)");
  }
  if (*value < lo || *value > hi) {
    const std::string range = hi == std::numeric_limits<std::int64_t>::max() ? fmt::format("at least {}", lo)
                                                                             : fmt::format("between {} and {}", lo, hi);
    Fail(*table.get(key), path.Key(key), fmt::format("must be {}, got {}", range, *value));
  }
  return *value;
}

std::string TomlReader::Choice(const toml::table& table, const KeyPath& path, std::string_view key,
                               const std::string& fallback, const std::vector<std::string>& choices) const {
  const std::optional<std::string> value = OptionalString(table, path, key);
  if (!value) return fallback;
  if (std::find(choices.begin(), choices.end(), *value) == choices.end())
    Fail(*table.get(key), path.Key(key), fmt::format("'{}' is not one of {}", *value, fmt::join(choices, ", ")));
  return *value;
}

std::string TomlReader::StringElement(const toml::node& element, const KeyPath& path) const {
  if (auto value = element.value_exact<std::string>()) return *value;
  FailType(element, path, "a string");
}

std::int64_t TomlReader::IntegerElement(const toml::node& element, const KeyPath& path) const {
  if (auto value = element.value_exact<std::int64_t>()) return *value;
  FailType(element, path, "an integer");
}

const toml::table& TomlReader::TableElement(const toml::node& element, const KeyPath& path) const {
  if (const toml::table* value = element.as_table()) return *value;
  FailType(element, path, "a table");
}

nlohmann::json TomlReader::OptionsToJson(const toml::table& options, const KeyPath& path) const {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [key, node] : options) {
    const KeyPath at = path.Key(key.str());
    nlohmann::json& value = out[std::string(key.str())];
    if (auto v = node.value_exact<std::string>()) {
      value = *v;
    } else if (auto v = node.value_exact<std::int64_t>()) {
      value = *v;
    } else if (auto v = node.value_exact<bool>()) {
      value = *v;
    } else if (auto v = node.value_exact<double>()) {
      if (!std::isfinite(*v)) Fail(node, at, "must be finite");
      value = *v;
    } else {
      Fail(node, at, "must be a string, an integer, a number or a boolean (what plugin options are)");
    }
  }
  return out;
}

}  // namespace eqbench::experiments::internal
