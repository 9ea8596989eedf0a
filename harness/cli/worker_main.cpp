// build/bin/eqbench-worker: runs one trial for `eqbench run` (docs/running.md, "Isolation").
//
//   eqbench-worker --parent PID --request FILE --result FILE
//
// A program of its own rather than a command of eqbench: it links only what a trial runs (the
// plugin host, the evaluators, scoring), so its SHA-256 is the eqbench build identity stored with
// every trial (docs/store.md, "Code identity"), and a change to the CLI, the report or the
// statistics leaves the stored results current.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "eqbench/runner/worker.hpp"

namespace {

[[noreturn]] void Usage(std::string_view problem) {
  fmt::print(stderr,
             "eqbench-worker: error: {} (usage: eqbench-worker --parent PID --request FILE --result FILE; "
             "started by eqbench run)\n",
             problem);
  std::exit(eqbench::runner::kWorkerCouldNotRun);
}

}  // namespace

int main(int argc, char** argv) {
  std::string parent;
  std::string request;
  std::string result;
  for (int i = 1; i < argc; ++i) {
    const std::string_view flag = argv[i];
    std::string* value = flag == "--parent"    ? &parent
                         : flag == "--request" ? &request
                         : flag == "--result"  ? &result
                                               : nullptr;
    if (value == nullptr) Usage(fmt::format("unknown argument '{}'", flag));
    if (i + 1 == argc) Usage(fmt::format("{} needs a value", flag));
    *value = argv[++i];
  }
  if (parent.empty() || request.empty() || result.empty()) Usage("--parent, --request and --result are required");
  char* end = nullptr;
  const long parent_pid = std::strtol(parent.c_str(), &end, 10);
  if (*end != '\0' || parent_pid <= 0) Usage(fmt::format("--parent: '{}' is not a process id", parent));

  eqbench::runner::DieWithParent(static_cast<pid_t>(parent_pid));
  int status = eqbench::runner::kWorkerCouldNotRun;
  try {
    status = eqbench::runner::RunWorker(request, result);
  } catch (const std::exception& e) {  // the result file cannot be written
    fmt::print(stderr, "eqbench worker: error: {}\n", e.what());
  }
  // The report is written: end now, without running the plugin's static destructors or atexit
  // handlers (a crash or an exit there would only blur the exit status the parent checks).
  std::fflush(nullptr);
  std::_Exit(status);
}
