// The plugin conformance suite, run on every plugin eqbench finds (build/plugins and the folders of
// EQBENCH_PLUGIN_PATH), so a new plugin is tested as soon as it is built. With its default options
// every plugin must: answer d values in [0, 1]; give the same answer for the same seed; beat the
// no-equalization point (all parameters 0.5) on the true eye of a window from a lossy unit; stay
// within the budget; and export nothing but its entry point. A search method (MethodKind::kSearch)
// must also spend evaluations, beat the no-equalization point on a smooth objective with a known
// optimum elsewhere, and survive a budget of 1. A model-based method answers real windows (with
// their transmitted input and equalizer model) instead of the smooth objective, which it cannot see.
// A learning method (MethodKind::kLearning) answers real windows too, after a Fit on the other
// windows of the same lossy unit (once per dimension and test process), with its default options
// except at most kLearningEpochs epochs: the suite checks the contract and that a short training
// already beats no equalization; how well each method learns is its own tests' business. The same
// seed must also give the same fitted policy. A plugin with required options (a Python
// optimizer's script and class) is tested with the options of a JSON file (plugin name ->
// options): EQBENCH_CONFORMANCE_OPTIONS, else the build's (the plugin `python` running the shipped
// random search); a plugin whose required options it does not give is skipped.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <boost/dll/library_info.hpp>  // after <vector>: Boost 1.74's header uses it without including it

#include "eqbench/datasets/generator.hpp"
#include "eqbench/eye/eye_labeler.hpp"
#include "eqbench/plugin_host/plugin_host.hpp"
#include "eqbench/runner/eye_objective.hpp"
#include "eqbench/runner/plugins.hpp"
#include "eqbench/runner/window_model.hpp"

namespace {

using eqbench::plugin_host::HostedOptimizer;
using eqbench::plugin_host::PluginHost;
using namespace eqbench::sdk;

constexpr std::size_t kModerateBudget = 400;
constexpr std::uint64_t kSeed = 20240607;
// Epochs of a learning method fitted here: Q-learning on the full state validates below no
// equalization on this unit until ~epoch 110 of 150 (its ε floor, from which it keeps a policy, is
// at epoch 100); at 60 it answered the lossy window worse than no equalization.
constexpr std::int64_t kLearningEpochs = 150;

// f(p) = -sum_k (p_k - c_k)^2 with c_k alternating 0.2 and 0.8: smooth, maximal (0) at c, and
// -0.09 d at the centre of the box. Counts what reaches the evaluator, beside the SDK's count.
class SmoothObjective final : public Objective {
 public:
  SmoothObjective(std::size_t dim, std::size_t budget) : Objective(dim, budget) {}

  static double Optimum(std::size_t k) { return k % 2 == 0 ? 0.2 : 0.8; }

  double ValueAt(std::span<const double> p) const {
    double value = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k) value -= (p[k] - Optimum(k)) * (p[k] - Optimum(k));
    return value;
  }

  std::size_t points_evaluated = 0;

 protected:
  void EvaluateBatch(std::span<const double> points, std::span<double> values, std::span<double>) override {
    points_evaluated += values.size();
    for (std::size_t i = 0; i < values.size(); ++i) values[i] = ValueAt(points.subspan(i * dim(), dim()));
  }
};

const PluginHost& Host() {
  static const PluginHost host(PluginHost::DefaultFolders());
  return host;
}

// The options every test gives `plugin` beyond its defaults: its entry in the JSON file
// EQBENCH_CONFORMANCE_OPTIONS, else in the build's file (none when the file has no entry).
OptionValues ConformanceOptions(const std::string& plugin) {
  static const nlohmann::json all = [] {
    const char* variable = std::getenv("EQBENCH_CONFORMANCE_OPTIONS");
    const char* file = variable != nullptr && *variable != '\0' ? variable : EQBENCH_DEFAULT_CONFORMANCE_OPTIONS;
    std::ifstream in(file);
    return nlohmann::json::parse(in);  // a broken file is a broken test setup: it throws
  }();
  return all.contains(plugin) ? eqbench::runner::OptionValuesFromJson(all.at(plugin)) : OptionValues{};
}

// The required options of `plugin` that ConformanceOptions does not give.
std::vector<std::string> MissingRequiredOptions(const std::string& plugin) {
  std::vector<std::string> missing;
  const OptionValues given = ConformanceOptions(plugin);
  for (const OptionSpec& spec : Host().Load(plugin).options)
    if (spec.required && given.count(spec.name) == 0) missing.push_back(spec.name);
  return missing;
}

// The plugins to test; a path that cannot be scanned fails FindsPlugins instead of the start-up.
std::vector<std::string> PluginNames() {
  try {
    return Host().names();
  } catch (const std::exception&) {
    return {};
  }
}

