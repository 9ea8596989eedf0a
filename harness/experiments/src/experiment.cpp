#include "eqbench/experiments/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string_view>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include "deployment_settings.hpp"
#include "eqbench/datasets/generator.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/equalizers/equalizer.hpp"
#include "eqbench/latent/encoder_config.hpp"
#include "latent_settings.hpp"
#include "report_settings.hpp"
#include "toml_reader.hpp"

namespace eqbench::experiments {

namespace {

namespace fs = std::filesystem;
using internal::KeyPath;
using internal::kLatent;
using internal::kLatentPrefix;
using internal::TomlReader;

constexpr std::int64_t kInt64Max = std::numeric_limits<std::int64_t>::max();
// More repetitions than this is a typo, not an experiment (each is a full pass over the methods).
constexpr std::int64_t kMaxRepetitions = 1000;
// The evaluator every answer is scored with, and the default objective.
constexpr const char* kTrueEye = "eye";

// A method's options with a variant's overrides applied, key by key.
nlohmann::json WithOverrides(const nlohmann::json& options, const nlohmann::json& overrides) {
  nlohmann::json merged = options;
  merged.update(overrides);
  return merged;
}

std::optional<sdk::OptionValue> ToOptionValue(const nlohmann::json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_boolean()) return value.get<bool>();
  if (value.is_number_integer()) return value.get<std::int64_t>();
  if (value.is_number_float()) return value.get<double>();
  return std::nullopt;
}

std::string Quoted(const std::string& text) { return fmt::format("'{}'", text); }

// What a profile may set: how much data is run and how often, never what is compared (methods,
// equalizers, evaluators, baseline and references stay those of the file).
const std::initializer_list<std::string_view> kProfileKeys = {
    "repetitions", "seeds", "budget", "windows", "dataset", "split", "segments", "encoder_training", "memory_limit_mb"};
// Profile tables merged into the file's table key by key; every other profile key replaces the file's.
constexpr std::string_view kMergedProfileTables[] = {"windows", "dataset", "segments", "encoder_training"};

// Applies [profile.<wanted>] to `root` and removes the [profile] tables, so the file is then read
// as if it had been written with the profile's values. Moved nodes keep their source lines: a bad
// value set by a profile is reported at the profile's line. Returns every profile's name.
std::vector<std::string> ApplyProfile(toml::table& root, const TomlReader& reader, const std::string& wanted) {
  const KeyPath path = KeyPath().Key("profile");
  toml::node* node = root.get("profile");
  if (node == nullptr) {
    if (!wanted.empty())
      throw InputError(reader.file(), fmt::format("--profile {}: the file defines no [profile.<name>] tables", wanted));
    return {};
  }
  toml::table* profiles = node->as_table();
  if (profiles == nullptr || profiles->empty()) reader.Fail(*node, path, "must be one or more [profile.<name>] tables");
  std::vector<std::string> names;
  for (auto&& [name, profile] : *profiles) {
    const toml::table& table = reader.TableElement(profile, path.Key(name.str()));
    reader.RefuseUnknownKeys(table, path.Key(name.str()), kProfileKeys);
    for (std::string_view key : kMergedProfileTables) {
      if (const toml::node* value = table.get(key); value != nullptr && !value->is_table())
        reader.Fail(*value, path.Key(name.str()).Key(key), "must be a table (its keys replace the file's one by one)");
    }
    names.emplace_back(name.str());
  }
  if (wanted.empty())
    reader.Fail(
        *node, path,
        fmt::format("the file defines profiles {}: choose one (eqbench run --profile NAME)", fmt::join(names, ", ")));
  toml::node* chosen = profiles->get(wanted);
  if (chosen == nullptr)
    reader.Fail(*node, path, fmt::format("no profile '{}' (profiles: {})", wanted, fmt::join(names, ", ")));
  toml::table selected = std::move(*chosen->as_table());
  root.erase("profile");
  for (auto&& [key, value] : selected) {
    toml::table* base = root.get_as<toml::table>(key);
    const bool merged = std::find(std::begin(kMergedProfileTables), std::end(kMergedProfileTables), key.str()) !=
                        std::end(kMergedProfileTables);
    if (merged && base != nullptr) {
      for (auto&& [inner_key, inner_value] : *value.as_table())
        base->insert_or_assign(inner_key, std::move(inner_value));
      continue;
    }
    // A profile's repetition count replaces the file's, whichever of the two keys each uses.
    if (key.str() == "repetitions") root.erase("seeds");
    if (key.str() == "seeds") root.erase("repetitions");
    root.insert_or_assign(key, std::move(value));
  }
  return names;
}
std::string Quoted(std::int64_t value) { return std::to_string(value); }

// Reads one experiment file with one Read* method per table, in an order where each check finds
// what it depends on (units after the dataset, the baseline after the methods).
class ExperimentParser {
 public:
  ExperimentParser(toml::table& root, const std::filesystem::path& file, const LoadOptions& options)
      : root_(root), file_(file), reader_(file.string()), options_(options) {}

