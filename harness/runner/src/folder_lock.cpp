#include "eqbench/runner/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include <fmt/format.h>

#include "eqbench/datasets/input_error.hpp"

namespace eqbench::runner {

namespace fs = std::filesystem;

namespace {

// The holder's pid as it wrote it, or "unknown" (it may not have written it yet).
std::string HolderPid(int fd) {
  char buffer[32] = {};
  const ssize_t read = ::pread(fd, buffer, sizeof buffer - 1, 0);
  std::string pid = read > 0 ? std::string(buffer, static_cast<std::size_t>(read)) : "";
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  return pid.empty() ? "unknown" : pid;
}

}  // namespace

fs::path LockPath(const fs::path& dir) { return dir / "eqbench.lock"; }

FolderLock FolderLock::Acquire(const fs::path& dir) {
  const fs::path file = LockPath(dir);
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    throw InputError(dir.string(),
                     fmt::format("cannot create the lock file {}: {}", file.string(), std::strerror(errno)));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    const std::string pid = error == EWOULDBLOCK ? HolderPid(fd) : "";
    ::close(fd);
    if (error != EWOULDBLOCK)
      throw InputError(dir.string(), fmt::format("cannot lock {}: {}", file.string(), std::strerror(error)));
    throw InputError(dir.string(), fmt::format("is in use by another eqbench run or merge (pid {}); wait for it to "
                                               "end, or choose another --out",
                                               pid));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    const int error = errno;
    ::close(fd);
    throw InputError(dir.string(),
                     fmt::format("cannot write the lock file {}: {}", file.string(), std::strerror(error)));
  }
  return FolderLock(fd);
}

FolderLock::FolderLock(FolderLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor of the open file releases the lock
}

}  // namespace eqbench::runner
