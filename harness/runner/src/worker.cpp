#include "eqbench/runner/worker.hpp"

#include <sys/prctl.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <random>
#include <utility>

#include <fmt/format.h>

#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/dataset.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/waveform_io.hpp"
#include "eqbench/plugin_host/plugin_host.hpp"
#include "eqbench/runner/plugins.hpp"
#include "eqbench/sdk/text.hpp"

namespace eqbench::runner {

nlohmann::json WorkerRequest::ToJson() const {
  std::vector<std::string> folders;
  for (const auto& folder : plugin_folders) folders.push_back(folder.string());
  return {{"plugin", plugin},        {"options", options}, {"plugin_folders", folders}, {"dataset", dataset.string()},
          {"trial", trial.ToJson()}, {"token", token}};
}

WorkerRequest WorkerRequest::FromJson(const nlohmann::json& j) {
  try {
    WorkerRequest request;
    request.plugin = j.at("plugin").get<std::string>();
    request.options = j.at("options");
    for (const auto& folder : j.at("plugin_folders")) request.plugin_folders.emplace_back(folder.get<std::string>());
    request.dataset = j.at("dataset").get<std::string>();
    request.trial = TrialSpec::FromJson(j.at("trial"));
    request.token = j.at("token").get<std::string>();
    return request;
  } catch (const nlohmann::json::exception& e) {
    throw InputError("worker request", e.what());
  }
}

std::string NewAttemptToken() {
  std::random_device entropy;
  std::string token;
  for (int i = 0; i < 4; ++i) token += fmt::format("{:08x}", entropy());
  return token;
}

namespace {

constexpr std::pair<WorkerReport::State, std::string_view> kStateNames[] = {
    {WorkerReport::State::kPlugin, "plugin"},
    {WorkerReport::State::kAnswered, "answered"},
    {WorkerReport::State::kCouldNotRun, "could not run"},
};

// How a worker that did not answer ended: "the plugin exited with status 3", "the worker was
// killed by signal 11 (Segmentation fault)".
std::string Ended(const process::WorkerExit& exit) {
  if (exit.exited) return fmt::format("the plugin exited with status {}", exit.status);
  return fmt::format("the worker was killed by signal {} ({})", exit.signal, strsignal(exit.signal));
}

}  // namespace

nlohmann::json WorkerReport::ToJson() const {
  const auto name = std::find_if(std::begin(kStateNames), std::end(kStateNames),
                                 [&](const auto& entry) { return entry.first == state; });
  nlohmann::json json = {{"token", token}, {"state", name == std::end(kStateNames) ? "" : name->second}};
  if (state == State::kAnswered) json["outcome"] = outcome.ToJson();
  if (state == State::kCouldNotRun) json["error"] = error;
  return json;
}

WorkerReport ReadWorkerReport(const std::filesystem::path& result_file, std::string_view token) {
  WorkerReport report;
  std::error_code ignored;
  if (!std::filesystem::exists(result_file, ignored)) return report;
  report.state = WorkerReport::State::kUnreadable;
  try {
    const nlohmann::json json = nlohmann::json::parse(ReadFileBytes(result_file));
    report.token = json.at("token").get<std::string>();
    if (report.token != token) {
      report.error = "the report of another attempt";
      return report;
    }
    const std::string state = json.at("state").get<std::string>();
    const auto name = std::find_if(std::begin(kStateNames), std::end(kStateNames),
                                   [&](const auto& entry) { return entry.second == state; });
    if (name == std::end(kStateNames)) {
      report.error = fmt::format("unknown state '{}'", sdk::OneLine(state));
      return report;
    }
    if (name->first == WorkerReport::State::kAnswered) report.outcome = TrialOutcome::FromJson(json.at("outcome"));
    if (name->first == WorkerReport::State::kCouldNotRun) report.error = json.at("error").get<std::string>();
    report.state = name->first;
  } catch (const std::exception& e) {  // JSON that does not parse or lacks a field, a file that cannot be read
    report.error = sdk::OneLine(e.what());
  }
  return report;
}

std::string OutcomeProblem(const TrialOutcome& outcome, std::size_t expected_windows, bool deployment) {
  std::string problem;
  if (!outcome.ok) {
    if (outcome.error.empty()) return "a failed trial without a reason";
    if (!outcome.windows.empty()) return "a failed trial with window results";
    return {};
  }
  if (outcome.windows.size() != expected_windows)
    return fmt::format("{} window results of {}", outcome.windows.size(), expected_windows);
  if (outcome.deployment.size() != (deployment ? expected_windows : 0))
    return fmt::format("{} deployment rows of {}", outcome.deployment.size(), deployment ? expected_windows : 0);
  for (const store::WindowRecord& w : outcome.windows)
    if (!w.IsValid(&problem)) return fmt::format("window (unit {}, offset {}): {}", w.unit, w.offset, problem);
  for (const store::DeploymentRecord& d : outcome.deployment)
    if (!d.IsValid(&problem)) return fmt::format("deployment (unit {}, offset {}): {}", d.unit, d.offset, problem);
  for (const store::CurvePoint& point : outcome.curve)
    if (!point.IsValid(&problem)) return fmt::format("training curve step {}: {}", point.step, problem);
  if (outcome.evaluations < 0 || outcome.training_windows < 0) return "a negative count";
  return {};
}

WorkerVerdict JudgeWorker(const process::WorkerExit& exit, const WorkerReport& report, std::size_t expected_windows,
                          bool deployment, std::string_view last_log_line, double timeout_s) {
  const auto failed = [&](const std::string& reason) {
    WorkerVerdict verdict;
    verdict.outcome.error = sdk::OneLine(last_log_line.empty() ? reason : fmt::format("{}: {}", reason, last_log_line));
    return verdict;
  };
  const auto harness_failure = [&](const std::string& reason) {
    return WorkerVerdict{.harness_failure = true, .outcome = {}, .reason = sdk::OneLine(reason)};
  };
  if (exit.timed_out) return failed("worker " + exit.Describe(timeout_s));
  if (exit.memory_limit_bytes > 0)
    return failed(fmt::format("worker stopped: it {}; raise it with --memory-limit-mb or memory_limit_mb",
                              exit.Describe(timeout_s)));
  switch (report.state) {
    case WorkerReport::State::kMissing:
      return harness_failure(fmt::format("the worker ended ({}) before loading the plugin{}", exit.Describe(timeout_s),
                                         last_log_line.empty() ? "" : fmt::format(": {}", last_log_line)));
    case WorkerReport::State::kCouldNotRun: return harness_failure(report.error);
    case WorkerReport::State::kUnreadable:
      return failed(fmt::format("{} and left an unreadable result ({})", Ended(exit), report.error));
    case WorkerReport::State::kPlugin: return failed(Ended(exit) + " before answering");
    case WorkerReport::State::kAnswered: break;
  }
  if (!exit.exited || exit.status != 0) return failed(Ended(exit) + " after answering");
  if (const std::string problem = OutcomeProblem(report.outcome, expected_windows, deployment); !problem.empty())
    return failed("the worker's answer is not a complete result: " + problem);
  return WorkerVerdict{.harness_failure = false, .outcome = report.outcome, .reason = {}};
}

void DieWithParent(pid_t parent) {
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != parent) std::_Exit(kWorkerCouldNotRun);  // the parent died before prctl
}