  Experiment Parse() {
    experiment_.profiles = ApplyProfile(root_, reader_, options_.profile);
    experiment_.profile = options_.profile;
    reader_.RefuseUnknownKeys(root_, {},
                              {"name", "description", "master_seed", "repetitions", "seeds", "equalizers", "budget",
                               "baseline", "require_plugins", "dataset", "split", "windows", "segments", "evaluators",
                               "method", "reference", "encoder_training", "report", "memory_limit_mb"});
    experiment_.file = file_;
    experiment_.name = reader_.RequiredText(root_, {}, "name");
    experiment_.description = reader_.OptionalString(root_, {}, "description").value_or("");
    experiment_.require_plugins = reader_.OptionalBoolean(root_, {}, "require_plugins").value_or(false);
    if (root_.contains("memory_limit_mb"))
      experiment_.memory_limit_mb =
          reader_.IntegerInRange(root_, {}, "memory_limit_mb", kMinMemoryLimitMb, kMaxMemoryLimitMb, std::nullopt);
    ReadDataset();
    ReadSegments();
    ReadWindows();
    ReadSplits();
    ReadEqualizers();
    ReadSeeds();
    ReadEncoderTraining();
    ReadEvaluators();
    experiment_.budget = reader_.IntegerInRange(root_, {}, "budget", 1, kInt64Max, std::nullopt);
    ReadMethods();
    CheckPlugins();
    if (const toml::table* report = reader_.OptionalTable(root_, {}, "report")) {
      experiment_.report = internal::ReadReportSettings(reader_, *report, KeyPath().Key("report"), experiment_.splits,
                                                        RowLabels(), experiment_.objectives);
      if (experiment_.report.objectives_as_rows && experiment_.RowObjectives())
        reader_.Fail(TomlReader::NodeOrTable(*report, "objectives_as_rows"),
                     KeyPath().Key("report").Key("objectives_as_rows"),
                     "cannot be used when the methods set their own objectives");
    }
    ReadBaseline();
    ReadReferences();
    return std::move(experiment_);
  }

 private:
  void ReadDataset() {
    const KeyPath path = KeyPath().Key("dataset");
    const toml::table* table = reader_.OptionalTable(root_, {}, "dataset");
    if (table == nullptr) reader_.Fail(root_, path, "missing (a table with 'path', or 'preset' and 'seed')");
    reader_.RefuseUnknownKeys(*table, path,
                              {"path", "preset", "seed", "units", "shifted_units", "samples_per_unit", "channels",
                               "units_per_channel", "through"});
    const std::optional<std::string> folder = reader_.OptionalString(*table, path, "path");
    const std::optional<std::string> preset = reader_.OptionalString(*table, path, "preset");
    if (folder && preset) reader_.Fail(*table->get("preset"), path.Key("preset"), "give 'path' or 'preset', not both");
    if (!folder && !preset)
      reader_.Fail(*table, path, "needs 'path' (a dataset folder) or 'preset' (a dataset to generate)");
    if (folder) {
      ReadDatasetFolder(*table, path, *folder);
    } else {
      ReadGeneratedDataset(*table, path, *preset);
    }
  }

  void ReadDatasetFolder(const toml::table& table, const KeyPath& path, const std::string& folder) {
    for (std::string_view key :
         {"seed", "units", "shifted_units", "samples_per_unit", "channels", "units_per_channel", "through"}) {
      if (const toml::node* node = table.get(key))
        reader_.Fail(*node, path.Key(key), "only with 'preset' (a dataset folder's manifest holds it)");
    }
    const toml::node& node = *table.get("path");
    if (folder.empty()) reader_.Fail(node, path.Key("path"), "must not be empty");
    DatasetSpec& dataset = experiment_.dataset;
    dataset.path = file_.parent_path() / folder;  // an absolute `folder` replaces the parent
    DatasetShape shape;
    try {
      shape = options_.read_dataset_shape ? options_.read_dataset_shape(dataset.path)
                                          : ShapeOf(Dataset::Load(dataset.path));
    } catch (const InputError& error) {
      reader_.Fail(node, path.Key("path"), error.what());
    }
    dataset.units = shape.units;
    dataset.samples_per_unit = shape.shortest_unit_samples;
    dataset.checksum = shape.checksum;
  }

  void ReadGeneratedDataset(const toml::table& table, const KeyPath& path, const std::string& preset) {
    const GeneratorConfig defaults;
    DatasetSpec& dataset = experiment_.dataset;
    dataset.preset = preset;
    dataset.seed = static_cast<std::uint64_t>(reader_.IntegerInRange(table, path, "seed", 0, kInt64Max, std::nullopt));
    dataset.units = static_cast<int>(
        reader_.IntegerInRange(table, path, "units", 1, std::numeric_limits<int>::max(), defaults.units));
    dataset.shifted_units = static_cast<int>(reader_.IntegerInRange(
        table, path, "shifted_units", 0, std::numeric_limits<int>::max(), defaults.shifted_units));
    dataset.samples_per_unit = static_cast<std::size_t>(reader_.IntegerInRange(
        table, path, "samples_per_unit", 1, kInt64Max, static_cast<std::int64_t>(defaults.samples_per_unit)));

    ReadChannels(table, path);

    GeneratorConfig config = GeneratorConfigOf(dataset);
    // The runner supplies the real probe; the generator's check only asks that there is one.
    config.mask_margin_probe = [](std::span<const float>) { return 0.0; };
    std::string error;
    if (config.IsValid(&error)) return;
    // The generator's messages name its command-line flag: report them at the matching key.
    constexpr std::pair<std::string_view, std::string_view> kFlagKeys[] = {
        {"--preset: ", "preset"},
        {"--units: ", "units"},
        {"--shifted-units: ", "shifted_units"},
        {"--samples-per-unit: ", "samples_per_unit"},
        {"--units-per-channel: ", "units_per_channel"},
        {"--through: ", "through"}};
    for (const auto& [flag, key] : kFlagKeys) {
      if (error.starts_with(flag))
        reader_.Fail(TomlReader::NodeOrTable(table, key), path.Key(key), error.substr(flag.size()));
    }
    reader_.Fail(table, path, error);
  }

