// One writer per run folder (docs/running.md, "One writer per run folder"): `eqbench run` and
// `eqbench merge` hold an exclusive flock(2) on DIR/eqbench.lock for their whole life. The kernel
// releases it when the process ends in any way (SIGKILL included), so a killed run never leaves a
// stale lock; readers (status, report) never take it.
#pragma once

#include <filesystem>

namespace eqbench::runner {

class FolderLock {
 public:
  // Takes the lock of `dir` (an existing folder) at once, or throws InputError naming the folder
  // and the pid of the process holding it. The lock file is opened close-on-exec: worker processes
  // do not inherit it, so nothing outlives the holder with the lock.
  static FolderLock Acquire(const std::filesystem::path& dir);

  FolderLock(FolderLock&& other) noexcept;
  FolderLock& operator=(FolderLock&&) = delete;
  ~FolderLock();

 private:
  explicit FolderLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

// The lock file of a run folder.
std::filesystem::path LockPath(const std::filesystem::path& dir);

}  // namespace eqbench::runner