struct Trial {
  OptimizeResult result;
  std::size_t objective_evaluations;
  std::size_t points_evaluated;
  double value_found;
  double value_at_centre;
};

Trial RunTrial(const std::string& plugin, std::size_t dim, std::size_t budget, std::uint64_t seed) {
  HostedOptimizer optimizer = Host().Create(plugin, ConformanceOptions(plugin));
  SmoothObjective objective(dim, budget);
  Rng rng(seed);
  const std::vector<float> window(10000, 0.0f);
  Task task{.window_v = window, .dt_ps = 10.0, .ui_ps = 156.25, .state = {}, .objective = objective, .rng = rng};
  Trial trial{optimizer.Optimize(task), objective.evaluations(), objective.points_evaluated, 0.0,
              objective.ValueAt(std::vector<double>(dim, 0.5))};
  if (trial.result.params.size() == dim) trial.value_found = objective.ValueAt(trial.result.params);
  return trial;
}

// Unit 7 of the default preset (the lossiest, shifted corner): its first window and input.
const eqbench::UnitRecord& LossyUnit() {
  static const eqbench::UnitRecord unit = [] {
    eqbench::GeneratorConfig config;
    config.samples_per_unit = 2 * eqbench::kWindowSamples;
    config.mask_margin_probe = eqbench::eye::MakeMaskMarginProbe({});
    // Unit 7 of the shifted corner (lossier than the nominal units): the same record as when the
    // preset's units 7-8 were the corner (a record depends only on seed, unit and corner).
    config.units = 6;
    config.shifted_units = 2;
    return eqbench::GenerateUnit(config, 7);
  }();
  return unit;
}

// A task as the harness makes it: a real window, its input, the true eye as objective and the
// equalizer model ("dfe4" for d = 4, "ctle-dfe4" for d = 8).
// The window starts at `offset`; a training task draws with the training set's `task_rng`.
struct RealTask {
  RealTask(std::size_t dim, std::size_t budget, std::uint64_t seed, std::size_t offset = 0, Rng* task_rng = nullptr)
      : window(LossyUnit().d_o.begin() + offset, LossyUnit().d_o.begin() + offset + eqbench::kWindowSamples),
        input(LossyUnit().d_i.begin() + offset, LossyUnit().d_i.begin() + offset + eqbench::kWindowSamples),
        equalizer(dim == 8 ? "ctle-dfe4" : "dfe4"),
        objective(window, equalizer, eqbench::eye::EyeOptions{}, budget),
        model(window, equalizer, eqbench::eye::EyeOptions{}),
        rng(seed),
        task{.window_v = window,
             .input_v = input,
             .dt_ps = 10.0,
             .ui_ps = 156.25,
             .state = {},
             .objective = objective,
             .rng = task_rng ? *task_rng : rng,
             .equalizer = &model} {}

  std::vector<float> window, input;
  std::string equalizer;
  eqbench::runner::EyeObjective objective;
  eqbench::runner::WindowEqualizerModel model;
  Rng rng;
  Task task;
};

bool IsSearch(const std::string& plugin) { return Host().Load(plugin).kind == MethodKind::kSearch; }
bool IsLearning(const std::string& plugin) { return Host().Load(plugin).kind == MethodKind::kLearning; }

// A learning method's training set: the windows of the lossy unit on a stride of 500 samples (21,
// the test window among them), each with the true eye as objective and the equalizer model, as
// the harness's training set makes them.
class LossyTrainingSet final : public TrainingSet {
 public:
  LossyTrainingSet(std::size_t dim, std::uint64_t seed) : dim_(dim), rng_(seed) {}
  std::size_t units() const override { return 1; }
  std::size_t windows() const override { return Starts(); }
  Rng& rng() override { return rng_; }
  Task& SampleTask(Rng& rng) override { return TaskAt(kStride * rng.UniformInt(Starts()), rng); }
  // Windows of the same unit on the stride points between the training windows (the conformance
  // test asks whether a method learns at all, not how it generalizes).
  std::size_t validation_windows() const override { return 8; }
  Task& ValidationTask(std::size_t index, Rng& rng) override {
    return TaskAt(kStride / 2 + kStride * (index * (Starts() - 2) / 7), rng);
  }

 private:
  static constexpr std::size_t kStride = 500;
  static std::size_t Starts() { return (LossyUnit().d_o.size() - eqbench::kWindowSamples) / kStride + 1; }
  Task& TaskAt(std::size_t offset, Rng& rng) {
    task_.reset();
    task_ = std::make_unique<RealTask>(dim_, 64, 0, offset, &rng);
    return task_->task;
  }