  // [dataset] channels (Touchstone files relative to the experiment file), units_per_channel and
  // through: units_per_channel units on each file, so `units` follows from them.
  void ReadChannels(const toml::table& table, const KeyPath& path) {
    DatasetSpec& dataset = experiment_.dataset;
    const toml::array* channels = reader_.OptionalArray(table, path, "channels");
    if (channels == nullptr) {
      for (std::string_view key : {"units_per_channel", "through"})
        if (const toml::node* node = table.get(key)) reader_.Fail(*node, path.Key(key), "only with 'channels'");
      return;
    }
    if (channels->empty()) reader_.Fail(*channels, path.Key("channels"), "must name at least one Touchstone file");
    if (const toml::node* units = table.get("units"))
      reader_.Fail(*units, path.Key("units"), "not with 'channels' (the units are units_per_channel per channel file)");
    dataset.units_per_channel = static_cast<int>(
        reader_.IntegerInRange(table, path, "units_per_channel", 1, std::numeric_limits<int>::max(), 1));
    dataset.through = reader_.OptionalString(table, path, "through").value_or("auto");
    try {
      ParseThroughChoice(dataset.through, "");
    } catch (const InputError& error) {
      reader_.Fail(*table.get("through"), path.Key("through"), error.what());
    }
    for (std::size_t i = 0; i < channels->size(); ++i) {
      const toml::node& element = *channels->get(i);
      const KeyPath element_path = path.Key("channels").Index(i);
      const fs::path file = file_.parent_path() / reader_.StringElement(element, element_path);
      std::error_code ec;
      if (!fs::is_regular_file(file, ec))
        reader_.Fail(element, element_path, fmt::format("{}: no such file", file.string()));
      dataset.channel_files.push_back(file);
      dataset.channel_sha256.push_back(Sha256OfFile(file));
    }
    dataset.units = static_cast<int>(channels->size()) * dataset.units_per_channel;
  }

  void ReadWindows() {
    const KeyPath path = KeyPath().Key("windows");
    const toml::table empty;
    const toml::table* found = reader_.OptionalTable(root_, {}, "windows");
    const toml::table& table = found != nullptr ? *found : empty;  // every key has a default
    reader_.RefuseUnknownKeys(table, path, {"length", "stride", "count"});
    const WindowSpec defaults;
    WindowSpec& windows = experiment_.windows;
    windows.length = static_cast<std::size_t>(
        reader_.IntegerInRange(table, path, "length", 2, kInt64Max, static_cast<std::int64_t>(defaults.length)));
    windows.stride = static_cast<std::size_t>(
        reader_.IntegerInRange(table, path, "stride", 1, kInt64Max, static_cast<std::int64_t>(defaults.stride)));
    windows.count = static_cast<std::size_t>(
        reader_.IntegerInRange(table, path, "count", 0, kInt64Max, static_cast<std::int64_t>(defaults.count)));

    const std::size_t samples = experiment_.dataset.samples_per_unit;
    const RecordSegments& record = experiment_.segments.record;
    const std::size_t scored = record.Scored(samples).size();
    const std::string where = record.segmented()
                                  ? fmt::format("the scored segment of a unit ({} of its {} samples)", scored, samples)
                                  : fmt::format("a unit of {} samples", samples);
    if (windows.length > scored)
      reader_.Fail(TomlReader::NodeOrTable(table, "length"), path.Key("length"),
                   fmt::format("a window of {} samples does not fit {}", windows.length, where));
    const std::size_t fitting = windows.Offsets(scored).size();
    if (windows.count > fitting)
      reader_.Fail(*table.get("count"), path.Key("count"),
                   fmt::format("{} windows per unit asked for, but only {} windows of {} samples at stride {} fit "
                               "in {}",
                               windows.count, fitting, windows.length, windows.stride, where));
    // The segments hold the training and validation windows asked for (checked once the length is known).
    const Segments& segments = experiment_.segments;
    const auto check_segment = [&](RecordSegments::Range range, std::int64_t wanted, std::string_view what,
                                   std::string_view key) {
      const std::size_t starts = range.size() >= windows.length ? range.size() - windows.length + 1 : 0;
      if (static_cast<std::size_t>(wanted) > starts)
        reader_.Fail(TomlReader::NodeOrTable(segments_table_ != nullptr ? *segments_table_ : root_, key),
                     KeyPath().Key("segments").Key(key),
                     fmt::format("{} {} windows per unit asked for, but the {} segment ({} of {} samples) holds {} "
                                 "distinct windows of {} samples",
                                 wanted, what, what, range.size(), samples, starts, windows.length));
    };
    check_segment(record.Training(samples), segments.train_windows_per_unit, "training", "train_windows_per_unit");
    check_segment(record.Validation(samples), segments.validation_windows_per_unit, "validation",
                  "validation_windows_per_unit");
  }

  // [segments] (optional): the record layout and the learning methods' window counts.
  void ReadSegments() {
    const KeyPath path = KeyPath().Key("segments");
    segments_table_ = reader_.OptionalTable(root_, {}, "segments");
    const toml::table empty;
    const toml::table& table = segments_table_ != nullptr ? *segments_table_ : empty;
    reader_.RefuseUnknownKeys(table, path,
                              {"train", "validation", "train_windows_per_unit", "validation_windows_per_unit"});
    Segments& segments = experiment_.segments;
    segments.record.train = reader_.OptionalNumber(table, path, "train").value_or(0.0);
    segments.record.validation = reader_.OptionalNumber(table, path, "validation").value_or(0.0);
    std::string error;
    if (!segments.record.IsValid(&error)) {
      const std::string key = error.substr(0, error.find(':'));
      const std::string_view at = key == "train" || key == "validation" ? std::string_view(key) : "train";
      reader_.Fail(TomlReader::NodeOrTable(table, at), path.Key(at),
                   error.starts_with(key + ": ") ? error.substr(key.size() + 2) : error);
    }
    const Segments defaults;
    segments.train_windows_per_unit =
        reader_.IntegerInRange(table, path, "train_windows_per_unit", 1, kInt64Max, defaults.train_windows_per_unit);
    segments.validation_windows_per_unit = reader_.IntegerInRange(table, path, "validation_windows_per_unit", 1,
                                                                  kInt64Max, defaults.validation_windows_per_unit);
  }

