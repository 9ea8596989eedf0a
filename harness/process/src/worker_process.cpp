#include "eqbench/process/worker_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>

#include <fmt/format.h>

extern char** environ;

namespace eqbench::process {

namespace {

WorkerExit ExitOf(int wait_status, bool timed_out) {
  return WorkerExit{.exited = WIFEXITED(wait_status),
                    .status = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 0,
                    .signal = WIFSIGNALED(wait_status) ? WTERMSIG(wait_status) : 0,
                    .timed_out = timed_out,
                    .memory_limit_bytes = 0,
                    .resident_bytes = 0};
}

// How often a worker's memory is measured (one read of /proc/PID/statm per process: an allocation
// of a few GB/s overshoots the limit by tens of MB at most before the kill), and how often the
// processes it started are looked for (a read per thread of each process).
constexpr auto kMemoryCheckInterval = std::chrono::milliseconds(5);
constexpr auto kDescendantsScanInterval = std::chrono::milliseconds(100);

constexpr double kMiB = 1024.0 * 1024.0;

// The processes `pid`'s threads started.
std::vector<pid_t> ChildrenOf(pid_t pid) {
  std::vector<pid_t> children;
  std::error_code error;
  for (const auto& task : std::filesystem::directory_iterator(fmt::format("/proc/{}/task", pid), error)) {
    std::ifstream in(task.path() / "children");
    for (pid_t child; in >> child;) children.push_back(child);
  }
  return children;
}

// The resident set of one process: the second field of /proc/PID/statm, in pages.
std::uint64_t ResidentBytesOfProcess(pid_t pid) {
  std::ifstream statm(fmt::format("/proc/{}/statm", pid));
  std::uint64_t size = 0;
  std::uint64_t resident = 0;
  if (!(statm >> size >> resident)) return 0;
  return resident * static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
}

// Every process `pid` started, recursively.
std::vector<pid_t> DescendantsOf(pid_t pid) {
  std::vector<pid_t> descendants = ChildrenOf(pid);
  for (std::size_t i = 0; i < descendants.size(); ++i) {
    const std::vector<pid_t> children = ChildrenOf(descendants[i]);
    descendants.insert(descendants.end(), children.begin(), children.end());
  }
  return descendants;
}

}  // namespace

std::string WorkerExit::Describe(double timeout_s) const {
  if (memory_limit_bytes > 0)
    return fmt::format("exceeded the memory limit of {:.0f} MiB (resident {:.1f} MiB)", memory_limit_bytes / kMiB,
                       resident_bytes / kMiB);
  if (timed_out) return fmt::format("timed out after {} s", timeout_s);
  if (signal != 0) return fmt::format("signal {} ({})", signal, strsignal(signal));
  return fmt::format("exit status {}", status);
}

WorkerProcess WorkerProcess::Start(const std::filesystem::path& executable, const std::vector<std::string>& arguments,
                                   const std::filesystem::path& log_file, std::chrono::duration<double> timeout,
                                   std::uint64_t memory_limit_bytes) {
  std::vector<std::string> argv_storage = {executable.string()};
  argv_storage.insert(argv_storage.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (std::string& argument : argv_storage) argv.push_back(argument.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log_file.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  // Its own process group (so a kill reaches its children), and default signal handling: the
  // parent's SIGINT handler and blocked signals are not the worker's.
  sigset_t all_signals;
  sigset_t no_signals;
  sigfillset(&all_signals);
  sigemptyset(&no_signals);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  posix_spawnattr_setpgroup(&attributes, 0);
  posix_spawnattr_setsigdefault(&attributes, &all_signals);
  posix_spawnattr_setsigmask(&attributes, &no_signals);

  pid_t pid = -1;
  const int error = posix_spawn(&pid, argv[0], &files, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  posix_spawnattr_destroy(&attributes);
  if (error != 0) throw std::system_error(error, std::generic_category(), "starting " + executable.string());
  return WorkerProcess(
      pid, std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(timeout),
      memory_limit_bytes);
}

WorkerProcess::WorkerProcess(WorkerProcess&& other) noexcept
    : pid_(other.pid_),
      deadline_(other.deadline_),
      memory_limit_bytes_(other.memory_limit_bytes_),
      next_memory_check_(other.next_memory_check_),
      next_descendants_scan_(other.next_descendants_scan_),
      descendants_(std::move(other.descendants_)) {
  other.pid_ = -1;
}

WorkerProcess::~WorkerProcess() {
  if (pid_ > 0) Kill();
}

std::optional<WorkerExit> WorkerProcess::Poll() {
  int raw = 0;
  const pid_t reaped = waitpid(pid_, &raw, WNOHANG);
  if (reaped == pid_) {
    pid_ = -1;
    return ExitOf(raw, false);
  }
  const auto now = std::chrono::steady_clock::now();
  if (memory_limit_bytes_ > 0 && now >= next_memory_check_) {
    next_memory_check_ = now + kMemoryCheckInterval;
    if (now >= next_descendants_scan_) {
      next_descendants_scan_ = now + kDescendantsScanInterval;
      descendants_ = DescendantsOf(pid_);
    }
    std::uint64_t resident = ResidentBytesOfProcess(pid_);
    for (pid_t descendant : descendants_) resident += ResidentBytesOfProcess(descendant);
    if (resident > memory_limit_bytes_) {
      kill(-pid_, SIGKILL);
      WorkerExit exit = Reap(false);
      exit.memory_limit_bytes = memory_limit_bytes_;
      exit.resident_bytes = resident;
      return exit;
    }
  }
  if (now < deadline_) return std::nullopt;
  kill(-pid_, SIGKILL);
  return Reap(true);
}

WorkerExit WorkerProcess::Kill() {
  kill(-pid_, SIGKILL);
  return Reap(false);
}

WorkerExit WorkerProcess::Reap(bool timed_out) {
  int raw = 0;
  while (waitpid(pid_, &raw, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  return ExitOf(raw, timed_out);
}

std::string LastLogLine(const std::filesystem::path& log_file, std::size_t max_chars) {
  std::ifstream in(log_file);
  std::string line;
  std::string last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  if (last.size() > max_chars) last = last.substr(0, max_chars) + "...";
  for (char& c : last)
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  return last;
}

}  // namespace eqbench::process
