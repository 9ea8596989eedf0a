#include "eqbench/plugin_host/plugin_host.hpp"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

#include <fmt/format.h>
#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

namespace eqbench::plugin_host {

namespace fs = std::filesystem;

namespace {

// A library loaded into this process: usable (descriptor and info) or refused (error).
struct LoadedLibrary {
  boost::dll::shared_library library;
  const sdk::PluginDescriptor* descriptor = nullptr;
  PluginInfo info;
  std::string error;
};

// Every library this process loaded, by canonical path. Never destroyed, so never unloaded: not
// even at exit, when unloading LibTorch (or any library with live threads) can crash. Refused
// libraries stay too: their static constructors ran and may have started threads.
class LoadedLibraries {
 public:
  static LoadedLibraries& Instance() {
    static auto* instance = new LoadedLibraries;
    return *instance;
  }

  const LoadedLibrary& Load(const fs::path& path) {
    const std::lock_guard lock(mutex_);
    const fs::path key = fs::weakly_canonical(path);
    const auto found = libraries_.find(key);
    if (found != libraries_.end()) return found->second;
    return libraries_.emplace(key, Open(path)).first->second;
  }

 private:
  static LoadedLibrary Open(const fs::path& path);
  std::mutex mutex_;
  std::map<fs::path, LoadedLibrary> libraries_;
};

// Boost.DLL's message wraps dlerror's ("...(dlerror system message: <text>): <errno text>") and the
// errno text is unrelated: keep dlerror's.
std::string DlerrorText(const std::system_error& e) {
  const std::string what = e.what();
  const std::string_view marker = "dlerror system message: ";
  const std::size_t start = what.find(marker);
  const std::size_t end = what.rfind("): ");
  if (start == std::string::npos || end == std::string::npos || end < start) return what;
  return what.substr(start + marker.size(), end - start - marker.size());
}

bool IsPluginName(std::string_view name) {
  if (name.empty() || name[0] < 'a' || name[0] > 'z') return false;
  return std::all_of(name.begin(), name.end(),
                     [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-'; });
}

bool IsOneLine(const char* text) { return text != nullptr && text[0] != '\0' && sdk::OneLine(text) == text; }

// Why a loaded descriptor cannot be used, or nullopt with `info` filled in from it.
std::optional<std::string> CheckDescriptor(const sdk::PluginDescriptor& d, const fs::path& path, PluginInfo& info) {
  if (d.abi_version != sdk::kAbiVersion)
    return fmt::format(
        "built for eqbench plugin ABI {}, but this eqbench uses ABI {}: rebuild the plugin against "
        "this eqbench's SDK",
        d.abi_version, sdk::kAbiVersion);
  if (d.name == nullptr || !IsPluginName(d.name))
    return std::string("the plugin name must be lower-case letters, digits, '_' and '-', starting with a letter");
  if (path.stem() != d.name)
    return fmt::format("declares the name '{}', but the file is named {}: a plugin lives in <name>.so", d.name,
                       path.filename().string());
  if (!IsOneLine(d.version)) return std::string("the version must be one non-empty line");
  if (!IsOneLine(d.summary)) return std::string("the summary must be one non-empty line");
  if (d.kind != sdk::MethodKind::kSearch && d.kind != sdk::MethodKind::kLearning && d.kind != sdk::MethodKind::kModel)
    return fmt::format("declares an unknown method kind {}", static_cast<int>(d.kind));
  if (d.describe_options == nullptr || d.create == nullptr || d.destroy == nullptr)
    return std::string("the descriptor lacks a function");
  std::string error;
  if (!d.describe_options(&info.options, &error)) return "describing its options failed: " + error;
  if (!sdk::ValidateSchema(info.options, &error)) return error;
  info.name = d.name;
  info.version = d.version;
  info.summary = d.summary;
  info.kind = d.kind;
  return std::nullopt;
}

LoadedLibrary LoadedLibraries::Open(const fs::path& path) {
  LoadedLibrary loaded;
  loaded.info.file = path;
  try {
    // rtld_now: an unresolved symbol is refused here, with its name, instead of crashing a trial.
    loaded.library.load(path, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local);
  } catch (const std::system_error& e) {
    loaded.error = "cannot load: " + DlerrorText(e);
    return loaded;
  }
  if (!loaded.library.has(sdk::kPluginEntryPointName)) {
    loaded.error = fmt::format("not an eqbench plugin (it exports no {} entry point)", sdk::kPluginEntryPointName);
    return loaded;
  }
  const sdk::PluginDescriptor* descriptor =
      loaded.library.get_alias<sdk::PluginEntryPoint>(sdk::kPluginEntryPointName)();
  if (descriptor == nullptr) {
    loaded.error = "its entry point returned no descriptor";
    return loaded;
  }
  if (std::optional<std::string> problem = CheckDescriptor(*descriptor, path, loaded.info)) {
    loaded.error = std::move(*problem);
    return loaded;
  }
  loaded.descriptor = descriptor;
  return loaded;
}

// The usable library of plugin `name`, loading it on first use.
const LoadedLibrary& LoadUsable(const std::map<std::string, fs::path, std::less<>>& files,
                                const std::map<std::string, PluginProblem, std::less<>>& duplicates,
                                std::string_view name) {
  if (const auto duplicate = duplicates.find(name); duplicate != duplicates.end())
    throw PluginError(duplicate->second.file.string(), duplicate->second.reason);
  const auto file = files.find(name);
  if (file == files.end()) {
    std::string known;
    for (const auto& [known_name, path] : files) known += (known.empty() ? "" : ", ") + known_name;
    throw PluginError("", fmt::format("unknown plugin '{}' (plugins: {})", name, known.empty() ? "none" : known));
  }
  const LoadedLibrary& loaded = LoadedLibraries::Instance().Load(file->second);
  if (!loaded.error.empty()) throw PluginError(file->second.string(), loaded.error);
  return loaded;
}

}  // namespace

sdk::OptimizeResult HostedOptimizer::Optimize(sdk::Task& task) {
  sdk::OptimizeResult result = optimizer_->Optimize(task);
  if (result.status == sdk::Status::kFailed) return result;
  const auto fail = [&](std::string problem) {
    result.status = sdk::Status::kFailed;
    result.message = fmt::format("plugin '{}' returned {}", plugin_->name, problem);
    return result;
  };
  if (result.params.size() != task.objective.dim())
    return fail(fmt::format("{} parameters for a {}-parameter objective", result.params.size(), task.objective.dim()));
  for (std::size_t i = 0; i < result.params.size(); ++i) {
    const double p = result.params[i];
    if (!(p >= sdk::Objective::kLowerBound && p <= sdk::Objective::kUpperBound))
      return fail(fmt::format("parameter {} = {} outside [0, 1]", i, sdk::NumberText(p)));
  }
  return result;
}

PluginHost::PluginHost(const std::vector<fs::path>& folders) {
  for (const fs::path& folder : folders) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) throw PluginError(folder.string(), "no such plugin folder");
    const fs::path canonical = fs::canonical(folder);
    if (std::find(folders_.begin(), folders_.end(), canonical) != folders_.end()) continue;
    folders_.push_back(canonical);
    for (const fs::directory_entry& entry : fs::directory_iterator(canonical)) {
      if (entry.path().extension() != ".so" || !entry.is_regular_file()) continue;
      const auto [same, added] = files_.emplace(entry.path().stem().string(), entry.path());
      if (!added)
        duplicates_.emplace(same->first,
                            PluginProblem{entry.path(), fmt::format("plugin '{}' is also in {}: remove one "
                                                                    "of them",
                                                                    same->first, same->second.string())});
    }
  }
}

std::vector<fs::path> PluginHost::DefaultFolders() {
  std::vector<fs::path> folders;
  const fs::path beside_executable = boost::dll::program_location().parent_path().parent_path() / "plugins";
  std::error_code ec;
  if (fs::is_directory(beside_executable, ec)) folders.push_back(beside_executable);
  if (const char* path = std::getenv("EQBENCH_PLUGIN_PATH")) {
    std::string_view rest = path;
    while (!rest.empty()) {
      const std::size_t colon = rest.find(':');
      const std::string_view folder = rest.substr(0, colon);
      if (!folder.empty()) folders.emplace_back(folder);
      rest = colon == std::string_view::npos ? std::string_view() : rest.substr(colon + 1);
    }
  }
  return folders;
}

std::vector<std::string> PluginHost::names() const {
  std::vector<std::string> names;
  for (const auto& [name, path] : files_) names.push_back(name);
  return names;
}

const PluginInfo& PluginHost::Load(std::string_view name) const { return LoadUsable(files_, duplicates_, name).info; }

PluginScan PluginHost::LoadEach() const {
  PluginScan scan;
  for (const auto& [name, path] : files_) {
    if (const auto duplicate = duplicates_.find(name); duplicate != duplicates_.end()) {
      scan.problems.push_back(duplicate->second);
      continue;
    }
    const LoadedLibrary& loaded = LoadedLibraries::Instance().Load(path);
    if (loaded.error.empty()) {
      scan.plugins.push_back(&loaded.info);
    } else {
      scan.problems.push_back({path, loaded.error});
    }
  }
  return scan;
}

HostedOptimizer PluginHost::Create(std::string_view name, const sdk::OptionValues& options) const {
  const LoadedLibrary& loaded = LoadUsable(files_, duplicates_, name);
  const std::string where = fmt::format("plugin '{}'", name);
  std::string problem;
  const std::optional<sdk::Options> validated = sdk::ValidateOptions(loaded.info.options, options, &problem);
  if (!validated) throw PluginError(where, problem);
  sdk::PluginOptimizer* optimizer = loaded.descriptor->create(*validated, &problem);
  if (optimizer == nullptr) throw PluginError(where, problem);
  return HostedOptimizer(loaded.info, *loaded.descriptor, optimizer);
}

}  // namespace eqbench::plugin_host