  // The array of tables `[[key]]`, refusing a missing, empty or plain table/array.
  const toml::array& ArrayOfTables(std::string_view key, std::string_view missing) const {
    const KeyPath path = KeyPath().Key(key);
    const toml::node* node = root_.get(key);
    if (node == nullptr) reader_.Fail(root_, path, missing);
    const toml::array* array = node->as_array();
    if (array == nullptr || array->empty() || !array->is_array_of_tables())
      reader_.Fail(*node, path, fmt::format("must be one or more [[{}]] tables", key));
    return *array;
  }

  // A list whose elements `read` converts, refusing an empty list and repeated elements.
  template <typename Read>
  auto UniqueList(const toml::array& array, const KeyPath& path, Read read) const {
    std::vector<decltype(read(*array.get(0), path))> values;
    if (array.empty()) reader_.Fail(array, path, "must not be empty");
    for (std::size_t i = 0; i < array.size(); ++i) {
      const toml::node& element = *array.get(i);
      auto value = read(element, path.Index(i));
      if (std::find(values.begin(), values.end(), value) != values.end())
        reader_.Fail(element, path.Index(i), fmt::format("{} is listed twice", Quoted(value)));
      values.push_back(std::move(value));
    }
    return values;
  }

  std::string KnownName(const toml::node& element, const KeyPath& path, const std::vector<std::string>& known,
                        std::string_view what) const {
    std::string name = reader_.StringElement(element, path);
    if (std::find(known.begin(), known.end(), name) == known.end())
      reader_.Fail(element, path, fmt::format("unknown {} '{}' (known: {})", what, name, fmt::join(known, ", ")));
    return name;
  }

  std::vector<std::string> UniqueNames(const toml::array& array, const KeyPath& path,
                                       const std::vector<std::string>& known, std::string_view what) const {
    return UniqueList(
        array, path, [&](const toml::node& element, const KeyPath& at) { return KnownName(element, at, known, what); });
  }

  std::vector<int> ReadUnits(const toml::table& table, const KeyPath& path, std::string_view key) const {
    const int units = experiment_.dataset.total_units();
    return UniqueList(
        reader_.RequiredArray(table, path, key), path.Key(key), [&](const toml::node& element, const KeyPath& at) {
          const std::int64_t unit = reader_.IntegerElement(element, at);
          if (unit < 1 || unit > units)
            reader_.Fail(element, at, fmt::format("unit {} is not in the dataset (units 1..{})", unit, units));
          return static_cast<int>(unit);
        });
  }

  void ReadSplits() {
    const toml::array& splits =
        ArrayOfTables("split", "missing: at least one [[split]] with train_units and test_units");
    for (std::size_t i = 0; i < splits.size(); ++i) {
      const KeyPath path = KeyPath().Key("split").Index(i);
      const toml::table& table = *splits.get(i)->as_table();
      reader_.RefuseUnknownKeys(table, path,
                                {"label", "train_units", "test_units", "observation_noise", "block", "block_units"});
      DataSplit split;
      split.label = reader_.RequiredLabel(table, path, "label");
      split.train_units = ReadUnits(table, path, "train_units");
      split.test_units = ReadUnits(table, path, "test_units");
      if (const std::optional<double> noise = reader_.OptionalNumber(table, path, "observation_noise")) {
        if (!(std::isfinite(*noise) && *noise >= 0.0 && *noise <= 10.0))
          reader_.Fail(*table.get("observation_noise"), path.Key("observation_noise"),
                       "must be a number in [0, 10] (noise rms relative to the window's standard deviation)");
        split.observation_noise = *noise;
      }
      if (const std::optional<std::string> block = reader_.OptionalString(table, path, "block")) {
        if (block->empty() || block->find_first_not_of(' ') == std::string::npos)
          reader_.Fail(*table.get("block"), path.Key("block"), "must not be empty (leave it out for the main tables)");
        split.block = *block;
      }
      ReadBlockUnits(table, path, split);
      for (const DataSplit& earlier : experiment_.splits) {
        if (earlier.label == split.label)
          reader_.Fail(*table.get("label"), path.Key("label"), fmt::format("'{}' is used twice", split.label));
        if (earlier.train_units == split.train_units && earlier.test_units == split.test_units &&
            earlier.observation_noise == split.observation_noise)
          reader_.Fail(table, path,
                       fmt::format("has the same units as split '{}'{}", earlier.label,
                                   split.observation_noise > 0.0 ? " and the same observation_noise" : ""));
      }
      experiment_.splits.push_back(std::move(split));
    }
  }

  // block_units = { "<block title>" = [units], ... }: held-out test units reported apart.
  void ReadBlockUnits(const toml::table& table, const KeyPath& path, DataSplit& split) {
    const toml::node* node = table.get("block_units");
    if (node == nullptr) return;
    const KeyPath at = path.Key("block_units");
    const toml::table* blocks = node->as_table();
    if (blocks == nullptr) reader_.Fail(*node, at, "must be a table of block title = [units]");
    for (const auto& [title, units_node] : *blocks) {
      const std::string block(title.str());
      const KeyPath key = at.Key(block);
      if (block.find_first_not_of(' ') == std::string::npos || block == split.block)
        reader_.Fail(units_node, key, "must name a block other than the split's own");
      for (int unit : ReadUnits(*blocks, at, block)) {
        if (std::find(split.test_units.begin(), split.test_units.end(), unit) == split.test_units.end())
          reader_.Fail(units_node, key, fmt::format("unit {} is not one of the split's test_units", unit));
        if (std::find(split.train_units.begin(), split.train_units.end(), unit) != split.train_units.end())
          reader_.Fail(units_node, key, fmt::format("unit {} is a training unit (a block holds held-out units)", unit));
        if (!split.unit_blocks.emplace(unit, block).second)
          reader_.Fail(units_node, key, fmt::format("unit {} is in two blocks", unit));
      }
    }
  }

