#include "eqbench/runner/code_identity.hpp"

#include <sys/stat.h>

#include <cstdio>
#include <set>
#include <tuple>

#include <fmt/format.h>

#include "eqbench/datasets/dataset.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/latent/latent_model.hpp"

namespace eqbench::runner {

namespace fs = std::filesystem;

namespace {

// Hashes are shown by their first 12 hex digits (48 bits: enough to tell builds apart).
std::string Short(const std::string& sha256) { return sha256.empty() ? "not recorded" : sha256.substr(0, 12); }

// "e1f9c5f3a2b1", "e1f9c5f3a2b1-dirty", "unknown".
std::string ShortRevision(const std::string& revision) {
  constexpr std::string_view kDirty = "-dirty";
  const bool dirty = revision.ends_with(kDirty);
  const std::string sha = dirty ? revision.substr(0, revision.size() - kDirty.size()) : revision;
  return (sha.size() > 12 ? sha.substr(0, 12) : sha) + (dirty ? std::string(kDirty) : "");
}

std::string Change(std::string_view part, const std::string& stored, const std::string& current) {
  return fmt::format("another {} ({}, now {})", part, stored.empty() ? "not recorded" : "sha256 " + Short(stored),
                     Short(current));
}

}  // namespace

std::string SourceRevision() {
  const std::string command =
      fmt::format("git -C '{}' describe --always --dirty --abbrev=40 2>/dev/null", EQBENCH_GIT_DIR);
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return "unknown";
  char buffer[128] = {};
  const bool read = std::fgets(buffer, sizeof buffer, pipe) != nullptr;
  const int status = pclose(pipe);
  std::string revision = read && status == 0 ? std::string(buffer) : std::string();
  while (!revision.empty() && (revision.back() == '\n' || revision.back() == '\r')) revision.pop_back();
  return revision.empty() ? "unknown" : revision;
}

const std::string& FileHashes::Of(const fs::path& file) {
  Entry& entry = entries_[file];
  struct stat status {};
  if (::stat(file.c_str(), &status) != 0) {
    entry = Entry{};
    return entry.sha256;
  }
  const auto same = [&] {
    return std::tie(entry.device, entry.inode, entry.size, entry.modified.tv_sec, entry.modified.tv_nsec) ==
           std::tie(status.st_dev, status.st_ino, status.st_size, status.st_mtim.tv_sec, status.st_mtim.tv_nsec);
  };
  if (entry.sha256.empty() || !same()) {
    entry = Entry{status.st_dev, status.st_ino, status.st_size, status.st_mtim, {}};
    try {
      entry.sha256 = Sha256OfFile(file);
    } catch (const InputError&) {
      entry.sha256.clear();  // unreadable: the worker will say why when it loads it
    }
  }
  return entry.sha256;
}

CodeIdentities::CodeIdentities(fs::path worker, std::string revision)
    : worker_(std::move(worker)), latent_backend_(latent::BackendLibraryOf(worker_)), revision_(std::move(revision)) {}

store::CodeIdentity CodeIdentities::Of(const plugin_host::PluginInfo& plugin, bool latent_model,
                                       const std::map<std::string, fs::path>& option_files) {
  store::CodeIdentity code;
  code.plugin_version = plugin.version;
  code.plugin_sha256 = hashes_.Of(plugin.file);
  code.eqbench_sha256 = WorkerSha256();
  code.eqbench_revision = revision_;
  if (latent_model && latent_backend_) code.latent_backend_sha256 = hashes_.Of(*latent_backend_);
  for (const auto& [option, file] : option_files) code.option_files_sha256.emplace(option, hashes_.Of(file));
  return code;
}

std::vector<std::string> CodeChanges(const store::CodeIdentity& stored, const store::CodeIdentity& current) {
  std::vector<std::string> changes;
  if (stored.plugin_sha256 != current.plugin_sha256)
    changes.push_back(Change("plugin library", stored.plugin_sha256, current.plugin_sha256));
  if (stored.eqbench_sha256 != current.eqbench_sha256)
    changes.push_back(
        fmt::format("another eqbench build (worker {}{}, now {} at revision {})",
                    stored.eqbench_sha256.empty() ? "not recorded" : "sha256 " + Short(stored.eqbench_sha256),
                    stored.eqbench_revision.empty() ? "" : " at revision " + ShortRevision(stored.eqbench_revision),
                    Short(current.eqbench_sha256), ShortRevision(current.eqbench_revision)));
  if (stored.latent_backend_sha256 != current.latent_backend_sha256)
    changes.push_back(Change("latent backend", stored.latent_backend_sha256, current.latent_backend_sha256));
  std::set<std::string> options;
  for (const auto* files : {&stored.option_files_sha256, &current.option_files_sha256})
    for (const auto& [option, sha256] : *files) options.insert(option);
  const auto sha256_of = [](const std::map<std::string, std::string>& files, const std::string& option) {
    const auto it = files.find(option);
    return it == files.end() ? std::string() : it->second;
  };
  for (const std::string& option : options) {
    const std::string before = sha256_of(stored.option_files_sha256, option);
    const std::string now = sha256_of(current.option_files_sha256, option);
    if (before != now) changes.push_back(Change(fmt::format("file of option '{}'", option), before, now));
  }
  return changes;
}

std::string DescribeCode(const store::TrialRecord& trial) {
  const store::CodeIdentity& code = trial.code;
  if (code.eqbench_sha256.empty() && code.plugin_sha256.empty()) return "not recorded (stored before schema version 3)";
  std::string text =
      fmt::format("eqbench {} (revision {}), {} {} {}", Short(code.eqbench_sha256),
                  ShortRevision(code.eqbench_revision), trial.plugin, code.plugin_version, Short(code.plugin_sha256));
  if (!code.latent_backend_sha256.empty()) text += ", latent backend " + Short(code.latent_backend_sha256);
  for (const auto& [option, sha256] : code.option_files_sha256) text += fmt::format(", {} {}", option, Short(sha256));
  return text;
}

}  // namespace eqbench::runner
