// A worker process seen from the parent: started with posix_spawn (exec, never a bare fork: the
// thread pools of a plugin's libraries do not survive fork) in its own process group, so that a
// timeout or an interrupt kills the worker and every process it started. The runner's trial
// workers and the report's gnuplot run this way; the library knows neither.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace eqbench::process {

// How a worker ended.
struct WorkerExit {
  bool exited = false;  // returned from main (or called exit) with `status`
  int status = 0;
  int signal = 0;  // killed by this signal (a crash, or our kill)
  bool timed_out = false;
  std::uint64_t memory_limit_bytes = 0;  // > 0: stopped because its resident memory exceeded this limit,
  std::uint64_t resident_bytes = 0;      // having reached this

  // "exit status 1", "signal 11 (Segmentation fault)", "timed out after 5 s", "exceeded the memory
  // limit of 512 MiB (resident 512.4 MiB)".
  std::string Describe(double timeout_s) const;
};

class WorkerProcess {
 public:
  // Starts `executable` with `arguments` (argv[1..]), stdout and stderr appended to `log_file`,
  // in a new process group; it must end within `timeout` and keep the resident memory of it and
  // its children at most `memory_limit_bytes` (0: no limit). Throws std::system_error when the
  // process cannot be started.
  static WorkerProcess Start(const std::filesystem::path& executable, const std::vector<std::string>& arguments,
                             const std::filesystem::path& log_file, std::chrono::duration<double> timeout,
                             std::uint64_t memory_limit_bytes = 0);

  WorkerProcess(WorkerProcess&& other) noexcept;
  WorkerProcess& operator=(WorkerProcess&&) = delete;
  // Kills and reaps a worker still running: no orphan outlives its supervisor object.
  ~WorkerProcess();

  pid_t pid() const { return pid_; }

  // Reaps the worker if it has ended; kills its group first when its time is up or its memory
  // above the limit (measured at most every few milliseconds). Never blocks longer than the kill
  // takes.
  std::optional<WorkerExit> Poll();
  // Kills the worker's process group and reaps the worker.
  WorkerExit Kill();

 private:
  WorkerProcess(pid_t pid, std::chrono::steady_clock::time_point deadline, std::uint64_t memory_limit_bytes)
      : pid_(pid), deadline_(deadline), memory_limit_bytes_(memory_limit_bytes) {}
  WorkerExit Reap(bool timed_out);

  pid_t pid_ = -1;  // -1 once reaped
  std::chrono::steady_clock::time_point deadline_;
  std::uint64_t memory_limit_bytes_ = 0;
  std::chrono::steady_clock::time_point next_memory_check_{};
  std::chrono::steady_clock::time_point next_descendants_scan_{};
  std::vector<pid_t> descendants_;  // the processes it started, as last looked for
};

// The last non-empty line of a worker's log (what a crashing plugin or the worker last said), at
// most `max_chars` long; empty when there is none.
std::string LastLogLine(const std::filesystem::path& log_file, std::size_t max_chars = 300);

}  // namespace eqbench::process