  void ReadEqualizers() {
    const KeyPath path = KeyPath().Key("equalizers");
    experiment_.equalizers =
        UniqueNames(reader_.RequiredArray(root_, {}, "equalizers"), path, equalizers::EqualizerNames(), "equalizer");
  }

  void ReadSeeds() {
    experiment_.master_seed =
        static_cast<std::uint64_t>(reader_.IntegerInRange(root_, {}, "master_seed", 0, kInt64Max, std::nullopt));
    const toml::node* listed = root_.get("seeds");
    if (!root_.contains("repetitions") && listed == nullptr)
      reader_.Fail(root_, KeyPath().Key("repetitions"),
                   "missing (how many repetitions; or 'seeds', a list of repetition numbers)");
    if (root_.contains("repetitions") && listed != nullptr)
      reader_.Fail(*listed, KeyPath().Key("seeds"), "give 'repetitions' or 'seeds', not both");
    if (listed == nullptr) {
      const std::int64_t count = reader_.IntegerInRange(root_, {}, "repetitions", 1, kMaxRepetitions, std::nullopt);
      for (std::int64_t r = 1; r <= count; ++r) experiment_.repetitions.push_back(static_cast<std::uint64_t>(r));
      return;
    }
    const KeyPath path = KeyPath().Key("seeds");
    const std::vector<std::int64_t> seeds =
        UniqueList(reader_.RequiredArray(root_, {}, "seeds"), path, [&](const toml::node& element, const KeyPath& at) {
          const std::int64_t seed = reader_.IntegerElement(element, at);
          if (seed < 0) reader_.Fail(element, at, fmt::format("must not be negative, got {}", seed));
          return seed;
        });
    if (static_cast<std::int64_t>(seeds.size()) > kMaxRepetitions)
      reader_.Fail(*listed, path, fmt::format("at most {} repetitions", kMaxRepetitions));
    for (std::int64_t seed : seeds) experiment_.repetitions.push_back(static_cast<std::uint64_t>(seed));
  }

  void ReadEvaluators() {
    const KeyPath path = KeyPath().Key("evaluators");
    const toml::table* table = reader_.OptionalTable(root_, {}, "evaluators");
    if (table == nullptr) {
      experiment_.objectives = {kTrueEye};
      return;
    }
    reader_.RefuseUnknownKeys(*table, path, {"objective", "scoring", "latent", "deployment"});
    const toml::node* objective = table->get("objective");
    if (objective == nullptr) {
      experiment_.objectives = {kTrueEye};
    } else if (const toml::array* list = objective->as_array()) {
      experiment_.objectives =
          UniqueList(*list, path.Key("objective"),
                     [&](const toml::node& element, const KeyPath& at) { return EvaluatorName(element, at); });
    } else {
      experiment_.objectives = {EvaluatorName(*objective, path.Key("objective"))};
    }
    experiment_.scoring = reader_.OptionalString(*table, path, "scoring").value_or(kTrueEye);
    if (experiment_.scoring != kTrueEye)
      reader_.Fail(*table->get("scoring"), path.Key("scoring"),
                   fmt::format("must be \"eye\", got '{}': every answer is scored with the true eye, whatever the "
                               "method optimized against",
                               experiment_.scoring));
    experiment_.latent = internal::ReadLatentSettings(reader_, *table, path, experiment_, file_);
    ReadDeployment(*table, path);
  }

  // [evaluators.deployment]: sigma_unc needs a latent model, so some cell must have one.
  void ReadDeployment(const toml::table& evaluators, const KeyPath& evaluators_path) {
    const toml::table* table = reader_.OptionalTable(evaluators, evaluators_path, "deployment");
    if (table == nullptr) return;
    const KeyPath path = evaluators_path.Key("deployment");
    experiment_.deployment = internal::ReadDeploymentSettings(reader_, *table, path);
    const bool any =
        std::any_of(experiment_.objectives.begin(), experiment_.objectives.end(),
                    [&](const std::string& objective) { return experiment_.latent.ModelOfCell(objective) != nullptr; });
    if (!any)
      reader_.Fail(*table, path,
                   "needs a latent model for sigma_unc: a latent objective, or [evaluators.latent] with a state model");
  }

  // An objective evaluator's name: one the build has, or "latent:<model name>" when it has "latent".
  std::string EvaluatorName(const toml::node& element, const KeyPath& path) const {
    const std::string name = reader_.StringElement(element, path);
    const std::vector<std::string>& known = options_.objective_evaluators;
    if (name.starts_with(kLatentPrefix) && std::find(known.begin(), known.end(), kLatent) != known.end()) {
      if (!internal::IsModelName(internal::ModelNameOf(name)))
        reader_.Fail(element, path,
                     fmt::format("'{}': a latent objective is 'latent' or 'latent:<model name>' (letters, "
                                 "digits, '_' and '-')",
                                 name));
      return name;
    }
    return KnownName(element, path, known, "evaluator");
  }

