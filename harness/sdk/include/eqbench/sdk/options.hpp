// A plugin's options: the schema it declares (name, type, default, range or choices, one-line doc,
// whether the experiment must give it) and the validated values it is constructed with. The host
// validates an experiment's options against the schema with ValidateOptions before any trial
// starts; a plugin reads them with Options::GetInt/GetDouble/GetBool/GetString/GetFile.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "eqbench/sdk/text.hpp"

namespace eqbench::sdk {

// kFile: a string naming a file the plugin reads (a script, a table of coefficients). The host
// resolves a relative name against the experiment file's folder, refuses a file it cannot read
// before any trial starts, hands the plugin the absolute path, and records the file's SHA-256 with
// every trial beside the plugin library's: the file is part of the code that computed the result.
enum class OptionType { kInt, kDouble, kBool, kString, kFile };

// One option value as a user wrote it (TOML and JSON integers are 64-bit).
using OptionValue = std::variant<std::int64_t, double, bool, std::string>;

// Option values by name, before validation.
using OptionValues = std::map<std::string, OptionValue>;

struct OptionSpec {
  std::string name;  // lower-case letters, digits and '_', starting with a letter
  OptionType type = OptionType::kDouble;
  OptionValue default_value;         // of `type`, and itself a valid value
  std::optional<double> min;         // numbers only: the smallest allowed value
  std::optional<double> max;         // numbers only: the largest allowed value
  std::vector<std::string> choices;  // strings only: the allowed values (empty: any string)
  std::string doc;                   // one line: what the option does, with its unit
  bool required = false;             // the experiment must give a value; the default is never used
};

using OptionsSchema = std::vector<OptionSpec>;

inline OptionSpec IntOption(std::string name, std::int64_t default_value, std::optional<double> min,
                            std::optional<double> max, std::string doc) {
  return {std::move(name), OptionType::kInt, default_value, min, max, {}, std::move(doc)};
}
inline OptionSpec DoubleOption(std::string name, double default_value, std::optional<double> min,
                               std::optional<double> max, std::string doc) {
  return {std::move(name), OptionType::kDouble, default_value, min, max, {}, std::move(doc)};
}
inline OptionSpec BoolOption(std::string name, bool default_value, std::string doc) {
  return {std::move(name), OptionType::kBool, default_value, {}, {}, {}, std::move(doc)};
}
inline OptionSpec StringOption(std::string name, std::string default_value, std::vector<std::string> choices,
                               std::string doc) {
  return {std::move(name), OptionType::kString, std::move(default_value), {}, {}, std::move(choices), std::move(doc)};
}
// A string the experiment must give (no default), e.g. the name of a class in a script.
inline OptionSpec RequiredStringOption(std::string name, std::string doc) {
  return {std::move(name), OptionType::kString, std::string(), {}, {}, {}, std::move(doc), true};
}
// A file the experiment must name (OptionType::kFile).
inline OptionSpec FileOption(std::string name, std::string doc) {
  return {std::move(name), OptionType::kFile, std::string(), {}, {}, {}, std::move(doc), true};
}

constexpr std::string_view TypeName(OptionType type) {
  switch (type) {
    case OptionType::kInt: return "int";
    case OptionType::kDouble: return "double";
    case OptionType::kBool: return "bool";
    case OptionType::kString: return "string";
    case OptionType::kFile: return "file";
  }
  return "?";
}

namespace detail {
// "an int", "a double", ...: for messages.
inline std::string TypeWithArticle(std::string_view type_name) {
  return (type_name == "int" ? "an " : "a ") + std::string(type_name);
}
}  // namespace detail

// A value as it would be written in an experiment file: 5, 0.5, true, "GN_DIRECT_L".
inline std::string OptionValueText(const OptionValue& value) {
  struct Text {
    std::string operator()(std::int64_t x) const { return std::to_string(x); }
    std::string operator()(double x) const { return NumberText(x); }
    std::string operator()(bool x) const { return x ? "true" : "false"; }
    std::string operator()(const std::string& x) const { return '"' + x + '"'; }
  };
  return std::visit(Text{}, value);
}

// Choices as they would be written: "A", "B", "C".
inline std::string ChoicesText(const std::vector<std::string>& choices) {
  std::string text;
  for (const std::string& choice : choices) text += (text.empty() ? "" : ", ") + OptionValueText(choice);
  return text;
}

class Options;
std::optional<Options> ValidateOptions(const OptionsSchema& schema, const OptionValues& values, std::string* error);

// Validated option values: every option of the schema, the user's value or the default.
class Options {
 public:
  std::int64_t GetInt(std::string_view name) const { return Get<std::int64_t>(name, OptionType::kInt); }
  double GetDouble(std::string_view name) const { return Get<double>(name, OptionType::kDouble); }
  bool GetBool(std::string_view name) const { return Get<bool>(name, OptionType::kBool); }
  const std::string& GetString(std::string_view name) const { return Get<std::string>(name, OptionType::kString); }
  // A kFile option: the path the host resolved (absolute when it came from an experiment).
  const std::string& GetFile(std::string_view name) const { return Get<std::string>(name, OptionType::kFile); }