  std::size_t dim_;
  Rng rng_;
  std::unique_ptr<RealTask> task_;
};

// A learning method fitted on LossyTrainingSet(dim) with fit seed `seed`: its default options with
// at most `epochs` epochs when it declares that option.
HostedOptimizer FittedOptimizer(const std::string& plugin, std::size_t dim, std::uint64_t seed, std::int64_t epochs) {
  OptionValues options = ConformanceOptions(plugin);
  for (const OptionSpec& spec : Host().Load(plugin).options)
    if (spec.name == "epochs") options["epochs"] = std::min(epochs, std::get<std::int64_t>(spec.default_value));
  HostedOptimizer optimizer = Host().Create(plugin, options);
  LossyTrainingSet training(dim, seed);
  struct : Progress {
    void Report(double, std::string_view) override {}
  } quiet;
  std::string error;
  EXPECT_TRUE(optimizer.Fit(training, quiet, &error)) << error;
  return optimizer;
}

// The optimizer a test asks: a fresh one, or for a learning method the one fitted (once per
// dimension in this process) with kLearningEpochs.
HostedOptimizer& ReadyOptimizer(const std::string& plugin, std::size_t dim, std::optional<HostedOptimizer>& fresh) {
  static std::map<std::pair<std::string, std::size_t>, HostedOptimizer> fitted;
  if (!IsLearning(plugin)) return fresh.emplace(Host().Create(plugin, ConformanceOptions(plugin)));
  auto it = fitted.find({plugin, dim});
  if (it == fitted.end())
    it = fitted.emplace(std::pair(plugin, dim), FittedOptimizer(plugin, dim, kSeed, kLearningEpochs)).first;
  return it->second;
}

// A search method on the smooth objective; any other kind on a real window.
Trial RunTrialOfItsKind(const std::string& plugin, std::size_t dim, std::size_t budget, std::uint64_t seed) {
  if (IsSearch(plugin)) return RunTrial(plugin, dim, budget, seed);
  std::optional<HostedOptimizer> fresh;
  HostedOptimizer& optimizer = ReadyOptimizer(plugin, dim, fresh);
  RealTask real(dim, budget, seed);
  Trial trial{optimizer.Optimize(real.task), real.objective.evaluations(), real.objective.evaluations(), 0.0, 0.0};
  return trial;
}

void ExpectValidAnswer(const Trial& trial, std::size_t dim) {
  EXPECT_NE(trial.result.status, Status::kFailed) << trial.result.message;
  ASSERT_EQ(trial.result.params.size(), dim) << trial.result.message;
  for (double p : trial.result.params) EXPECT_TRUE(p >= 0.0 && p <= 1.0) << p;
}

class ConformanceTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    std::string missing;
    for (const std::string& name : MissingRequiredOptions(GetParam())) missing += (missing.empty() ? "" : ", ") + name;
    if (!missing.empty())
      GTEST_SKIP() << GetParam() << " needs the options " << missing << ": give them in EQBENCH_CONFORMANCE_OPTIONS";
  }
};

TEST_P(ConformanceTest, AnswersDValuesInTheBox) {
  for (std::size_t dim : {4, 8}) {  // DFE-4 and CTLE+DFE-4
    SCOPED_TRACE("dim " + std::to_string(dim));
    ExpectValidAnswer(RunTrialOfItsKind(GetParam(), dim, kModerateBudget, kSeed), dim);
  }
}

TEST_P(ConformanceTest, StaysWithinTheBudget) {
  for (std::size_t budget : {std::size_t{7}, std::size_t{50}, kModerateBudget}) {
    const Trial trial = RunTrialOfItsKind(GetParam(), 4, budget, kSeed);
    EXPECT_LE(trial.points_evaluated, budget);
    EXPECT_EQ(trial.points_evaluated, trial.objective_evaluations);
    EXPECT_EQ(trial.result.evaluations, trial.objective_evaluations);
    if (IsSearch(GetParam())) {
      EXPECT_GT(trial.result.evaluations, 0u) << "a search method that never evaluates";
    }
  }
}

TEST_P(ConformanceTest, SameSeedGivesTheSameAnswer) {
  for (std::size_t dim : {4, 8}) {
    const Trial first = RunTrialOfItsKind(GetParam(), dim, kModerateBudget, kSeed);
    const Trial second = RunTrialOfItsKind(GetParam(), dim, kModerateBudget, kSeed);
    EXPECT_EQ(first.result.params, second.result.params) << "dim " << dim;
    EXPECT_EQ(first.result.evaluations, second.result.evaluations) << "dim " << dim;
    EXPECT_EQ(first.result.status, second.result.status) << "dim " << dim;
  }
}

