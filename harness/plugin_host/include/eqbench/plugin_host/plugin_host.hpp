// The host side of the plugin boundary: finds plugins (<name>.so) in the plugin folders, loads
// them with Boost.DLL, checks their ABI version and options schema, and creates optimizers with
// validated options. A loaded library stays loaded until the process exits (LibTorch must never
// be unloaded), and is loaded once however many PluginHost objects ask for it.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/sdk/plugin.hpp"

namespace eqbench::plugin_host {

// A plugin that cannot be used or a request the plugins cannot serve; what() is one line naming
// the file or the plugin. An InputError: the CLI prints it and exits with status 2.
class PluginError : public InputError {
 public:
  using InputError::InputError;
};

// What a plugin declares about itself.
struct PluginInfo {
  std::string name;
  std::string version;
  std::string summary;
  sdk::MethodKind kind = sdk::MethodKind::kSearch;
  sdk::OptionsSchema options;
  std::filesystem::path file;
};

// One optimizer made by a plugin, destroyed by the same plugin.
class HostedOptimizer {
 public:
  const PluginInfo& plugin() const { return *plugin_; }

  // False with a one-line message in *error when the plugin's Fit failed.
  bool Fit(sdk::TrainingSet& training, sdk::Progress& progress, std::string* error) {
    return optimizer_->Fit(training, progress, error);
  }

  // The plugin's answer; a malformed one (not objective.dim() values, or a value that is NaN or
  // outside [0, 1]) becomes Status::kFailed saying what is wrong.
  sdk::OptimizeResult Optimize(sdk::Task& task);

 private:
  friend class PluginHost;
  HostedOptimizer(const PluginInfo& plugin, const sdk::PluginDescriptor& descriptor, sdk::PluginOptimizer* optimizer)
      : plugin_(&plugin), optimizer_(optimizer, Destroyer{descriptor.destroy}) {}

  struct Destroyer {
    void (*destroy)(sdk::PluginOptimizer*) noexcept;
    void operator()(sdk::PluginOptimizer* optimizer) const { destroy(optimizer); }
  };
  const PluginInfo* plugin_;
  std::unique_ptr<sdk::PluginOptimizer, Destroyer> optimizer_;
};

// A file on the plugin path that cannot be used, and why (one line).
struct PluginProblem {
  std::filesystem::path file;
  std::string reason;
};

// Every plugin on the path: the usable ones and one problem per file that is not.
struct PluginScan {
  std::vector<const PluginInfo*> plugins;  // sorted by name
  std::vector<PluginProblem> problems;     // sorted by plugin name
};

class PluginHost {
 public:
  // The plugins are the *.so files of `folders` (each must exist, else PluginError). A name found
  // in two folders cannot be loaded (Load and Create refuse it, naming both files), since a run
  // must say which code it ran.
  explicit PluginHost(const std::vector<std::filesystem::path>& folders);

  // <folder of the running executable>/../plugins (build/plugins) when it exists, then each folder
  // of the colon-separated EQBENCH_PLUGIN_PATH.
  static std::vector<std::filesystem::path> DefaultFolders();

  const std::vector<std::filesystem::path>& folders() const { return folders_; }

  // The plugins on the path by file name, sorted, without loading them.
  std::vector<std::string> names() const;

  // Loads one plugin (only its own library: a run loads only the plugin it uses).
  const PluginInfo& Load(std::string_view name) const;

  // Loads every plugin; one that cannot be used (a load failure, a wrong ABI or declaration, a
  // name in two folders) becomes a problem instead of stopping the others.
  PluginScan LoadEach() const;

  // An optimizer of plugin `name` with `options` validated against its schema.
  HostedOptimizer Create(std::string_view name, const sdk::OptionValues& options) const;

 private:
  std::vector<std::filesystem::path> folders_;
  std::map<std::string, std::filesystem::path, std::less<>> files_;  // by plugin name
  std::map<std::string, PluginProblem, std::less<>> duplicates_;     // names in two folders: the second file
};

}  // namespace eqbench::plugin_host