  // [encoder_training]: every key has a default.
  void ReadEncoderTraining() {
    const KeyPath path = KeyPath().Key("encoder_training");
    const toml::table empty;
    const toml::table* found = reader_.OptionalTable(root_, {}, "encoder_training");
    const toml::table& table = found != nullptr ? *found : empty;
    reader_.RefuseUnknownKeys(table, path,
                              {"windows_per_unit", "equalized_per_window", "validation_fraction", "epochs",
                               "latent_dim", "hidden", "beta", "input", "lambda_area", "seed"});
    EncoderTraining& t = experiment_.encoder_training;
    t.windows_per_unit = reader_.IntegerInRange(table, path, "windows_per_unit", 1, kInt64Max, t.windows_per_unit);
    t.equalized_per_window = reader_.IntegerInRange(table, path, "equalized_per_window", 0, 16, t.equalized_per_window);
    t.epochs = reader_.IntegerInRange(table, path, "epochs", 1, 100000, t.epochs);
    t.latent_dim = reader_.IntegerInRange(table, path, "latent_dim", 1, 1024, t.latent_dim);
    t.hidden = reader_.IntegerInRange(table, path, "hidden", 2, 65536, t.hidden);
    t.seed = reader_.IntegerInRange(table, path, "seed", 0, kInt64Max, t.seed);
    t.input = reader_.Choice(table, path, "input", t.input, latent::InputTransformNames());
    auto number = [&](std::string_view key, double lo, double hi, double fallback) {
      const std::optional<double> value = reader_.OptionalNumber(table, path, key);
      if (!value) return fallback;
      if (!(std::isfinite(*value) && *value >= lo && *value < hi))
        reader_.Fail(*table.get(key), path.Key(key), fmt::format("must be in [{}, {})", lo, hi));
      return *value;
    };
    t.validation_fraction = number("validation_fraction", 0.0, 0.5, t.validation_fraction);
    t.beta = number("beta", 0.0, 1e6, t.beta);
    t.lambda_area = number("lambda_area", 0.0, 1e6, t.lambda_area);
  }

  void ReadMethods() {
    const toml::array& methods = ArrayOfTables("method", "missing: at least one [[method]] with plugin and label");
    for (std::size_t i = 0; i < methods.size(); ++i) {
      const KeyPath path = KeyPath().Key("method").Index(i);
      const toml::table& table = *methods.get(i)->as_table();
      reader_.RefuseUnknownKeys(table, path, {"plugin", "label", "options", "variants", "objective", "block"});
      Method method;
      method.plugin = reader_.RequiredText(table, path, "plugin");
      method.label = reader_.RequiredLabel(table, path, "label");
      for (const Method& earlier : experiment_.methods) {
        if (earlier.label == method.label)
          reader_.Fail(*table.get("label"), path.Key("label"),
                       fmt::format("'{}' is already the label of another method", method.label));
      }
      method.options = ReadOptions(table, path);
      if (const std::optional<std::string> objective = reader_.OptionalString(table, path, "objective")) {
        if (std::find(experiment_.objectives.begin(), experiment_.objectives.end(), *objective) ==
            experiment_.objectives.end())
          reader_.Fail(*table.get("objective"), path.Key("objective"),
                       fmt::format("'{}' is not an objective of [evaluators] objective ({})", *objective,
                                   fmt::join(experiment_.objectives, ", ")));
        method.objective = *objective;
      }
      if (const std::optional<std::string> block = reader_.OptionalString(table, path, "block")) {
        if (block->find_first_not_of(' ') == std::string::npos)
          reader_.Fail(*table.get("block"), path.Key("block"), "must not be empty (leave it out for the main tables)");
        method.block = *block;
      }
      if (const toml::array* variants = reader_.OptionalArray(table, path, "variants")) {
        if (variants->empty())
          reader_.Fail(*variants, path.Key("variants"), "must not be empty (leave it out for a single row)");
        for (std::size_t j = 0; j < variants->size(); ++j)
          method.variants.push_back(ReadVariant(*variants, j, path, method));
      }
      experiment_.methods.push_back(std::move(method));
      method_tables_.push_back(&table);
    }
    // Either every method names its objective or none does: a table then holds each row once.
    const auto chooses = [](const Method& m) { return !m.objective.empty(); };
    const auto choosing = std::count_if(experiment_.methods.begin(), experiment_.methods.end(), chooses);
    if (choosing > 0 && choosing < static_cast<std::ptrdiff_t>(experiment_.methods.size())) {
      for (std::size_t i = 0; i < experiment_.methods.size(); ++i)
        if (!chooses(experiment_.methods[i]))
          reader_.Fail(*method_tables_[i], KeyPath().Key("method").Index(i).Key("objective"),
                       "missing: when one method sets its objective, every method must");
    }
  }

  MethodVariant ReadVariant(const toml::array& variants, std::size_t j, const KeyPath& method_path,
                            const Method& method) const {
    const KeyPath path = method_path.Key("variants").Index(j);
    const toml::table& table = reader_.TableElement(*variants.get(j), path);
    reader_.RefuseUnknownKeys(table, path, {"label", "options"});
    MethodVariant variant;
    variant.label = reader_.RequiredLabel(table, path, "label");
    for (const MethodVariant& earlier : method.variants) {
      if (earlier.label == variant.label)
        reader_.Fail(*table.get("label"), path.Key("label"),
                     fmt::format("'{}' is already a variant of method '{}'", variant.label, method.label));
    }
    variant.options = ReadOptions(table, path);
    return variant;
  }

  nlohmann::json ReadOptions(const toml::table& table, const KeyPath& path) const {
    const toml::table* options = reader_.OptionalTable(table, path, "options");
    return options != nullptr ? reader_.OptionsToJson(*options, path.Key("options")) : nlohmann::json::object();
  }