  const std::map<std::string, OptionValue, std::less<>>& values() const { return values_; }

 private:
  friend std::optional<Options> ValidateOptions(const OptionsSchema&, const OptionValues&, std::string*);
  Options() = default;

  // A wrong name or type is a bug in the plugin that reads it: it throws (inside the plugin, where
  // the SDK's adapter turns it into a failed construction or a failed optimization).
  template <typename T>
  const T& Get(std::string_view name, OptionType wanted) const {
    const auto it = values_.find(name);
    if (it == values_.end()) throw std::invalid_argument("option '" + std::string(name) + "' is not in the schema");
    if (const T* value = std::get_if<T>(&it->second)) return *value;
    throw std::invalid_argument("option '" + std::string(name) + "' is not " +
                                detail::TypeWithArticle(TypeName(wanted)));
  }

  std::map<std::string, OptionValue, std::less<>> values_;
};

namespace detail {

constexpr std::string_view ValueTypeName(const OptionValue& value) {
  constexpr OptionType kTypes[] = {OptionType::kInt, OptionType::kDouble, OptionType::kBool, OptionType::kString};
  return TypeName(kTypes[value.index()]);
}

// The type name of the values an option of `type` holds: a file is named by a string.
constexpr std::string_view ValueTypeOf(OptionType type) {
  return TypeName(type == OptionType::kFile ? OptionType::kString : type);
}

inline std::string RangeText(const OptionSpec& spec) {
  if (spec.min && spec.max) return "outside [" + NumberText(*spec.min) + ", " + NumberText(*spec.max) + "]";
  if (spec.min) return "below the minimum " + NumberText(*spec.min);
  return "above the maximum " + NumberText(*spec.max);
}

// `value` converted to the option's type (an integer is accepted for a double), or nullopt with
// the problem in *problem ("2.5 is a double, not an int").
inline std::optional<OptionValue> Coerce(const OptionSpec& spec, const OptionValue& value, std::string* problem) {
  OptionValue coerced = value;
  if (spec.type == OptionType::kDouble && std::holds_alternative<std::int64_t>(value))
    coerced = static_cast<double>(std::get<std::int64_t>(value));
  if (ValueTypeName(coerced) != ValueTypeOf(spec.type)) {
    *problem = OptionValueText(value) + " is " + TypeWithArticle(ValueTypeName(value)) + ", not " +
               TypeWithArticle(TypeName(spec.type));
    return std::nullopt;
  }
  if (spec.type == OptionType::kInt || spec.type == OptionType::kDouble) {
    const double x = spec.type == OptionType::kInt ? static_cast<double>(std::get<std::int64_t>(coerced))
                                                   : std::get<double>(coerced);
    if (!std::isfinite(x)) {
      *problem = OptionValueText(value) + " is not a finite number";
      return std::nullopt;
    }
    if ((spec.min && x < *spec.min) || (spec.max && x > *spec.max)) {
      *problem = OptionValueText(value) + " is " + RangeText(spec);
      return std::nullopt;
    }
  }
  if (spec.type == OptionType::kFile && std::get<std::string>(coerced).empty()) {
    *problem = "\"\" names no file";
    return std::nullopt;
  }
  if (spec.type == OptionType::kString && !spec.choices.empty()) {
    const std::string& text = std::get<std::string>(coerced);
    bool known = false;
    for (const std::string& choice : spec.choices) known = known || choice == text;
    if (!known) {
      *problem = OptionValueText(value) + " is not one of " + ChoicesText(spec.choices);
      return std::nullopt;
    }
  }
  return coerced;
}

inline bool Fail(std::string* error, std::string message) {
  if (error) *error = std::move(message);
  return false;
}

inline bool IsOptionName(std::string_view name) {
  if (name.empty() || name[0] < 'a' || name[0] > 'z') return false;
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

inline bool IsOneLine(std::string_view text) {
  if (text.empty()) return false;
  for (char c : text)
    if (static_cast<unsigned char>(c) < 0x20) return false;
  return true;
}

}  // namespace detail

// Checks a plugin's schema: well-formed unique names, one-line docs, ranges on numbers only,
// choices on strings only, min <= max, and a default that is itself a valid value. The host
// refuses a plugin whose schema fails; the message names the option.
inline bool ValidateSchema(const OptionsSchema& schema, std::string* error) {
  std::set<std::string_view> seen;
  for (const OptionSpec& spec : schema) {
    const std::string where = "option '" + spec.name + "': ";
    if (!detail::IsOptionName(spec.name))
      return detail::Fail(error, where + "the name must be lower-case letters, digits and '_', starting with a letter");
    if (!seen.insert(spec.name).second) return detail::Fail(error, where + "declared twice");
    if (!detail::IsOneLine(spec.doc)) return detail::Fail(error, where + "the doc must be one non-empty line");
    const bool number = spec.type == OptionType::kInt || spec.type == OptionType::kDouble;
    if (!number && (spec.min || spec.max)) return detail::Fail(error, where + "min and max apply to numbers only");
    if (spec.type != OptionType::kString && !spec.choices.empty())
      return detail::Fail(error, where + "choices apply to strings only");
    if (spec.min && spec.max && !(*spec.min <= *spec.max))
      return detail::Fail(error, where + "min " + NumberText(*spec.min) + " is above max " + NumberText(*spec.max));
    if (spec.type == OptionType::kFile && !spec.required)
      return detail::Fail(error,
                          where + "a file option must be required (a default file would name no experiment's file)");
    std::string problem;
    if (spec.required) {  // its default is never used, but it is still of the option's type
      if (detail::ValueTypeName(spec.default_value) != detail::ValueTypeOf(spec.type))
        return detail::Fail(error, where + "default " + OptionValueText(spec.default_value) + " is not " +
                                       detail::TypeWithArticle(detail::ValueTypeOf(spec.type)));
      continue;
    }
    if (!detail::Coerce(spec, spec.default_value, &problem)) return detail::Fail(error, where + "default " + problem);
  }
  return true;
}

// The options for `values` under `schema` (defaults filled in), or nullopt with a one-line message
// in *error naming the key: an unknown key, a wrong type, a number out of range, an unknown choice.
inline std::optional<Options> ValidateOptions(const OptionsSchema& schema, const OptionValues& values,
                                              std::string* error) {
  for (const auto& [key, value] : values) {
    bool known = false;
    for (const OptionSpec& spec : schema) known = known || spec.name == key;
    if (known) continue;
    std::string names;
    for (const OptionSpec& spec : schema) names += (names.empty() ? "" : ", ") + spec.name;
    detail::Fail(error, "unknown option '" + key + "' (" +
                            (names.empty() ? "this plugin has no options" : "options: " + names) + ")");
    return std::nullopt;
  }
  Options options;
  for (const OptionSpec& spec : schema) {
    const auto given = values.find(spec.name);
    if (given == values.end() && spec.required) {
      detail::Fail(error,
                   "option '" + spec.name + "' is required (" + detail::TypeWithArticle(TypeName(spec.type)) + ")");
      return std::nullopt;
    }
    std::string problem;
    std::optional<OptionValue> value =
        detail::Coerce(spec, given == values.end() ? spec.default_value : given->second, &problem);
    if (!value) {
      detail::Fail(error, "option '" + spec.name + "': " + (given == values.end() ? "default " : "") + problem);
      return std::nullopt;
    }
    options.values_.emplace(spec.name, std::move(*value));
  }
  return options;
}

}  // namespace eqbench::sdk
