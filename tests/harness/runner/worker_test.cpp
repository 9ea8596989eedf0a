// How the parent takes a worker that has ended: the report file and the exit status together,
// never the exit status alone (a plugin can exit with any status, the worker's own included).
#include "eqbench/runner/worker.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "eqbench/datasets/atomic_file.hpp"
#include "tiny_dataset.hpp"

namespace eqbench::runner {
namespace {

namespace fs = std::filesystem;
using State = WorkerReport::State;

process::WorkerExit Exited(int status) { return {.exited = true, .status = status, .signal = 0, .timed_out = false}; }
process::WorkerExit Killed(int signal) { return {.exited = false, .status = 0, .signal = signal, .timed_out = false}; }

// A complete outcome of a trial scoring two windows.
TrialOutcome Answer() {
  TrialOutcome outcome;
  outcome.ok = true;
  outcome.evaluations = 40;
  for (int k = 0; k < 2; ++k)
    outcome.windows.push_back({.unit = 2,
                               .offset = 10000 * k,
                               .raw_area_mv_ps = 500.0,
                               .equalized_area_mv_ps = 600.0,
                               .improvement_percent = 20.0,
                               .raw_mask_pass = false,
                               .equalized_mask_pass = true,
                               .params = {0.5, 0.5, 0.5, 0.5},
                               .evaluations = 20,
                               .time_us = 12.0});
  return outcome;
}

WorkerReport Report(State state) {
  WorkerReport report;
  report.state = state;
  report.token = "t0k3n";
  if (state == State::kAnswered) report.outcome = Answer();
  if (state == State::kCouldNotRun) report.error = "dataset: manifest.toml does not exist";
  return report;
}

WorkerVerdict Judge(const process::WorkerExit& exit, const WorkerReport& report) {
  return JudgeWorker(exit, report, 2, false, "plugin: bye", 5.0);
}

TEST(JudgeWorker, AnAnswerWithExitStatus0IsTheResult) {
  const WorkerVerdict verdict = Judge(Exited(0), Report(State::kAnswered));
  EXPECT_FALSE(verdict.harness_failure);
  EXPECT_TRUE(verdict.outcome.ok);
  EXPECT_EQ(verdict.outcome.windows, Answer().windows);
}

TEST(JudgeWorker, AnyEndWhileThePluginRanIsAFailedTrialNamingIt) {
  for (int status : {0, 1, 3, 255}) {
    const WorkerVerdict verdict = Judge(Exited(status), Report(State::kPlugin));
    EXPECT_FALSE(verdict.harness_failure) << status;
    EXPECT_FALSE(verdict.outcome.ok);
    EXPECT_EQ(verdict.outcome.error,
              fmt::format("the plugin exited with status {} before answering: plugin: bye", status));
  }
  const WorkerVerdict killed = Judge(Killed(SIGSEGV), Report(State::kPlugin));
  EXPECT_FALSE(killed.harness_failure);
  EXPECT_EQ(killed.outcome.error,
            "the worker was killed by signal 11 (Segmentation fault) before answering: plugin: bye");
}

TEST(JudgeWorker, OnlyTheWorkerItselfFailingStopsTheRun) {
  const WorkerVerdict could_not = Judge(Exited(3), Report(State::kCouldNotRun));
  EXPECT_TRUE(could_not.harness_failure);
  EXPECT_EQ(could_not.reason, "dataset: manifest.toml does not exist");
  // Exit status 0 does not make a report of failure a result.
  EXPECT_TRUE(Judge(Exited(0), Report(State::kCouldNotRun)).harness_failure);
  // Ended before it reached the plugin: nothing of the plugin's ran.
  const WorkerVerdict early = Judge(Exited(3), Report(State::kMissing));
  EXPECT_TRUE(early.harness_failure);
  EXPECT_EQ(early.reason, "the worker ended (exit status 3) before loading the plugin: plugin: bye");
}

TEST(JudgeWorker, AnAnswerIsAResultOnlyWhenCompleteAndFollowedByExitStatus0) {
  const WorkerVerdict crashed_after = Judge(Killed(SIGABRT), Report(State::kAnswered));
  EXPECT_FALSE(crashed_after.outcome.ok);
  EXPECT_NE(crashed_after.outcome.error.find("killed by signal 6"), std::string::npos) << crashed_after.outcome.error;
  EXPECT_NE(crashed_after.outcome.error.find("after answering"), std::string::npos) << crashed_after.outcome.error;

  WorkerReport short_answer = Report(State::kAnswered);
  short_answer.outcome.windows.pop_back();
  const WorkerVerdict incomplete = Judge(Exited(0), short_answer);
  EXPECT_FALSE(incomplete.harness_failure);
  EXPECT_FALSE(incomplete.outcome.ok);
  EXPECT_NE(incomplete.outcome.error.find("1 window results of 2"), std::string::npos) << incomplete.outcome.error;
  EXPECT_TRUE(incomplete.outcome.windows.empty());

  WorkerReport invalid = Report(State::kAnswered);
  invalid.outcome.windows[1].params[2] = std::nan("");
  EXPECT_NE(Judge(Exited(0), invalid).outcome.error.find("params[2] is not finite"), std::string::npos);
  // The deployment rows, when the trial scores them, are part of a complete answer.
  EXPECT_NE(
      JudgeWorker(Exited(0), Report(State::kAnswered), 2, true, "", 5.0).outcome.error.find("0 deployment rows of 2"),
      std::string::npos);
}

TEST(JudgeWorker, ATimeoutIsAFailedTrialWhateverTheReport) {
  const process::WorkerExit timed_out{.exited = false, .status = 0, .signal = SIGKILL, .timed_out = true};
  for (State state : {State::kMissing, State::kPlugin, State::kAnswered}) {
    const WorkerVerdict verdict = Judge(timed_out, Report(state));
    EXPECT_FALSE(verdict.harness_failure);
    EXPECT_EQ(verdict.outcome.error, "worker timed out after 5 s: plugin: bye");
  }
}

TEST(JudgeWorker, AWorkerStoppedForItsMemoryIsAFailedTrialNamingTheLimit) {
  process::WorkerExit stopped = Killed(SIGKILL);
  stopped.memory_limit_bytes = std::uint64_t{512} << 20;
  stopped.resident_bytes = (std::uint64_t{5125} << 20) / 10;
  for (State state : {State::kMissing, State::kPlugin, State::kAnswered}) {
    const WorkerVerdict verdict = Judge(stopped, Report(state));
    EXPECT_FALSE(verdict.harness_failure);
    EXPECT_EQ(verdict.outcome.error,
              "worker stopped: it exceeded the memory limit of 512 MiB (resident 512.5 MiB); raise it with "
              "--memory-limit-mb or memory_limit_mb: plugin: bye");
  }
}

class WorkerReportTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::FreshTempDir("eqbench-worker-report"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(WorkerReportTest, ReadsWhatTheWorkerWroteForThisAttemptOnly) {
  const fs::path file = dir_ / "cell.result.json";
  EXPECT_EQ(ReadWorkerReport(file, "t0k3n").state, State::kMissing);
  for (State state : {State::kPlugin, State::kAnswered, State::kCouldNotRun}) {
    WriteFileAtomically(file, Report(state).ToJson().dump());
    const WorkerReport read = ReadWorkerReport(file, "t0k3n");
    EXPECT_EQ(read.state, state);
    EXPECT_EQ(read.outcome.windows, Report(state).outcome.windows);
    EXPECT_EQ(read.error, Report(state).error);
    // Another attempt's file is not this one's report.
    const WorkerReport other = ReadWorkerReport(file, "another");
    EXPECT_EQ(other.state, State::kUnreadable);
    EXPECT_EQ(other.error, "the report of another attempt");
  }
  std::ofstream(file) << "{\"token\": \"t0k3n\", \"state\": \"answ";
  EXPECT_EQ(ReadWorkerReport(file, "t0k3n").state, State::kUnreadable);
  const WorkerVerdict garbage = Judge(Exited(0), ReadWorkerReport(file, "t0k3n"));
  EXPECT_FALSE(garbage.harness_failure);
  EXPECT_NE(garbage.outcome.error.find("left an unreadable result"), std::string::npos) << garbage.outcome.error;
}

TEST_F(WorkerReportTest, AWorkerThatCannotReadItsRequestSaysSoAndExits3) {
  const fs::path request = dir_ / "cell.request.json";
  const fs::path result = dir_ / "cell.result.json";
  std::ofstream(request) << "not json";
  EXPECT_EQ(RunWorker(request, result), kWorkerCouldNotRun);
  const WorkerReport report = ReadWorkerReport(result, "");  // no request: no token
  EXPECT_EQ(report.state, State::kCouldNotRun);
  EXPECT_NE(report.error.find(request.string()), std::string::npos) << report.error;
}

}  // namespace
}  // namespace eqbench::runner
