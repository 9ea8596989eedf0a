// A plugin's hyperparameters written once: a table that binds each member of the plugin's
// configuration struct to its option (name, range, origin, one-line doc). The default of each
// option is the member's value in a defaults struct (by default the default-constructed one), so
// the struct's initializers are the only place a default is written. The table gives the schema
// (the EQBENCH_PLUGIN schema function returns Schema()) and reads validated options back into the
// struct (Read), so the two cannot disagree on a name, a type or a member:
//
//   struct GridConfig { int levels = 5; std::size_t batch = 256; };
//   const sdk::FieldTable<GridConfig>& GridFields() {
//     static const auto fields = sdk::FieldTable<GridConfig>()
//         .Int(&GridConfig::levels, "levels", 2, 1001, sdk::OptionOrigin::kOurs, "grid values per parameter")
//         .Int(&GridConfig::batch, "batch", 1, 1'000'000, sdk::OptionOrigin::kOurs, "points per objective call");
//     return fields;
//   }
//   sdk::OptionsSchema GridSchema() { return GridFields().Schema(); }
//   ... GridSearch(const sdk::Options& options) : config_(GridFields().Read(options)) {}
//
// Header-only and plugin-side: nothing of a FieldTable crosses the plugin boundary, only the
// OptionsSchema it makes. Where a default comes from (the paper, or ours) travels at the end of
// the option's doc as " [paper]" or " [ours]" (WithOrigin), which `eqbench list` reads back with
// SplitOrigin: so the plugin ABI (OptionSpec's layout) is unchanged.
#pragma once

#include <concepts>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "eqbench/sdk/options.hpp"

namespace eqbench::sdk {

// Where an option's default comes from: the paper gives the method this value (kPaper), or it does
// not (kOurs: our choice, a library's default, or a value the paper gives another method).
// kUnstated: the plugin does not say, or the option has no default.
enum class OptionOrigin { kUnstated, kPaper, kOurs };

// "paper", "ours", or "" when unstated.
constexpr std::string_view OriginName(OptionOrigin origin) {
  switch (origin) {
    case OptionOrigin::kPaper: return "paper";
    case OptionOrigin::kOurs: return "ours";
    case OptionOrigin::kUnstated: return "";
  }
  return "";
}

namespace detail {
inline constexpr std::string_view kPaperMark = " [paper]";
inline constexpr std::string_view kOursMark = " [ours]";
}  // namespace detail

// `doc` with the origin's mark at its end (none when unstated).
inline std::string WithOrigin(std::string doc, OptionOrigin origin) {
  if (origin == OptionOrigin::kPaper) doc += detail::kPaperMark;
  if (origin == OptionOrigin::kOurs) doc += detail::kOursMark;
  return doc;
}

struct DocAndOrigin {
  std::string_view doc;  // without the mark
  OptionOrigin origin = OptionOrigin::kUnstated;
};

// An option's doc split into its text and the origin its mark states (kUnstated without a mark).
inline DocAndOrigin SplitOrigin(std::string_view doc) {
  for (const auto& [mark, origin] :
       {std::pair{detail::kPaperMark, OptionOrigin::kPaper}, std::pair{detail::kOursMark, OptionOrigin::kOurs}})
    if (doc.ends_with(mark)) return {doc.substr(0, doc.size() - mark.size()), origin};
  return {doc, OptionOrigin::kUnstated};
}

template <class Config>
class FieldTable {
 public:
  // An integer member (int, std::int64_t, std::size_t, ...): an int option in [min, max].
  template <std::integral T>
  requires(!std::same_as<T, bool>) FieldTable& Int(T Config::*member, std::string name, std::optional<double> min,
                                                   std::optional<double> max, OptionOrigin origin, std::string doc) {
    return Add(
        IntOption(std::move(name), 0, min, max, std::move(doc)), origin, member,
        [](const T& value) { return OptionValue(static_cast<std::int64_t>(value)); },
        [](const Options& options, const std::string& key) { return static_cast<T>(options.GetInt(key)); });
  }

  FieldTable& Double(double Config::*member, std::string name, std::optional<double> min, std::optional<double> max,
                     OptionOrigin origin, std::string doc) {
    return Add(
        DoubleOption(std::move(name), 0.0, min, max, std::move(doc)), origin, member,
        [](const double& value) { return OptionValue(value); },
        [](const Options& options, const std::string& key) { return options.GetDouble(key); });
  }

  FieldTable& Bool(bool Config::*member, std::string name, OptionOrigin origin, std::string doc) {
    return Add(
        BoolOption(std::move(name), false, std::move(doc)), origin, member,
        [](const bool& value) { return OptionValue(value); },
        [](const Options& options, const std::string& key) { return options.GetBool(key); });
  }

