// What computes a cell's result (docs/store.md, "Code identity"): the plugin's library, eqbench's
// worker executable, for a cell with a latent model the LibTorch backend library the worker loads,
// and the files the row's file options name (a Python optimizer's script). Recorded with every
// trial; a resume compares the stored identity with the current one and never reuses a cell whose
// code changed without saying so.
#pragma once

#include <sys/types.h>

#include <ctime>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "eqbench/plugin_host/plugin_host.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::runner {

// The git revision of the source tree eqbench was built from ("<sha>", "<sha>-dirty" with local
// changes), or "unknown" outside a git checkout. Read when called, so it may be newer than the build.
std::string SourceRevision();

// SHA-256s of files, hashed again only when a file's inode, size or modification time changed: a
// library rebuilt while a run goes on is seen by the cells started after the rebuild.
class FileHashes {
 public:
  // Hex SHA-256 of `file`; empty when it cannot be read.
  const std::string& Of(const std::filesystem::path& file);

 private:
  struct Entry {
    dev_t device = 0;
    ino_t inode = 0;
    off_t size = -1;
    timespec modified{};
    std::string sha256;
  };
  std::map<std::filesystem::path, Entry> entries_;
};

class CodeIdentities {
 public:
  // `worker` runs the trials; its latent models load BackendLibraryOf(worker). `revision` is
  // recorded beside the worker's SHA-256.
  CodeIdentities(std::filesystem::path worker, std::string revision);

  // The identity of a cell of `plugin`, with or without a latent model, whose file options name
  // `option_files` (experiments::MethodRow::option_files).
  store::CodeIdentity Of(const plugin_host::PluginInfo& plugin, bool latent_model,
                         const std::map<std::string, std::filesystem::path>& option_files = {});
  // The worker's SHA-256: eqbench's build.
  const std::string& WorkerSha256() { return hashes_.Of(worker_); }

 private:
  std::filesystem::path worker_;
  std::optional<std::filesystem::path> latent_backend_;
  std::string revision_;
  FileHashes hashes_;
};

// How the code of a stored trial differs from the current one, one phrase per part that changed
// ("another plugin library (sha256 1a2b3c4d5e6f, now 9f8e7d6c5b4a)", "another eqbench build (...)",
// "another latent backend (...)", "another file of option 'script' (...)"); empty when nothing did.
// The revision alone is not compared (a new commit that leaves the worker's bytes as they were
// changes no result). A trial stored without an identity (a store written before schema version
// 3) differs in every part the cell has.
std::vector<std::string> CodeChanges(const store::CodeIdentity& stored, const store::CodeIdentity& current);

// One line naming the code of a trial, for `eqbench status`: "eqbench 1a2b3c4d5e6f (revision
// e1f9c5f3a2b1), pso 1.0.0 9f8e7d6c5b4a", with ", latent backend 0a1b2c3d4e5f" for a latent cell and
// ", script 5e6f7a8b9c0d" per option file.
std::string DescribeCode(const store::TrialRecord& trial);

}  // namespace eqbench::runner