  // Asks each method's plugin about every options set it will run with; a method without an
  // installed plugin is listed as missing (an error under require_plugins).
  void CheckPlugins() {
    for (std::size_t i = 0; i < experiment_.methods.size(); ++i) {
      const Method& method = experiment_.methods[i];
      const toml::table& table = *method_tables_[i];
      const KeyPath path = KeyPath().Key("method").Index(i);
      const std::optional<InstalledPlugin> plugin = options_.find_plugin(method.plugin);
      if (!plugin) {
        if (experiment_.require_plugins)
          reader_.Fail(*table.get("plugin"), path.Key("plugin"),
                       fmt::format("plugin '{}' is not installed (require_plugins = true)", method.plugin));
        experiment_.missing.push_back({method.plugin, method.label, TomlReader::Line(table)});
        continue;
      }
      experiment_.methods[i].file_options = plugin->file_options;
      if (method.variants.empty()) {
        if (auto problem = CheckOptions(*plugin, method.options)) FailOptions(table, path, nullptr, {}, *problem);
        continue;
      }
      const toml::array& variants = *table.get("variants")->as_array();
      for (std::size_t j = 0; j < method.variants.size(); ++j) {
        if (auto problem = CheckOptions(*plugin, WithOverrides(method.options, method.variants[j].options)))
          FailOptions(table, path, variants.get(j)->as_table(), path.Key("variants").Index(j), *problem);
      }
    }
  }

  // The plugin's verdict on an options set, then whether each file it names can be read.
  std::optional<OptionsProblem> CheckOptions(const InstalledPlugin& plugin, const nlohmann::json& options) const {
    if (std::optional<OptionsProblem> problem = plugin.check_options(options)) return problem;
    for (const std::string& name : plugin.file_options) {
      const auto value = options.find(name);
      if (value == options.end() || !value->is_string()) continue;
      const std::filesystem::path file = file_.parent_path() / value->get<std::string>();
      std::error_code ignored;
      const char* problem = !std::filesystem::exists(file, ignored)            ? "no such file"
                            : !std::filesystem::is_regular_file(file, ignored) ? "not a regular file"
                            : !std::ifstream(file, std::ios::binary)           ? "it cannot be opened"
                                                                               : nullptr;
      if (problem != nullptr)
        return OptionsProblem{name, fmt::format("cannot read the file {}: {}", file.string(), problem)};
    }
    return std::nullopt;
  }

  // Reports a plugin's problem with an options set where the user would fix it: at the option
  // in the variant that sets it, else in the method, else (a missing option) at the table.
  [[noreturn]] void FailOptions(const toml::table& method, const KeyPath& method_path, const toml::table* variant,
                                const KeyPath& variant_path, const OptionsProblem& problem) const {
    const toml::table& owner = variant != nullptr ? *variant : method;
    const KeyPath& owner_path = variant != nullptr ? variant_path : method_path;
    if (problem.option.empty()) reader_.Fail(owner, owner_path.Key("options"), problem.problem);
    const std::pair<const toml::table*, const KeyPath*> sources[] = {{variant, &variant_path}, {&method, &method_path}};
    for (const auto& [table, path] : sources) {
      if (table == nullptr) continue;
      if (const toml::table* options = table->get_as<toml::table>("options")) {
        if (const toml::node* value = options->get(problem.option))
          reader_.Fail(*value, path->Key("options").Key(problem.option), problem.problem);
      }
    }
    reader_.Fail(owner, owner_path.Key("options").Key(problem.option), problem.problem);
  }

  // The labels of the tables' rows: the method rows, or with [report] objectives_as_rows every
  // "<row> [<objective>]".
  std::vector<std::string> RowLabels() const {
    std::vector<std::string> labels;
    for (const MethodRow& row : experiment_.Rows()) labels.push_back(row.label);
    return experiment_.report.objectives_as_rows ? internal::ObjectiveRowLabels(labels, experiment_.objectives)
                                                 : labels;
  }

  void ReadBaseline() {
    experiment_.baseline = reader_.RequiredString(root_, {}, "baseline");
    const std::vector<std::string> labels = RowLabels();
    if (std::find(labels.begin(), labels.end(), experiment_.baseline) == labels.end())
      reader_.Fail(*root_.get("baseline"), KeyPath().Key("baseline"),
                   fmt::format("'{}' is not the label of a method or variant (labels: {})", experiment_.baseline,
                               fmt::join(labels, ", ")));
  }

  void ReadReferences() {
    const KeyPath path = KeyPath().Key("reference");
    const toml::table* table = reader_.OptionalTable(root_, {}, "reference");
    if (table == nullptr) return;
    reader_.RefuseUnknownKeys(*table, path, {"source", "values"});
    References& references = experiment_.references;
    references.source = reader_.RequiredText(*table, path, "source");
    const toml::table* values = reader_.OptionalTable(*table, path, "values");
    if (values == nullptr) reader_.Fail(*table, path.Key("values"), "missing (a table of row label -> equalizer)");
    const std::vector<std::string> labels = RowLabels();
    for (const auto& [label_key, by_label] : *values) {
      const std::string label(label_key.str());
      const KeyPath label_path = path.Key("values").Key(label);
      if (std::find(labels.begin(), labels.end(), label) == labels.end())
        reader_.Fail(by_label, label_path, "no method or variant has this label");
      const toml::table& equalizers = reader_.TableElement(by_label, label_path);
      for (const auto& [equalizer_key, by_equalizer] : equalizers) {
        const std::string equalizer(equalizer_key.str());
        const KeyPath at = label_path.Key(equalizer);
        const std::vector<std::string>& used = experiment_.equalizers;
        if (std::find(used.begin(), used.end(), equalizer) == used.end())
          reader_.Fail(by_equalizer, at,
                       fmt::format("not one of this experiment's equalizers ({})", fmt::join(used, ", ")));
        references.values[label][equalizer] =
            internal::ReadReferenceValues(reader_, reader_.TableElement(by_equalizer, at), at, experiment_.report);
      }
    }
  }

  toml::table& root_;                            // with the chosen profile applied by Parse
  const toml::table* segments_table_ = nullptr;  // [segments], when the file has it
  std::filesystem::path file_;
  TomlReader reader_;
  const LoadOptions& options_;
  Experiment experiment_;
  std::vector<const toml::table*> method_tables_;  // parallel to experiment_.methods
};

}  // namespace

