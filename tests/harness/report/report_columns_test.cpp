// The [report] columns of the ablation tables (Tables IV-VIII) on a hand-written store: every
// column kind is checked against a value computed here from the same windows and curves.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../experiment_file.hpp"
#include "columns.hpp"
#include "eqbench/experiments/experiment.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "eqbench/report/report.hpp"
#include "eqbench/sdk/metrics.hpp"
#include "eqbench/store/store.hpp"
#include "stored_trials.hpp"

namespace eqbench::report {
namespace {

namespace fs = std::filesystem;

// Units 1-2 trained on, 1-3 scored; the split "noisy" has the same units with observation noise.
const std::string kExperiment = eqbench::testing::ExperimentFile("columns")
                                    .Baseline("A")
                                    .Generated(3, 40000)
                                    .Windows(4)
                                    .Split("clean", {1, 2}, {1, 2, 3})
                                    .Split("noisy", {1, 2}, {1, 2, 3}, "observation_noise = 0.05")
                                    .Table(R"([report]
columns = ["mean", "worst10", "worst5", "worst1", "std", "sharpe", "time_us", "train_mean", "heldout_mean", "gap",
           "epochs_to_95", "reward_variance", "convergence_rate", "kl_q_p", "return_kl", "fgsm_improvement",
           "certified_radius", "lipschitz_bound", "mean@noisy", "worst10@clean"]
relative_to = "A"
[reference]
source = "a paper"
[reference.values.A]
dfe4 = { mean = 41.5, worst5 = 36.8, "mean@noisy" = 38.6 }
)")
                                    .Method("p", "A")
                                    .Method("p", "B")
                                    .Text();

// Window k (0..3) of unit u: A's improvement, B's is twice it; the noisy split subtracts 1.
double Value(const std::string& label, int unit, int k, bool noisy) {
  const double a = 10.0 * unit + k * k;
  return (label == "A" ? a : 2.0 * a) - (noisy ? 1.0 : 0.0);
}

// A's validation curve reaches 95% of its best at epoch 3, B's at epoch 6 (rate 2).
std::vector<double> Validation(const std::string& label) {
  return label == "A" ? std::vector<double>{0, 5, 9.4, 9.6, 10, 8} : std::vector<double>{1, 2, 3, 4, 5, 10, 11, 11};
}
std::vector<double> Rewards(const std::string& label) {
  return label == "A" ? std::vector<double>{1, 2, 3, 4, 5} : std::vector<double>{0, 0, 3, 3};
}

std::vector<store::CurvePoint> Curve(const std::string& label) {
  namespace metrics = sdk::metrics;
  std::vector<store::CurvePoint> curve;
  const auto add = [&](std::size_t step, std::string_view metric, double value) {
    curve.push_back({.step = static_cast<std::int64_t>(step), .metric = std::string(metric), .value = value});
  };
  const std::vector<double> validation = Validation(label);
  for (std::size_t step = 0; step < validation.size(); ++step)
    add(step, metrics::kValidationMeanImprovement, validation[step]);
  const std::vector<double> rewards = Rewards(label);
  for (std::size_t step = 0; step < rewards.size(); ++step) add(step + 1, metrics::kMeanReward, rewards[step]);
  const double scale = label == "A" ? 1.0 : 2.0;
  for (std::size_t step = 1; step <= 3; ++step) {
    add(step, metrics::kKlPosteriorPrior, scale * static_cast<double>(step));
    add(step, metrics::kReturnKl, 0.1 * scale * static_cast<double>(step));
    add(step, metrics::kPolicyLipschitzBound, scale);
  }
  add(3, metrics::kFgsmImprovement, 7.0 * scale);
  if (label == "A") add(3, metrics::kCertifiedRadius, 0.01);
  return curve;
}

void WriteRun(const fs::path& db) {
  StoredRun run = BeginStoredRun(db, kExperiment, "columns.toml", {{"plugin.p", "1"}});
  for (const experiments::RunCell& cell : run.cells) {
    std::vector<store::WindowRecord> windows;
    for (int unit = 1; unit <= 3; ++unit)
      for (int k = 0; k < 4; ++k)
        windows.push_back(ScoredWindow(unit, 10000 * k, Value(cell.row.label, unit, k, cell.split == 1),
                                       cell.split == 0 ? 100.0 : 300.0));
    run.store.WriteTrial(OkTrial(run, cell), windows, Curve(cell.row.label));
  }
}

std::vector<double> Values(const std::string& label, std::vector<int> units, std::vector<bool> splits) {
  std::vector<double> values;
  for (bool noisy : splits)
    for (int unit : units)
      for (int k = 0; k < 4; ++k) values.push_back(Value(label, unit, k, noisy));
  return values;
}

double Mean(const std::vector<double>& x) {
  double sum = 0.0;
  for (double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

double SampleVariance(const std::vector<double>& x) {
  const double m = Mean(x);
  double squares = 0.0;
  for (double v : x) squares += (v - m) * (v - m);
  return squares / static_cast<double>(x.size() - 1);
}

// The mean of the worst alpha n values, the boundary value weighted (alpha n = 1.2 for 24 windows at 0.05).
double FractionalTail(std::vector<double> x, double alpha) {
  std::sort(x.begin(), x.end());
  const double tail = alpha * static_cast<double>(x.size());
  double sum = 0.0, weight = 0.0;
  for (double v : x) {
    const double w = std::min(1.0, tail - weight);
    if (w <= 0.0) break;
    sum += w * v;
    weight += w;
  }
  return sum / tail;
}

class ReportColumnsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new StoreDir();
    WriteRun(dir_->dir / "results.db");
    const store::Store store = store::Store::Open(dir_->dir / "results.db", store::OpenMode::kReadOnly);
    ReportOptions options;
    options.bootstrap_resamples = 100;
    report_ = new Report(BuildReport(store, options));
  }
  static void TearDownTestSuite() {
    delete report_;
    delete dir_;
  }
  static const Table& table() { return report_->tables.at(0); }
  // The value of column `spec` in row `label`.
  static std::optional<double> At(const std::string& label, const std::string& spec) {
    const Table& t = table();
    for (const MethodSummary& s : t.rows) {
      if (s.label != label) continue;
      for (std::size_t c = 0; c < t.columns.size(); ++c)
        if (t.columns[c].spec == spec) return s.column_values.at(c);
    }
    ADD_FAILURE() << "no column " << spec << " in row " << label;
    return std::nullopt;
  }

  static StoreDir* dir_;
  static Report* report_;
};

StoreDir* ReportColumnsTest::dir_ = nullptr;
Report* ReportColumnsTest::report_ = nullptr;

TEST_F(ReportColumnsTest, WindowColumnsPoolEveryScoredWindow) {
  ASSERT_EQ(table().columns.size(), 20u);
  for (const std::string label : {"A", "B"}) {
    const std::vector<double> all = Values(label, {1, 2, 3}, {false, true});
    EXPECT_NEAR(*At(label, "mean"), Mean(all), 1e-9) << label;
    EXPECT_NEAR(*At(label, "worst10"), FractionalTail(all, 0.1), 1e-9) << label;
    EXPECT_NEAR(*At(label, "worst5"), FractionalTail(all, 0.05), 1e-9) << label;
    EXPECT_NEAR(*At(label, "worst1"), *std::min_element(all.begin(), all.end()), 1e-9) << label;  // 24 windows
    EXPECT_NEAR(*At(label, "std"), std::sqrt(SampleVariance(all)), 1e-9) << label;
    EXPECT_NEAR(*At(label, "sharpe"), Mean(all) / std::sqrt(SampleVariance(all)), 1e-9) << label;
    EXPECT_NEAR(*At(label, "time_us"), 200.0, 1e-9) << label;
    const double train = Mean(Values(label, {1, 2}, {false, true}));
    const double held = Mean(Values(label, {3}, {false, true}));
    EXPECT_NEAR(*At(label, "train_mean"), train, 1e-9) << label;
    EXPECT_NEAR(*At(label, "heldout_mean"), held, 1e-9) << label;
    EXPECT_NEAR(*At(label, "gap"), train - held, 1e-9) << label;
  }
  // Worst-5% differs from Worst-10% and Worst-1% here: the tail sizes are 1.2, 2.4 and 0.24 windows.
  EXPECT_NE(*At("A", "worst5"), *At("A", "worst10"));
  EXPECT_NE(*At("A", "worst5"), *At("A", "worst1"));
}

TEST_F(ReportColumnsTest, SplitColumnsUseOnlyThatSplit) {
  for (const std::string label : {"A", "B"}) {
    EXPECT_NEAR(*At(label, "mean@noisy"), Mean(Values(label, {1, 2, 3}, {true})), 1e-9);
    EXPECT_NEAR(*At(label, "worst10@clean"), FractionalTail(Values(label, {1, 2, 3}, {false}), 0.1), 1e-9);
  }
  EXPECT_NEAR(*At("A", "mean") - *At("A", "mean@noisy"), 0.5, 1e-9);  // the noisy split is 1 lower
}

TEST_F(ReportColumnsTest, CurveColumnsReadEachTrialsTrainingCurve) {
  EXPECT_EQ(*internal::EpochsTo95(Curve("A")), 3.0);  // 95% of the way from 0 to 10 is 9.5: epoch 3 (9.6)
  EXPECT_EQ(*internal::EpochsTo95(Curve("B")), 6.0);  // from 1 to 11: 10.5, first reached at epoch 6
  EXPECT_NEAR(*At("A", "epochs_to_95"), 3.0, 1e-12);
  EXPECT_NEAR(*At("B", "epochs_to_95"), 6.0, 1e-12);
  EXPECT_NEAR(*At("A", "convergence_rate"), 1.0, 1e-12);
  EXPECT_NEAR(*At("B", "convergence_rate"), 2.0, 1e-12);
  EXPECT_NEAR(*At("A", "reward_variance"), SampleVariance(Rewards("A")), 1e-12);
  EXPECT_NEAR(*At("B", "reward_variance"), SampleVariance(Rewards("B")), 1e-12);
  EXPECT_NEAR(*At("A", "kl_q_p"), 3.0, 1e-12);  // the last epoch's value
  EXPECT_NEAR(*At("B", "kl_q_p"), 6.0, 1e-12);
  EXPECT_NEAR(*At("B", "return_kl"), 0.6, 1e-12);
  EXPECT_NEAR(*At("B", "fgsm_improvement"), 14.0, 1e-12);
  EXPECT_NEAR(*At("A", "lipschitz_bound"), 1.0, 1e-12);
  EXPECT_NEAR(*At("A", "certified_radius"), 0.01, 1e-12);
  EXPECT_FALSE(At("B", "certified_radius").has_value());  // B records none: shown as missing
}

TEST_F(ReportColumnsTest, EpochsTo95NeedsAnUntrainedPointAndProgress) {
  const std::string validation(sdk::metrics::kValidationMeanImprovement);
  std::vector<store::CurvePoint> flat = {{.step = 0, .metric = validation, .value = 5.0},
                                         {.step = 1, .metric = validation, .value = 4.0}};
  EXPECT_FALSE(internal::EpochsTo95(flat).has_value());
  flat.erase(flat.begin());
  EXPECT_FALSE(internal::EpochsTo95(flat).has_value());
}

TEST_F(ReportColumnsTest, RenderersShowTheColumnsAndTheirReferences) {
  const std::string md = RenderMarkdown(*report_);
  EXPECT_NE(md.find("| Worst-5% (%) |"), std::string::npos);
  EXPECT_NE(md.find("Mean (%) [noisy]"), std::string::npos);
  EXPECT_NE(md.find("Ref. Worst-5% (%)"), std::string::npos);
  EXPECT_NE(md.find("36.80"), std::string::npos);  // the reference worst5 of row A
  EXPECT_NE(md.find("2.00×"), std::string::npos);  // B's convergence rate
  EXPECT_EQ(md.find("Rel. time"), std::string::npos) << "the Table I columns are replaced";
  EXPECT_NE(table().caption.find("Worst-5% (%): lower-tail CVaR at α = 0.05"), std::string::npos);
  EXPECT_NE(table().caption.find("Split noisy"), std::string::npos);
  const nlohmann::json json = nlohmann::json::parse(RenderJson(*report_));
  EXPECT_NEAR(json["rows"][1]["columns"]["convergence_rate"].get<double>(), 2.0, 1e-12);
  EXPECT_NEAR(json["rows"][0]["reference"]["columns"]["mean@noisy"].get<double>(), 38.6, 1e-12);
  const std::string csv = RenderCsv(*report_);
  EXPECT_NE(csv.find(",col:worst5,"), std::string::npos);
  EXPECT_NE(csv.find(",ref:mean@noisy"), std::string::npos);
}

}  // namespace
}  // namespace eqbench::report
