// Test-only plugins of the runner, one source built once per behaviour (RUNNER_TEST_BEHAVIOUR):
// "search" is a working random search; "segfault", "hang", "throw" and "nan" do what they say
// after searching, "exit0", "exit3" and "exit255" call std::exit with that status and "sigkill"
// kills its own process: the faults a run must turn into failed trials. "hog" touches
// `memory_mb` MiB before it answers; "hog_child" starts a child process that does, and waits (the
// memory-limit tests). "centre" searches but answers the box's centre (another build of "search",
// for the code-identity tests). "file" searches but answers every parameter with the number in
// its file option `answer_file` (the option-file identity tests).
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string_view>
#include <thread>
#include <vector>

#include <unistd.h>

#include "eqbench/sdk/plugin.hpp"

namespace runner_test {

using namespace eqbench::sdk;

constexpr std::string_view kBehaviour = RUNNER_TEST_BEHAVIOUR;

OptionsSchema Schema() {
  OptionsSchema schema = {
      IntOption("batch", 10, 1, 1000, "points per objective call"),
      IntOption("delay_ms", 0, 0, 60000, "wait this long before each answer, in ms (slow cells for interrupt tests)"),
      IntOption("memory_mb", 0, 0, 1 << 20, "hog, hog_child: MiB of memory to fill")};
  if constexpr (kBehaviour == "file")
    schema.push_back(FileOption("answer_file", "a number in [0, 1]: every parameter of the answer"));
  return schema;
}

// The number in the answer file of behaviour "file" (read when the optimizer is made).
double AnswerOf(const Options& options) {
  if constexpr (kBehaviour != "file") return 0.0;
  std::ifstream in(options.GetFile("answer_file"));
  double value = -1.0;
  if (!(in >> value)) throw std::invalid_argument("cannot read a number from " + options.GetFile("answer_file"));
  return value;
}

class RandomSearch final : public Optimizer {
 public:
  explicit RandomSearch(const Options& options)
      : batch_(static_cast<std::size_t>(options.GetInt("batch"))),
        delay_ms_(options.GetInt("delay_ms")),
        memory_bytes_(static_cast<std::size_t>(options.GetInt("memory_mb")) << 20),
        file_answer_(AnswerOf(options)) {}

  OptimizeResult Optimize(Task& task) override {
    Objective& objective = task.objective;
    BestPoint best(objective.dim());
    std::vector<double> points(batch_ * objective.dim());
    std::vector<double> values(batch_);
    while (!objective.budget_spent()) {
      for (double& x : points) x = task.rng.Uniform();
      best.Update(points, values, objective.Evaluate(points, values));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms_));
    std::vector<double> answer = best.point();
    if constexpr (kBehaviour == "segfault") {
      std::raise(SIGSEGV);
    } else if constexpr (kBehaviour == "hang") {
      for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
    } else if constexpr (kBehaviour == "throw") {
      throw std::runtime_error("deliberate failure of the test plugin");
    } else if constexpr (kBehaviour == "nan") {
      answer[1] = std::numeric_limits<double>::quiet_NaN();
    } else if constexpr (kBehaviour == "exit0") {
      std::exit(0);
    } else if constexpr (kBehaviour == "exit3") {
      std::exit(3);  // the worker's own "could not run" status: still the plugin's failure
    } else if constexpr (kBehaviour == "exit255") {
      std::exit(255);
    } else if constexpr (kBehaviour == "sigkill") {
      std::raise(SIGKILL);
    } else if constexpr (kBehaviour == "hog") {
      std::vector<char> block(memory_bytes_);
      std::memset(block.data(), 1, block.size());         // resident, not just reserved
      asm volatile("" : : "r"(block.data()) : "memory");  // the stores happen
    } else if constexpr (kBehaviour == "hog_child") {
      if (fork() == 0) {
        std::vector<char> block(memory_bytes_);
        std::memset(block.data(), 1, block.size());
        asm volatile("" : : "r"(block.data()) : "memory");
        for (;;) pause();
      }
      for (;;) pause();  // until the run stops the worker's process group
    } else if constexpr (kBehaviour == "centre") {
      answer.assign(answer.size(), 0.5);
    } else if constexpr (kBehaviour == "file") {
      answer.assign(answer.size(), file_answer_);
    }
    return {answer, Status::kBudgetSpent, 0, "best of random points"};
  }

 private:
  std::size_t batch_;
  std::int64_t delay_ms_;
  std::size_t memory_bytes_;
  double file_answer_;
};

}  // namespace runner_test

EQBENCH_PLUGIN(runner_test::RandomSearch, RUNNER_TEST_PLUGIN_NAME, "1.0.0", "Runner test plugin", runner_test::Schema)