  // A string member; `choices` empty: any string.
  FieldTable& String(std::string Config::*member, std::string name, std::vector<std::string> choices,
                     OptionOrigin origin, std::string doc) {
    return Add(
        StringOption(std::move(name), std::string(), std::move(choices), std::move(doc)), origin, member,
        [](const std::string& value) { return OptionValue(value); },
        [](const Options& options, const std::string& key) { return options.GetString(key); });
  }

  // An enum member chosen by name: a string option whose choices are the names, in this order.
  template <class Enum>
  requires std::is_enum_v<Enum> FieldTable& Choice(Enum Config::*member, std::string name,
                                                   std::vector<std::pair<Enum, std::string>> names, OptionOrigin origin,
                                                   std::string doc) {
    std::vector<std::string> choices;
    for (const auto& [value, text] : names) choices.push_back(text);
    const std::string key = name;
    return Add(
        StringOption(std::move(name), std::string(), std::move(choices), std::move(doc)), origin, member,
        [names, key](const Enum& value) {
          for (const auto& [candidate, text] : names)
            if (candidate == value) return OptionValue(text);
          throw std::logic_error("option '" + key + "': the default has no name among the choices");
        },
        [names](const Options& options, const std::string& option) {
          const std::string& text = options.GetString(option);
          for (const auto& [value, candidate] : names)
            if (candidate == text) return value;
          throw std::invalid_argument("option '" + option + "': '" + text + "' is not a choice");
        });
  }

  // A string the experiment must give (no default, no origin), e.g. the name of a class in a script.
  FieldTable& RequiredString(std::string Config::*member, std::string name, std::string doc) {
    return AddRequired(RequiredStringOption(std::move(name), std::move(doc)), member,
                       [](const Options& options, const std::string& key) { return options.GetString(key); });
  }

  // A file the experiment must name (OptionType::kFile): the member gets the path the host resolved.
  FieldTable& File(std::string Config::*member, std::string name, std::string doc) {
    return AddRequired(FileOption(std::move(name), std::move(doc)), member,
                       [](const Options& options, const std::string& key) { return options.GetFile(key); });
  }

  // Every field of `part`, bound to the member `member` (a struct of settings several plugins share).
  template <class Part>
  FieldTable& Include(Part Config::*member, const FieldTable<Part>& part) {
    for (const auto& field : part.fields_)
      fields_.push_back(
          {field.spec, field.origin, [member, get = field.get](const Config& config) { return get(config.*member); },
           [member, set = field.set](const Options& options, Config& config) { set(options, config.*member); },
           [member, address = field.address](const Config& config) { return address(config.*member); }});
    return *this;
  }

  // Restates the origin of the field bound to the member path (&Config::loop, &Loop::epochs): for a
  // plugin whose default of a shared field comes from elsewhere than the shared table says.
  template <class... Path>
  FieldTable& SetOrigin(OptionOrigin origin, Path... path) {
    static const Config sample{};
    const void* wanted = &(sample.*....*path);
    for (auto& field : fields_)
      if (field.address(sample) == wanted) {
        field.origin = origin;
        return *this;
      }
    throw std::logic_error("SetOrigin: the member is not in the field table");
  }

  // The schema, each default the member's value in `defaults`.
  OptionsSchema Schema(const Config& defaults = Config()) const {
    OptionsSchema schema;
    for (const auto& field : fields_) {
      schema.push_back(field.spec);
      schema.back().doc = WithOrigin(field.spec.doc, field.origin);
      if (!field.spec.required) schema.back().default_value = field.get(defaults);
    }
    return schema;
  }

  // `defaults` with every member of the table set from `options` (validated against a Schema()).
  Config Read(const Options& options, Config defaults = Config()) const {
    for (const auto& field : fields_) field.set(options, defaults);
    return defaults;
  }

 private:
  template <class>
  friend class FieldTable;

  struct Field {
    OptionSpec spec;  // its default_value and the doc's origin mark are filled in by Schema
    OptionOrigin origin;
    std::function<OptionValue(const Config&)> get;
    std::function<void(const Options&, Config&)> set;
    std::function<const void*(const Config&)> address;  // of the member: what SetOrigin finds it by
  };

  template <class T, class ToValue, class FromOptions>
  FieldTable& Add(OptionSpec spec, OptionOrigin origin, T Config::*member, ToValue to_value, FromOptions from_options) {
    const std::string key = spec.name;
    fields_.push_back({std::move(spec), origin,
                       [member, to_value](const Config& config) { return to_value(config.*member); },
                       [member, from_options, key](const Options& options, Config& config) {
                         config.*member = from_options(options, key);
                       },
                       [member](const Config& config) -> const void* { return &(config.*member); }});
    return *this;
  }

  template <class FromOptions>
  FieldTable& AddRequired(OptionSpec spec, std::string Config::*member, FromOptions from_options) {
    return Add(
        std::move(spec), OptionOrigin::kUnstated, member, [](const std::string&) { return OptionValue(std::string()); },
        from_options);
  }

  std::vector<Field> fields_;
};

}  // namespace eqbench::sdk