std::vector<MethodRow> Experiment::Rows() const {
  std::vector<MethodRow> rows;
  for (std::size_t i = 0; i < methods.size(); ++i) {
    const Method& method = methods[i];
    const auto files_of = [&](const nlohmann::json& options) {
      std::map<std::string, std::filesystem::path> files;
      for (const std::string& name : method.file_options) {
        const auto value = options.find(name);
        if (value != options.end() && value->is_string())
          files.emplace(name,
                        std::filesystem::absolute(file.parent_path() / value->get<std::string>()).lexically_normal());
      }
      return files;
    };
    if (method.variants.empty()) {
      rows.push_back({i, method.plugin, method.label, "", method.label, method.options, method.objective, method.block,
                      files_of(method.options)});
      continue;
    }
    for (const MethodVariant& variant : method.variants) {
      nlohmann::json options = WithOverrides(method.options, variant.options);
      std::map<std::string, std::filesystem::path> files = files_of(options);
      rows.push_back({i, method.plugin, method.label, variant.label, method.label + "/" + variant.label,
                      std::move(options), method.objective, method.block, std::move(files)});
    }
  }
  return rows;
}

bool Experiment::RowObjectives() const { return !methods.empty() && !methods.front().objective.empty(); }

nlohmann::json Segments::ToJson() const {
  return {{"train", record.train},
          {"validation", record.validation},
          {"train_windows_per_unit", train_windows_per_unit},
          {"validation_windows_per_unit", validation_windows_per_unit}};
}

nlohmann::json EncoderTraining::ToJson() const {
  return {{"windows_per_unit", windows_per_unit},
          {"equalized_per_window", equalized_per_window},
          {"validation_fraction", validation_fraction},
          {"epochs", epochs},
          {"latent_dim", latent_dim},
          {"hidden", hidden},
          {"beta", beta},
          {"input", input},
          {"lambda_area", lambda_area},
          {"seed", seed}};
}

EncoderTraining EncoderTraining::For(const LatentModelRef& model) const {
  EncoderTraining t = *this;
  if (model.train_input) t.input = *model.train_input;
  if (model.train_lambda_area) t.lambda_area = *model.train_lambda_area;
  return t;
}

bool Experiment::IsMissing(const std::string& plugin) const {
  return std::any_of(missing.begin(), missing.end(), [&](const MissingPlugin& m) { return m.plugin == plugin; });
}

InstalledPlugin PluginWithSchema(sdk::OptionsSchema schema) {
  std::vector<std::string> file_options;
  for (const sdk::OptionSpec& spec : schema)
    if (spec.type == sdk::OptionType::kFile) file_options.push_back(spec.name);
  return {[schema = std::move(schema)](const nlohmann::json& options) -> std::optional<OptionsProblem> {
            if (!options.is_object()) return OptionsProblem{"", "options must be a table"};
            sdk::OptionValues values;
            std::string error;
            // One option at a time first, so that a problem is reported at the option it is about (against
            // its own spec: the other required options are not missing yet; an unknown key against all).
            for (const auto& [name, json_value] : options.items()) {
              const std::optional<sdk::OptionValue> value = ToOptionValue(json_value);
              if (!value) return OptionsProblem{name, "must be a string, an integer, a number or a boolean"};
              const auto spec =
                  std::find_if(schema.begin(), schema.end(), [&](const sdk::OptionSpec& s) { return s.name == name; });
              const sdk::OptionsSchema own = spec == schema.end() ? schema : sdk::OptionsSchema{*spec};
              if (!sdk::ValidateOptions(own, {{name, *value}}, &error)) {
                const std::string prefix = "option '" + name + "': ";  // the key is already in our message
                return OptionsProblem{name, error.starts_with(prefix) ? error.substr(prefix.size()) : error};
              }
              values.emplace(name, *value);
            }
            if (!sdk::ValidateOptions(schema, values, &error)) return OptionsProblem{"", error};
            return std::nullopt;
          },
          std::move(file_options)};
}

bool LoadOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error != nullptr) *error = why;
    return false;
  };
  if (!find_plugin) return fail("LoadOptions::find_plugin is required (the installed plugins)");
  if (objective_evaluators.empty()) return fail("LoadOptions::objective_evaluators must not be empty");
  return true;
}

Experiment ParseExperiment(std::string_view toml_text, const std::filesystem::path& file, const LoadOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  toml::table root;
  try {
    root = toml::parse(toml_text, file.string());
  } catch (const toml::parse_error& e) {
    throw InputError::AtLine(file.string(), e.source().begin.line, std::string(e.description()));
  }
  return ExperimentParser(root, file, options).Parse();
}

Experiment LoadExperiment(const std::filesystem::path& file, const LoadOptions& options) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string(), "cannot open the experiment file for reading");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return ParseExperiment(text, file, options);
}

GeneratorConfig GeneratorConfigOf(const DatasetSpec& dataset) {
  GeneratorConfig config;
  config.preset = dataset.preset;
  config.seed = dataset.seed;
  config.units = dataset.units;
  config.shifted_units = dataset.shifted_units;
  config.samples_per_unit = dataset.samples_per_unit;
  config.channel_files = dataset.channel_files;
  config.units_per_channel = dataset.units_per_channel;
  config.through = ParseThroughChoice(dataset.through, "through");
  return config;
}

DatasetShape ShapeOf(const Dataset& dataset) {
  DatasetShape shape;
  shape.units = dataset.unit_count();
  shape.shortest_unit_samples = std::numeric_limits<std::size_t>::max();
  for (const UnitInfo& unit : dataset.manifest().units)
    shape.shortest_unit_samples = std::min(shape.shortest_unit_samples, unit.samples);
  shape.checksum = dataset.manifest().Checksum();
  return shape;
}

}  // namespace eqbench::experiments
