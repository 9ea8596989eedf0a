// Test helper: the text of an experiment file (docs/experiments.md), built key by key so that a test
// writes only what it is about. Keys a test does not set take the values most tests use:
// master_seed 1, repetitions 1, equalizers ["dfe4"], budget 10, baseline "Random", windows of
// 10,000 samples at a stride of 10,000, one per unit.
#pragma once

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace eqbench::testing {

// `text` as a TOML basic string.
inline std::string TomlString(const std::string& text) {
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  return quoted + '"';
}

inline std::string TomlStrings(const std::vector<std::string>& items) {
  std::vector<std::string> quoted;
  for (const std::string& item : items) quoted.push_back(TomlString(item));
  return fmt::format("[{}]", fmt::join(quoted, ", "));
}

// The 1-based line of `text` on which `needle` first stands (0 when it does not): where the
// loader's errors point.
inline int LineOf(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string::npos) return 0;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

class ExperimentFile {
 public:
  explicit ExperimentFile(std::string name) : name_(std::move(name)) {}

  // Top-level keys the builder has no setter for, as written; they open the file (line 1 on).
  ExperimentFile& TopLevel(const std::string& lines) { return Append(top_, Line(lines)); }
  ExperimentFile& Description(const std::string& text) { return Set(description_, text); }
  ExperimentFile& Seed(std::uint64_t master_seed) { return Set(master_seed_, master_seed); }
  ExperimentFile& Repetitions(int repetitions) { return Set(repetitions_, repetitions); }
  ExperimentFile& Equalizers(std::vector<std::string> equalizers) { return Set(equalizers_, std::move(equalizers)); }
  ExperimentFile& Budget(int budget) { return Set(budget_, budget); }
  ExperimentFile& Baseline(const std::string& label) { return Set(baseline_, label); }

  // [dataset]: a folder, a generated DDR5-6400 dataset (seed 1; `more` adds keys such as
  // shifted_units), or the table's lines as written.
  ExperimentFile& DatasetPath(const std::filesystem::path& folder) {
    return Set(dataset_, "path = " + TomlString(folder.string()) + "\n");
  }
  ExperimentFile& Generated(int units, int samples_per_unit, const std::string& more = "") {
    return Set(dataset_, fmt::format("preset = \"ddr5-6400\"\nseed = 1\nunits = {}\n{}samples_per_unit = {}\n", units,
                                     more, samples_per_unit));
  }
  ExperimentFile& Dataset(const std::string& lines) { return Set(dataset_, Line(lines)); }

  // [windows]: `count` windows per unit (none: as many as fit).
  ExperimentFile& Windows(std::optional<int> count, int length = 10000, int stride = 10000) {
    windows_count_ = count;
    windows_length_ = length;
    windows_stride_ = stride;
    return *this;
  }

  // A [[split]]; `more` adds its other keys (observation_noise, block_units, ...).
  ExperimentFile& Split(const std::string& label, const std::vector<int>& train_units,
                        const std::vector<int>& test_units, const std::string& more = "") {
    return Append(splits_,
                  fmt::format("[[split]]\nlabel = {}\ntrain_units = [{}]\ntest_units = [{}]\n{}", TomlString(label),
                              fmt::join(train_units, ", "), fmt::join(test_units, ", "), Line(more)));
  }

  // [evaluators]: the objective evaluator (or several) and the scoring one.
  ExperimentFile& Objective(const std::string& evaluator) { return Set(objective_, TomlString(evaluator)); }
  ExperimentFile& Objectives(const std::vector<std::string>& evaluators) {
    return Set(objective_, TomlStrings(evaluators));
  }
  ExperimentFile& Scoring(const std::string& evaluator) { return Set(scoring_, TomlString(evaluator)); }
  // objective = "eye" and scoring = "eye", written out.
  ExperimentFile& EyeObjective() { return Objective("eye").Scoring("eye"); }

  // Whole tables as written ([evaluators.latent], [encoder_training], [segments], [report],
  // [reference], [profile.x], more [[split]]s...), after [evaluators] in the order given.
  ExperimentFile& Table(const std::string& text) { return Append(tables_, Line(text)); }

  // A [[method]] row; `options` is the inline table's inside (`levels = 2`), `more` its other keys.
  ExperimentFile& Method(const std::string& plugin, const std::string& label, const std::string& options = "",
                         const std::string& more = "") {
    std::string row = fmt::format("[[method]]\nplugin = {}\nlabel = {}\n", TomlString(plugin), TomlString(label));
    if (!options.empty()) row += fmt::format("options = {{ {} }}\n", options);
    return Append(methods_, row + Line(more));
  }
  // [[method]] rows as written.
  ExperimentFile& Methods(const std::string& text) { return Append(methods_, Line(text)); }

  std::string Text() const {
    std::string text = top_;
    text += "name = " + TomlString(name_) + "\n";
    if (description_) text += "description = " + TomlString(*description_) + "\n";
    text += fmt::format("master_seed = {}\nrepetitions = {}\nequalizers = {}\nbudget = {}\nbaseline = {}\n",
                        master_seed_, repetitions_, TomlStrings(equalizers_), budget_, TomlString(baseline_));
    if (dataset_) text += "[dataset]\n" + *dataset_;
    text += fmt::format("[windows]\nlength = {}\nstride = {}\n", windows_length_, windows_stride_);
    if (windows_count_) text += fmt::format("count = {}\n", *windows_count_);
    text += splits_;
    if (objective_ || scoring_) text += "[evaluators]\n";
    if (objective_) text += "objective = " + *objective_ + "\n";
    if (scoring_) text += "scoring = " + *scoring_ + "\n";
    return text + tables_ + methods_;
  }

  // Writes the text to `file` and returns `file`.
  std::filesystem::path Write(const std::filesystem::path& file) const {
    std::ofstream(file) << Text();
    return file;
  }

 private:
  template <typename T, typename V>
  ExperimentFile& Set(T& field, V&& value) {
    field = std::forward<V>(value);
    return *this;
  }
  ExperimentFile& Append(std::string& field, const std::string& text) {
    field += text;
    return *this;
  }
  // `text` ending in a newline (unless empty), so that what follows starts a line.
  static std::string Line(const std::string& text) { return text.empty() || text.back() == '\n' ? text : text + "\n"; }

  std::string name_;
  std::string top_;
  std::optional<std::string> description_;
  std::uint64_t master_seed_ = 1;
  int repetitions_ = 1;
  std::vector<std::string> equalizers_ = {"dfe4"};
  int budget_ = 10;
  std::string baseline_ = "Random";
  std::optional<std::string> dataset_;
  std::optional<int> windows_count_ = 1;
  int windows_length_ = 10000;
  int windows_stride_ = 10000;
  std::string splits_;
  std::optional<std::string> objective_;
  std::optional<std::string> scoring_;
  std::string tables_;
  std::string methods_;
};

}  // namespace eqbench::testing