int RunWorker(const std::filesystem::path& request_file, const std::filesystem::path& result_file) {
  WorkerReport report;
  const auto write = [&](WorkerReport::State state) {
    report.state = state;
    WriteFileAtomically(result_file, report.ToJson().dump());
  };
  const auto could_not_run = [&](const std::exception& e) {
    report.error = sdk::OneLine(e.what());
    fmt::print(stderr, "eqbench worker: error: {}\n", report.error);
    write(WorkerReport::State::kCouldNotRun);
    return kWorkerCouldNotRun;
  };
  std::optional<WorkerRequest> request;
  std::optional<Dataset> dataset;
  try {
    nlohmann::json request_json;
    try {
      request_json = nlohmann::json::parse(ReadFileBytes(request_file));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(request_file.string(), e.what());
    }
    request = WorkerRequest::FromJson(request_json);
    report.token = request->token;
    dataset = Dataset::Load(request->dataset);
  } catch (const std::exception& e) {
    return could_not_run(e);
  }

  write(WorkerReport::State::kPlugin);  // from here on the plugin's code runs in this process
  try {
    const plugin_host::PluginHost host(request->plugin_folders);
    try {
      plugin_host::HostedOptimizer hosted = host.Create(request->plugin, OptionValuesFromJson(request->options));
      HostedOptimizerAdapter optimizer(hosted);
      report.outcome = RunTrial(request->trial, *dataset, optimizer);
    } catch (const plugin_host::PluginError& e) {
      report.outcome.error = sdk::OneLine(fmt::format("could not create the optimizer: {}", e.what()));
    }
  } catch (const std::exception& e) {  // not the plugin's: RunTrial catches what the optimizer throws
    return could_not_run(e);
  }
  write(WorkerReport::State::kAnswered);
  return 0;
}

}  // namespace eqbench::runner
