// Typed access to a parsed TOML document whose every error names the file, line and key path.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>
#include <nlohmann/json.hpp>

namespace eqbench::experiments::internal {

// A dotted key path as a user would write it in the file: `method[2].options.c1`,
// `reference.values."DR-IB-A2C"` (array positions are 1-based).
class KeyPath {
 public:
  KeyPath() = default;
  KeyPath Key(std::string_view key) const;
  KeyPath Index(std::size_t zero_based) const;
  const std::string& str() const { return text_; }

 private:
  explicit KeyPath(std::string text) : text_(std::move(text)) {}
  std::string text_;
};

class TomlReader {
 public:
  explicit TomlReader(std::string file) : file_(std::move(file)) {}

  const std::string& file() const { return file_; }
  static std::size_t Line(const toml::node& node);

  // Throws InputError "file:line: path: problem" at `node`'s line.
  [[noreturn]] void Fail(const toml::node& node, const KeyPath& path, std::string_view problem) const;

  // Refuses the first key of `table` that is not in `known`, listing the known ones.
  void RefuseUnknownKeys(const toml::table& table, const KeyPath& path,
                         std::initializer_list<std::string_view> known) const;

  // Typed values of `table[key]`: nullopt when absent, InputError for another type. Integers are
  // accepted where a number (double) is asked for.
  std::optional<std::string> OptionalString(const toml::table& table, const KeyPath& path, std::string_view key) const;
  std::optional<std::int64_t> OptionalInteger(const toml::table& table, const KeyPath& path,
                                              std::string_view key) const;
  std::optional<double> OptionalNumber(const toml::table& table, const KeyPath& path, std::string_view key) const;
  std::optional<bool> OptionalBoolean(const toml::table& table, const KeyPath& path, std::string_view key) const;
  const toml::table* OptionalTable(const toml::table& table, const KeyPath& path, std::string_view key) const;
  const toml::array* OptionalArray(const toml::table& table, const KeyPath& path, std::string_view key) const;

  // As the Optional* readers, refusing an absent key at the table's line.
  std::string RequiredString(const toml::table& table, const KeyPath& path, std::string_view key) const;
  std::int64_t RequiredInteger(const toml::table& table, const KeyPath& path, std::string_view key) const;
  const toml::array& RequiredArray(const toml::table& table, const KeyPath& path, std::string_view key) const;

  // A non-empty one-line text (no control characters).
  std::string RequiredText(const toml::table& table, const KeyPath& path, std::string_view key) const;
  // As RequiredText, without '/' (it joins a method's label to its variant's).
  std::string RequiredLabel(const toml::table& table, const KeyPath& path, std::string_view key) const;

  // `table[key]` in [lo, hi], or `fallback` when absent (hi = INT64_MAX: no upper bound).
  std::int64_t IntegerInRange(const toml::table& table, const KeyPath& path, std::string_view key, std::int64_t lo,
                              std::int64_t hi, std::optional<std::int64_t> fallback) const;

  // `table[key]`, one of `choices`, or `fallback` when absent.
  std::string Choice(const toml::table& table, const KeyPath& path, std::string_view key, const std::string& fallback,
                     const std::vector<std::string>& choices) const;

  // The elements of `array` as strings / integers, refusing other types at the element's line.
  std::string StringElement(const toml::node& element, const KeyPath& path) const;
  std::int64_t IntegerElement(const toml::node& element, const KeyPath& path) const;
  const toml::table& TableElement(const toml::node& element, const KeyPath& path) const;

  // The node of `table[key]`, or the table itself when the key is absent: where an error about
  // the key (present or defaulted) is reported.
  static const toml::node& NodeOrTable(const toml::table& table, std::string_view key);

  // A plugin options table as a JSON object; values must be strings, integers, floats or booleans.
  nlohmann::json OptionsToJson(const toml::table& options, const KeyPath& path) const;

 private:
  [[noreturn]] void FailType(const toml::node& node, const KeyPath& path, std::string_view expected) const;

  // What `extract` makes of `table[key]` (an optional or a pointer): empty when the key is absent,
  // InputError naming `expected` when `extract` finds another type.
  template <typename Extract>
  auto Optional(const toml::table& table, const KeyPath& path, std::string_view key, std::string_view expected,
                Extract extract) const -> decltype(extract(table)) {
    const toml::node* node = table.get(key);
    if (node == nullptr) return {};
    if (auto value = extract(*node)) return value;
    FailType(*node, path.Key(key), expected);
  }

  std::string file_;
};

}  // namespace eqbench::experiments::internal
