// eqbench bench: timing studies on this machine, one thread (docs/timing.md). The evaluators' cost
// per window (the true eye against the latent proxy) and, per method, the inference time per
// optimization and the fit time per epoch, measured the way the runner measures the tables' Time
// column (RunTrial's per-window time_us around Optimize).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/dataset.hpp"
#include "eqbench/datasets/generator.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/eye/eye_labeler.hpp"
#include "eqbench/latent/latent_model.hpp"
#include "eqbench/plugin_host/plugin_host.hpp"
#include "eqbench/runner/eye_objective.hpp"
#include "eqbench/runner/latent_objective.hpp"
#include "eqbench/runner/plugins.hpp"
#include "eqbench/runner/trial.hpp"
#include "eqbench/runner/window_objectives.hpp"

namespace eqbench::cli {

namespace fs = std::filesystem;

namespace {

// The generated dataset: 3 units (fit on 1-2, time on 3), records just long enough for the windows.
constexpr int kUnits = 3;
constexpr std::size_t kWindowStride = 2000;
// Batch sizes of the batched evaluator rows: a PSO swarm's candidates, a minibatch of windows.
constexpr std::size_t kCandidates = 20;
constexpr std::size_t kWindowBatch = 64;
constexpr std::uint64_t kSeed = 1;
// The paper's figures (Section VI, on a GPU): a reference beside ours, never printed as ours.
constexpr double kPaperEyeUs = 9500.0;
constexpr double kPaperProxyUs = 186.4;
constexpr double kPaperSpeedup = 51.0;

struct BenchArguments {
  bool json = false;
  std::string out;
  std::string methods;  // comma-separated; empty: every plugin the host finds
  std::string equalizer = "dfe4";
  int repetitions = 5;
  std::size_t windows = 8;
  std::string model;
  std::string data;
  std::size_t budget = 100;
  int epochs = 1;
};

using Clock = std::chrono::steady_clock;

// Median and spread of repeated measurements, µs; the mean too, the statistic of the tables' Time.
struct Timing {
  std::vector<double> samples_us;

  double Mean() const {
    double sum = 0.0;
    for (double s : samples_us) sum += s;
    return sum / static_cast<double>(samples_us.size());
  }

