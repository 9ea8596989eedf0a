// A child process under the parent's limits: its exit status or signal, the timeout that kills its
// whole process group, and the last line of its log.
#include "eqbench/process/worker_process.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <system_error>
#include <thread>

#include <unistd.h>

namespace eqbench::process {
namespace {

namespace fs = std::filesystem;

class WorkerProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("eqbench_process_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Log() const { return dir_ / "child.log"; }

  // Runs `script` with /bin/sh to its end (or its kill) and returns how it ended.
  WorkerExit RunShell(const std::string& script, double timeout_s) {
    WorkerProcess child =
        WorkerProcess::Start("/bin/sh", {"-c", script}, Log(), std::chrono::duration<double>(timeout_s));
    std::optional<WorkerExit> exit;
    while (!(exit = child.Poll())) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    return *exit;
  }

  fs::path dir_;
};

TEST_F(WorkerProcessTest, ExitStatusAndLastLogLine) {
  const WorkerExit exit = RunShell("echo first; echo 'said last' >&2; echo; exit 3", 30.0);
  EXPECT_TRUE(exit.exited);
  EXPECT_EQ(exit.status, 3);
  EXPECT_FALSE(exit.timed_out);
  EXPECT_EQ(exit.Describe(30.0), "exit status 3");
  EXPECT_EQ(LastLogLine(Log()), "said last");  // stderr goes to the log too; blank lines are skipped
}

TEST_F(WorkerProcessTest, TimeoutKillsTheProcessGroup) {
  const fs::path grandchild_pid = dir_ / "grandchild.pid";
  const auto start = std::chrono::steady_clock::now();
  const WorkerExit exit = RunShell("sleep 30 & echo $! > " + grandchild_pid.string() + "; wait", 0.3);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  EXPECT_TRUE(exit.timed_out);
  EXPECT_EQ(exit.signal, SIGKILL);
  EXPECT_EQ(exit.Describe(0.3), "timed out after 0.3 s");
  pid_t sleeper = 0;
  std::ifstream(grandchild_pid) >> sleeper;
  ASSERT_GT(sleeper, 0);
  // The group's kill reached the process the child started (a zombie until init reaps it).
  bool gone = false;
  for (int i = 0; i < 500 && !gone; ++i) {
    std::ifstream stat("/proc/" + std::to_string(sleeper) + "/stat");
    std::string pid, name, state;
    gone = !(stat >> pid >> name >> state) || state == "Z";
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(gone);
}

TEST_F(WorkerProcessTest, MissingProgramThrows) {
  EXPECT_THROW(WorkerProcess::Start(dir_ / "no-such-program", {}, Log(), std::chrono::seconds(1)), std::system_error);
}

TEST_F(WorkerProcessTest, LastLogLineIsCutAndPrintable) {
  std::ofstream(Log()) << "one\n" << std::string(400, 'x') << "\ttab\n";
  const std::string last = LastLogLine(Log(), 10);
  EXPECT_EQ(last, std::string(10, 'x') + "...");
  EXPECT_EQ(LastLogLine(dir_ / "absent.log"), "");
  std::ofstream(Log()) << "a\tb\n";
  EXPECT_EQ(LastLogLine(Log()), "a b");
}

}  // namespace
}  // namespace eqbench::process