TEST_P(ConformanceTest, BeatsNoEqualization) {
  if (!IsSearch(GetParam())) GTEST_SKIP() << "not a search method: it never sees the smooth objective";
  for (std::size_t dim : {4, 8}) {
    for (std::uint64_t seed : {kSeed, kSeed + 1, kSeed + 2}) {
      const Trial trial = RunTrial(GetParam(), dim, kModerateBudget, seed);
      ExpectValidAnswer(trial, dim);
      EXPECT_GT(trial.value_found, trial.value_at_centre)
          << "dim " << dim << ", seed " << seed << ": " << trial.result.message;
    }
  }
}

// The real objective: the true eye of a DFE-4-equalized window from the lossiest corner of the
// default preset (unit 7 of 8, shifted). All taps at 0.5 is the raw window.
TEST_P(ConformanceTest, BeatsNoEqualizationOnALossyWindow) {
  constexpr std::size_t kEyeBudget = 200;
  RealTask real(4, kEyeBudget, kSeed);
  eqbench::runner::EyeObjective truth(real.window, "dfe4", eqbench::eye::EyeOptions{}, kEyeBudget);
  const double raw_area = truth.EvaluateOne(std::vector<double>(4, 0.5)).value();
  std::optional<HostedOptimizer> fresh;
  const OptimizeResult result = ReadyOptimizer(GetParam(), 4, fresh).Optimize(real.task);
  ASSERT_EQ(result.params.size(), 4u) << result.message;
  EXPECT_LE(result.evaluations, kEyeBudget);
  const double found = truth.EvaluateOne(result.params).value();
  EXPECT_GT(found, raw_area) << result.message;
}

TEST_P(ConformanceTest, SurvivesABudgetOfOne) {
  if (!IsSearch(GetParam())) GTEST_SKIP() << "not a search method: StaysWithinTheBudget covers its budget";
  for (std::size_t dim : {1, 4, 8}) {
    SCOPED_TRACE("dim " + std::to_string(dim));
    const Trial trial = RunTrial(GetParam(), dim, 1, kSeed);
    ExpectValidAnswer(trial, dim);
    EXPECT_LE(trial.result.evaluations, 1u);
  }
}

TEST_P(ConformanceTest, TheSameSeedGivesTheSameFittedPolicy) {
  if (!IsLearning(GetParam())) GTEST_SKIP() << "not a learning method: nothing to fit";
  for (std::uint64_t seed : {kSeed, kSeed + 1}) {
    RealTask first(4, 1, kSeed), second(4, 1, kSeed);
    const OptimizeResult a = FittedOptimizer(GetParam(), 4, seed, 2).Optimize(first.task);
    const OptimizeResult b = FittedOptimizer(GetParam(), 4, seed, 2).Optimize(second.task);
    ExpectValidAnswer({a, 0, 0, 0.0, 0.0}, 4);
    EXPECT_EQ(a.params, b.params) << "fit seed " << seed;
  }
}

TEST_P(ConformanceTest, ExportsOnlyTheEntryPoint) {
  boost::dll::library_info info(Host().Load(GetParam()).file);
  EXPECT_EQ(info.symbols(), std::vector<std::string>{kPluginEntryPointName});
}

TEST(ConformanceSuiteTest, FindsPlugins) {
  EXPECT_NO_THROW(Host());
  EXPECT_FALSE(PluginNames().empty());
}

INSTANTIATE_TEST_SUITE_P(Plugins, ConformanceTest, ::testing::ValuesIn(PluginNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '-', '_');  // test names allow [A-Za-z0-9_]
                           return name;
                         });

}  // namespace

// A run that tests nothing fails: with no plugin on the path, or a --gtest_filter that names none
// ('*/my_plugin' before my_plugin.so is on EQBENCH_PLUGIN_PATH), gtest would pass with 0 tests.
int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const int status = RUN_ALL_TESTS();
  if (GTEST_FLAG_GET(list_tests) || ::testing::UnitTest::GetInstance()->test_to_run_count() > 0) return status;
  std::string folders;
  try {
    for (const auto& folder : Host().folders()) folders += (folders.empty() ? "" : ", ") + folder.string();
  } catch (const std::exception& e) {
    folders = e.what();
  }
  const std::vector<std::string> names = PluginNames();
  std::string plugins;
  for (const std::string& name : names) plugins += (plugins.empty() ? "" : ", ") + name;
  std::fprintf(stderr,
               "plugin conformance: no test ran: the plugins found (%s) in the plugin folders (%s) match no "
               "test of --gtest_filter\n",
               plugins.empty() ? "none" : plugins.c_str(), folders.empty() ? "none" : folders.c_str());
  return 1;
}
