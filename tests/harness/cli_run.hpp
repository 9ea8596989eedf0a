// Test helper: runs a shell command line (the eqbench CLI) and captures its status and output.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

namespace eqbench::testing {

struct CliResult {
  int status = -1;  // the exit status; -1 when killed by a signal
  std::string out;
  std::string err;
};

inline std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `command` with stdout and stderr redirected to files in `scratch`.
inline CliResult RunCommand(const std::string& command, const std::filesystem::path& scratch) {
  const std::filesystem::path out = scratch / "stdout.txt";
  const std::filesystem::path err = scratch / "stderr.txt";
  const int raw = std::system((command + " >" + out.string() + " 2>" + err.string()).c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, Slurp(out), Slurp(err)};
}

// A refused invocation: exit status 2 and one line on stderr that starts with "eqbench: error:"
// and names `what`; `args` goes into the failure messages.
inline void ExpectOneLineUsageError(const CliResult& r, const std::string& args, const std::string& what) {
  EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
  EXPECT_EQ(r.err.rfind("eqbench: error:", 0), 0u) << args << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << args << "\nexpected '" << what << "' in: " << r.err;
}

// A suite of CLI tests sharing one scratch folder, made before its first test and removed after its
// last: `class FooTest : public CliSuite<FooTest>` with a public `static constexpr const char*
// kScratch` naming the folder. A suite that prepares more (a dataset) defines its own
// SetUpTestSuite and calls CliSuite::SetUpTestSuite first; one whose commands share a prefix
// ("bench ...") defines its own public Run, which ExpectUsageError then uses.
template <typename Suite>
class CliSuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                     (std::string(Suite::kScratch) + "-" + std::to_string(std::random_device{}())));
    std::filesystem::create_directories(*dir_);
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    dir_ = nullptr;
  }
  // eqbench with `args`, run in the scratch folder.
  static CliResult Run(const std::string& args) { return RunCommand(std::string(EQBENCH_CLI) + " " + args, *dir_); }
  // A bad invocation: exit 2, one line on stderr that starts with "eqbench: error:" and names `what`.
  static void ExpectUsageError(const std::string& args, const std::string& what) {
    ExpectOneLineUsageError(Suite::Run(args), args, what);
  }
  static std::filesystem::path Path(const std::string& name) { return *dir_ / name; }

  static inline std::filesystem::path* dir_ = nullptr;
};

}  // namespace eqbench::testing