  double Quantile(double q) const {  // linear interpolation between order statistics
    std::vector<double> s = samples_us;
    std::sort(s.begin(), s.end());
    const double position = q * static_cast<double>(s.size() - 1);
    const auto below = static_cast<std::size_t>(position);
    const std::size_t above = std::min(below + 1, s.size() - 1);
    return s[below] + (position - static_cast<double>(below)) * (s[above] - s[below]);
  }
  nlohmann::json ToJson() const {
    return {{"median_us", Quantile(0.5)},  {"min_us", Quantile(0.0)}, {"q1_us", Quantile(0.25)},
            {"q3_us", Quantile(0.75)},     {"max_us", Quantile(1.0)}, {"mean_us", Mean()},
            {"samples", samples_us.size()}};
  }
};

// One warm-up call, then `repetitions` timed calls; each sample is the call's time over `items`.
Timing TimeCalls(const std::function<void()>& call, int repetitions, std::size_t items) {
  call();
  Timing timing;
  for (int r = 0; r < repetitions; ++r) {
    const Clock::time_point start = Clock::now();
    call();
    timing.samples_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count() /
                                static_cast<double>(items));
  }
  return timing;
}

// A dataset folder made for this run and removed after it.
class ScratchDataset {
 public:
  explicit ScratchDataset(std::size_t windows) {
    dir_ = fs::temp_directory_path() / fmt::format("eqbench-bench-{}", ::getpid());
    fs::remove_all(dir_);
    GeneratorConfig config;
    config.units = kUnits;
    config.samples_per_unit = kWindowSamples + windows * kWindowStride;
    config.seed = kSeed;
    config.mask_margin_probe = eye::MakeMaskMarginProbe(EyeTiming(config.dt_ps, config.ui_ps));
    WriteSyntheticDataset(dir_, config);
  }
  ~ScratchDataset() {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  ScratchDataset(const ScratchDataset&) = delete;
  ScratchDataset& operator=(const ScratchDataset&) = delete;
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

// Where the method rows fit and time: fit on every unit but the last, time `windows` windows of it.
runner::TrialSpec MethodSpec(const Dataset& dataset, const BenchArguments& args) {
  const int last = dataset.unit_count();
  const std::size_t samples = dataset.d_o(last).size();
  if (samples < kWindowSamples + args.windows - 1)
    throw InputError("--data", fmt::format("unit {} holds {} samples, too few for {} windows of {}", last, samples,
                                           args.windows, kWindowSamples));
  runner::TrialSpec spec;
  spec.equalizer = args.equalizer;
  for (int unit = 1; unit < last; ++unit) spec.train_units.push_back(unit);
  spec.test_units = {last};
  spec.windows.length = kWindowSamples;
  spec.windows.count = args.windows;
  spec.windows.stride = args.windows > 1 ? (samples - kWindowSamples) / (args.windows - 1) : 1;
  spec.budget = args.budget;
  spec.seed = kSeed;
  return spec;
}

// `count` windows of the dataset's last unit, row-major (overlapping when the record is short).
std::vector<float> SampleWindows(const Dataset& dataset, std::size_t count) {
  const std::span<const float> record = dataset.d_o(dataset.unit_count());
  const std::size_t room = record.size() - kWindowSamples;
  std::vector<float> windows;
  windows.reserve(count * kWindowSamples);
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t offset = room == 0 ? 0 : (i * 977) % (room + 1);  // 977: spreads the offsets
    windows.insert(windows.end(), record.begin() + offset, record.begin() + offset + kWindowSamples);
  }
  return windows;
}

struct Row {
  std::string name;
  std::string what;  // what one item is
  std::size_t batch = 1;
  Timing timing;
};

// Candidate parameter vectors in [0,1]^dim, reproducible.
std::vector<double> Candidates(std::size_t dim, std::size_t count) {
  sdk::Rng rng(kSeed);
  std::vector<double> points(dim * count);
  for (double& x : points) x = rng.Uniform();
  return points;
}

latent::ModelExpectations ExpectedModel() {
  latent::ModelExpectations expected;
  expected.input_length = kWindowSamples;
  return expected;
}

std::vector<Row> EvaluatorRows(const Dataset& dataset, const BenchArguments& args) {
  const eye::EyeOptions eye_options = runner::EyeOptionsOf(dataset);
  const std::vector<float> windows = SampleWindows(dataset, kWindowBatch);
  const std::span<const float> one(windows.data(), kWindowSamples);
  std::vector<Row> rows;
  eye::EyeAnalyzer eye(eye_options);
  rows.push_back({"eye", "true eye (EyeAnalyzer::Analyze) of one window", 1,
                  TimeCalls([&] { eye.Analyze(one); }, args.repetitions, 1)});

  runner::EyeObjective eye_objective(one, args.equalizer, eye_options, std::size_t{1} << 40);
  const std::vector<double> points = Candidates(eye_objective.dim(), kCandidates);
  std::vector<double> values(kCandidates);
  rows.push_back({"eye-objective", "eye objective per candidate (equalize + eye)", kCandidates,
                  TimeCalls([&] { eye_objective.Evaluate(points, values); }, args.repetitions, kCandidates)});
  if (args.model.empty()) return rows;

  const latent::LatentModel model = latent::LatentModel::Load(args.model, ExpectedModel());
  rows.push_back(
      {"encode", "deterministic encode of one window", 1, TimeCalls([&] { model.Encode(one); }, args.repetitions, 1)});
  rows.push_back({"encode-batched", "deterministic encode per window", kWindowBatch,
                  TimeCalls([&] { model.Encode(windows); }, args.repetitions, kWindowBatch)});
  const std::span<const float> candidates_windows(windows.data(), kCandidates * kWindowSamples);
  for (std::size_t m : {std::size_t{100}, std::size_t{10}}) {
    const latent::McDropout mc(model, m, kSeed);
    rows.push_back({fmt::format("mc{}", m), fmt::format("MC dropout M = {} of one window", m), 1,
                    TimeCalls([&] { mc.Encode(one); }, args.repetitions, 1)});
    rows.push_back({fmt::format("mc{}-batched", m), fmt::format("MC dropout M = {} per window", m), kCandidates,
                    TimeCalls([&] { mc.Encode(candidates_windows); }, args.repetitions, kCandidates)});
  }
  const runner::LatentEvaluator evaluator(model, {});
  runner::LatentObjective latent_objective(one, args.equalizer, eye_options, evaluator, kSeed, std::size_t{1} << 40);
  std::vector<double> uncertainty(kCandidates);
  rows.push_back(
      {"latent-objective", "latent objective per candidate (equalize + MC M = 100 + SW2)", kCandidates,
       TimeCalls([&] { latent_objective.Evaluate(points, values, uncertainty); }, args.repetitions, kCandidates)});
  return rows;
}

std::optional<double> MedianOf(const std::vector<Row>& rows, const std::string& name) {
  for (const Row& row : rows)
    if (row.name == name) return row.timing.Quantile(0.5);
  return std::nullopt;
}

// One method: Fit once (learning methods, `epochs` epochs), then one warm-up trial and
// `repetitions` timed trials of the same windows; the samples are RunTrial's per-window time_us.
struct MethodRow {
  std::string name;
  std::string kind;
  std::string error;  // why the method could not be timed, or empty
  std::optional<double> fit_s;
  std::optional<int> epochs;
  Timing inference;
  std::int64_t evaluations = 0;  // per window, last repetition
};

sdk::OptionValues FitOptions(const plugin_host::PluginInfo& info, int epochs) {
  sdk::OptionValues options;
  for (const sdk::OptionSpec& spec : info.options)
    if (spec.name == "epochs") options["epochs"] = std::int64_t{epochs};
  return options;
}

MethodRow TimeMethod(const plugin_host::PluginHost& host, const std::string& name, const Dataset& dataset,
                     const BenchArguments& args) {
  const plugin_host::PluginInfo& info = host.Load(name);
  MethodRow row;
  row.name = name;
  row.kind = sdk::MethodKindName(info.kind);
  const bool learning = info.kind == sdk::MethodKind::kLearning;
  std::vector<std::string> required;  // a bench has no experiment to give them (a Python optimizer's script)
  for (const sdk::OptionSpec& spec : info.options)
    if (spec.required) required.push_back(spec.name);
  if (!required.empty())
    return row.error =
               fmt::format("it needs the options {} (time it through an experiment)", fmt::join(required, ", ")),
           row;
  sdk::OptionValues options = learning ? FitOptions(info, args.epochs) : sdk::OptionValues{};
  plugin_host::HostedOptimizer hosted = host.Create(name, options);
  runner::HostedOptimizerAdapter optimizer(hosted);
  runner::TrialSpec spec = MethodSpec(dataset, args);
  if (learning) {
    runner::TrialSpec fit = spec;
    fit.windows.count = 1;
    const runner::TrialOutcome outcome = runner::RunTrial(fit, dataset, optimizer);
    if (!outcome.ok) return row.error = outcome.error, row;
    row.fit_s = outcome.fit_time_s;
    if (options.count("epochs")) row.epochs = args.epochs;
  }
  spec.train_units.clear();  // fitted once above: the timed trials only answer
  for (int r = 0; r <= args.repetitions; ++r) {
    const runner::TrialOutcome outcome = runner::RunTrial(spec, dataset, optimizer);
    if (!outcome.ok) return row.error = outcome.error, row;
    if (r == 0) continue;  // warm-up
    for (const store::WindowRecord& w : outcome.windows) row.inference.samples_us.push_back(w.time_us);
    row.evaluations = outcome.windows.back().evaluations;
  }
  return row;
}

std::vector<std::string> MethodNames(const plugin_host::PluginHost& host, const std::string& list) {
  if (list.empty()) return host.names();
  std::vector<std::string> names;
  std::stringstream in(list);
  const std::vector<std::string> known = host.names();
  for (std::string name; std::getline(in, name, ',');) {
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw InputError("--methods", fmt::format("no plugin '{}' (plugins: {})", name, fmt::join(known, ", ")));
    names.push_back(name);
  }
  return names;
}

std::string Us(double us) { return us >= 100 ? fmt::format("{:.0f}", us) : fmt::format("{:.2f}", us); }

nlohmann::json Bench(const BenchArguments& args) {
  std::FILE* text = args.json && args.out.empty() ? stderr : stdout;  // stdout holds only the JSON then
  latent::SetTorchThreads(1);
  std::unique_ptr<ScratchDataset> scratch;
  if (args.data.empty()) scratch = std::make_unique<ScratchDataset>(args.windows);
  const Dataset dataset = Dataset::Load(scratch ? scratch->dir() : fs::path(args.data));
  const plugin_host::PluginHost host(plugin_host::PluginHost::DefaultFolders());
  const std::vector<std::string> methods = MethodNames(host, args.methods);

  nlohmann::json out = {{"threads", 1},
                        {"clock", "std::chrono::steady_clock"},
                        {"equalizer", args.equalizer},
                        {"repetitions", args.repetitions},
                        {"warmup_calls", 1},
                        {"dataset", scratch ? "generated (3 units)" : args.data},
                        {"model", args.model.empty() ? nlohmann::json(nullptr) : nlohmann::json(args.model)}};

  fmt::print(text, "evaluator cost, one thread, median of {} calls after one warm-up (µs per item)\n",
             args.repetitions);
  const std::vector<Row> rows = EvaluatorRows(dataset, args);
  nlohmann::json evaluators = nlohmann::json::array();
  for (const Row& row : rows) {
    fmt::print(text, "  {:<17} {:>10}  [{} .. {}]  {} (batch {})\n", row.name, Us(row.timing.Quantile(0.5)),
               Us(row.timing.Quantile(0.0)), Us(row.timing.Quantile(1.0)), row.what, row.batch);
    nlohmann::json j = row.timing.ToJson();
    j.update({{"name", row.name}, {"what", row.what}, {"batch", row.batch}});
    evaluators.push_back(j);
  }
  out["evaluators"] = evaluators;
  if (args.model.empty())
    fmt::print(text,
               "  latent rows skipped: no --model (make one with `eqbench encoder train --data DIR --out MODEL`)\n");

  nlohmann::json comparison = {{"reference",
                                {{"source", "the paper, on a GPU"},
                                 {"eye_us", kPaperEyeUs},
                                 {"proxy_us", kPaperProxyUs},
                                 {"speedup", kPaperSpeedup}}}};
  const std::optional<double> eye_us = MedianOf(rows, "eye");
  const std::optional<double> proxy_us = MedianOf(rows, "latent-objective");
  fmt::print(text, "\n  {:<44} {:>12} {:>12}\n", "", "ours (CPU)", "paper (ref.)");
  fmt::print(text, "  {:<44} {:>12} {:>12}\n", "true eye per window, µs", Us(*eye_us), Us(kPaperEyeUs));
  fmt::print(text, "  {:<44} {:>12} {:>12}\n", "latent proxy per evaluation, µs", proxy_us ? Us(*proxy_us) : "skipped",
             Us(kPaperProxyUs));
  if (proxy_us) {
    const double ratio = *eye_us / *proxy_us;
    comparison["ours"] = {{"eye_us", *eye_us}, {"proxy_us", *proxy_us}, {"eye_over_proxy", ratio}};
    fmt::print(text, "  {:<44} {:>12} {:>12}\n", "eye / proxy", fmt::format("{:.3g}x", ratio), "51x");
    fmt::print(text, "  on this CPU the latent proxy is {:.3g}x {} than the true eye\n", ratio >= 1 ? ratio : 1 / ratio,
               ratio >= 1 ? "faster" : "slower");
  }
  out["comparison"] = comparison;

  fmt::print(text,
             "\ninference per optimization, one thread, budget {} evaluations, {} windows x {} repetitions "
             "after one warm-up trial (µs per window)\n",
             args.budget, args.windows, args.repetitions);
  nlohmann::json method_rows = nlohmann::json::array();
  for (const std::string& name : methods) {
    const MethodRow row = TimeMethod(host, name, dataset, args);
    nlohmann::json j = {{"name", row.name}, {"kind", row.kind}, {"budget", args.budget}, {"windows", args.windows}};
    if (!row.error.empty()) {
      fmt::print(text, "  {:<14} {:<9} not timed: {}\n", row.name, row.kind, row.error);
      j["error"] = row.error;
      method_rows.push_back(j);
      continue;
    }
    j["inference"] = row.inference.ToJson();
    j["evaluations_per_window"] = row.evaluations;
    std::string fit;
    if (row.fit_s) {
      j["fit_s"] = *row.fit_s;
      fit = fmt::format("  fit {:.2f} s", *row.fit_s);
      if (row.epochs) {
        j["fit_epochs"] = *row.epochs;
        j["fit_s_per_epoch"] = *row.fit_s / *row.epochs;
        fit += fmt::format(" ({} epoch{}, {:.2f} s per epoch)", *row.epochs, *row.epochs == 1 ? "" : "s",
                           *row.fit_s / *row.epochs);
      }
    }
    fmt::print(text, "  {:<14} {:<9} {:>10}  [{} .. {}]  mean {}  {} evaluations{}\n", row.name, row.kind,
               Us(row.inference.Quantile(0.5)), Us(row.inference.Quantile(0.0)), Us(row.inference.Quantile(1.0)),
               Us(row.inference.Mean()), row.evaluations, fit);
    std::fflush(text);
    method_rows.push_back(j);
  }
  out["methods"] = method_rows;
  return out;
}

}  // namespace

void AddBenchCommand(CLI::App& app) {
  auto* bench = app.add_subcommand("bench",
                                   "Timing on this machine, one thread: true eye vs latent proxy per "
                                   "window, and each method's inference and fit time (docs/timing.md)");
  auto args = std::make_shared<BenchArguments>();
  bench->add_flag("--json", args->json, "Print one JSON object (with --out: write it there)");
  bench->add_option("--out", args->out, "Write the JSON object to FILE");
  bench->add_option("--methods", args->methods, "Comma-separated plugins (default: every plugin found)");
  bench->add_option("--equalizer", args->equalizer, "dfe4 or ctle-dfe4")
      ->default_val("dfe4")
      ->check(CLI::IsMember({"dfe4", "ctle-dfe4"}));
  bench->add_option("--repetitions", args->repetitions, "Timed repetitions after one warm-up")
      ->default_val(5)
      ->check(CLI::Range(1, 100000));
  bench->add_option("--windows", args->windows, "Windows timed per repetition (method rows)")
      ->default_val(8)
      ->check(CLI::Range(1, 100000));
  bench->add_option("--budget", args->budget, "Objective evaluations per window (method rows)")
      ->default_val(100)
      ->check(CLI::Range(1, 1000000));
  bench->add_option("--epochs", args->epochs, "Epochs of a learning method's timed Fit")
      ->default_val(1)
      ->check(CLI::Range(1, 10000));
  bench->add_option("--model", args->model, "Latent model file (eqbench encoder train) for the proxy rows");
  bench->add_option("--data", args->data, "Dataset folder (default: a small generated one, removed after)");
  bench->callback([args] {
    const nlohmann::json result = Bench(*args);
    if (!args->out.empty()) {
      WriteFileAtomically(args->out, result.dump(2) + "\n");
      fmt::print("wrote {}\n", args->out);
    }
    if (args->json && args->out.empty()) fmt::print("{}\n", result.dump(2));
  });
}

}  // namespace eqbench::cli
