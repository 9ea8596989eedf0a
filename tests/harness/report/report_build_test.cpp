// BuildReport on stores written by hand with known per-window improvements: every aggregate,
// test and note is checked against values computed here from the same numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../experiment_file.hpp"
#include "eqbench/experiments/experiment.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "eqbench/report/report.hpp"
#include "eqbench/sdk/metrics.hpp"
#include "eqbench/stats/descriptive.hpp"
#include "eqbench/store/store.hpp"
#include "stored_trials.hpp"
#include "unit_bootstrap.hpp"

namespace eqbench::report {
namespace {

namespace fs = std::filesystem;

// Eight units, units 1-6 trained on and scored in-sample, 7-8 held out; 2 windows per unit, 2 seeds.
const std::string kExperiment =
    eqbench::testing::ExperimentFile("synthetic")
        .Description("Hand-written store")
        .Repetitions(2)
        .Baseline("Base")
        .Generated(8, 40000)
        .Windows(2)
        .Split("held-out", {1, 2, 3, 4, 5, 6}, {7, 8})
        .Split("in-sample", {1, 2, 3, 4, 5, 6}, {1, 2, 3, 4, 5, 6})
        .Table("[reference]\nsource = \"a paper\"\n[reference.values.Base]\ndfe4 = { mean = 37.1, worst10 = 33.8 }")
        .Method("base_plugin", "Base")
        .Method("better_plugin", "Better")
        .Method("absent", "Absent")
        .Method("flaky_plugin", "Flaky")
        .Text();

// The improvement of window k of a unit in a repetition: Better beats Base by 2 + 0.1 unit.
double BaseValue(int unit, std::uint64_t repetition, int k) {
  return 10.0 + unit + 0.5 * k + 0.25 * static_cast<double>(repetition);
}
double BetterValue(int unit, std::uint64_t repetition, int k) {
  return BaseValue(unit, repetition, k) + 2.0 + 0.1 * unit;
}

// Writes the synthetic run: Base and Better ok everywhere (Better has one extra window below the
// raw-area floor), Flaky ok in its first held-out cell only and failed elsewhere, Absent never run.
// `with_base` false leaves Base out (its plugin "was not installed").
void WriteRun(const fs::path& db, bool with_base = true) {
  std::map<std::string, std::string> provenance = {
      {"plugin.better_plugin", "1"}, {"plugin.flaky_plugin", "1"}, {"cpu_model", "Test CPU"}, {"jobs", "1"}};
  if (with_base) provenance["plugin.base_plugin"] = "1";
  StoredRun run = BeginStoredRun(db, kExperiment, "synthetic.toml", provenance);
  bool flaky_ok_written = false;
  for (const experiments::RunCell& cell : run.cells) {
    const std::string& label = cell.row.label;
    if (label == "Absent" || (label == "Base" && !with_base)) continue;
    store::TrialRecord trial = OkTrial(run, cell);
    std::vector<store::WindowRecord> windows;
    const bool flaky = label == "Flaky";
    if (flaky && (flaky_ok_written || cell.split != 0)) {
      trial.status = store::TrialStatus::kFailed;
      trial.error = "worker killed by signal 11";
      run.store.WriteTrial(trial, windows, {});
      continue;
    }
    flaky_ok_written = flaky_ok_written || flaky;
    const std::vector<int> units = cell.split == 0 ? std::vector<int>{7, 8} : std::vector<int>{1, 2, 3, 4, 5, 6};
    for (int unit : units) {
      for (int k = 0; k < 2; ++k) {
        const double value =
            label == "Base" ? BaseValue(unit, cell.repetition, k) : BetterValue(unit, cell.repetition, k);
        windows.push_back(ScoredWindow(unit, 10000 * k, flaky ? value - 5.0 : value, label == "Base" ? 100.0 : 250.0));
      }
    }
    if (label == "Better" && cell.split == 0 && cell.repetition == 1) {
      store::WindowRecord below_floor = windows.front();
      below_floor.offset = 20000;
      below_floor.improvement_percent.reset();
      windows.push_back(below_floor);
    }
    // Better learns: validation mean 0, 5, 9.6, 10 at epochs 0-3 (95 % of the way at epoch 2).
    std::vector<store::CurvePoint> curve;
    if (label == "Better")
      for (const auto& [step, value] :
           std::vector<std::pair<std::int64_t, double>>{{0, 0.0}, {1, 5.0}, {2, 9.6}, {3, 10.0}})
        curve.push_back(
            {.step = step, .metric = std::string(sdk::metrics::kValidationMeanImprovement), .value = value});
    run.store.WriteTrial(trial, windows, curve);
  }
}

// The lower-tail CVaR at 0.1 written out: the worst floor(a) values and a fraction of the next.
double TailMean(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const double a = 0.1 * static_cast<double>(values.size());
  const std::size_t whole = static_cast<std::size_t>(std::floor(a));
  double sum = std::accumulate(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(whole), 0.0);
  sum += (a - static_cast<double>(whole)) * values[whole];
  return sum / a;
}

std::vector<double> AllValues(double (*value)(int, std::uint64_t, int), const std::vector<int>& units) {
  std::vector<double> all;
  for (std::uint64_t rep = 1; rep <= 2; ++rep)
    for (int unit : units)
      for (int k = 0; k < 2; ++k) all.push_back(value(unit, rep, k));
  return all;
}

const MethodSummary& Row(const Table& table, const std::string& label) {
  return *std::find_if(table.rows.begin(), table.rows.end(), [&](const MethodSummary& s) { return s.label == label; });
}

const Comparison& Compared(const TestBlock& block, const std::string& label) {
  return *std::find_if(block.rows.begin(), block.rows.end(), [&](const Comparison& c) { return c.label == label; });
}

bool AnyContains(const std::vector<std::string>& lines, const std::string& part) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](const std::string& l) { return l.find(part) != std::string::npos; });
}

class ReportBuildTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new StoreDir();
    WriteRun(dir_->db());
    const store::Store store = store::Store::Open(dir_->db(), store::OpenMode::kReadOnly);
    report_ = new Report(BuildReport(store));
  }
  static void TearDownTestSuite() {
    delete report_;
    delete dir_;
  }
  static const Table& table() { return report_->tables.at(0); }

  static StoreDir* dir_;
  static Report* report_;
};

StoreDir* ReportBuildTest::dir_ = nullptr;
Report* ReportBuildTest::report_ = nullptr;

TEST_F(ReportBuildTest, RowsAggregateEveryScoredWindow) {
  ASSERT_EQ(report_->tables.size(), 1u);
  EXPECT_EQ(report_->experiment, "synthetic");
  EXPECT_EQ(table().id, "synthetic");
  ASSERT_EQ(table().rows.size(), 4u);
  const std::vector<int> units = {7, 8, 1, 2, 3, 4, 5, 6};
  const std::vector<double> base = AllValues(BaseValue, units);
  const MethodSummary& b = Row(table(), "Base");
  EXPECT_TRUE(b.baseline);
  EXPECT_EQ(b.n_windows, 32u);
  EXPECT_EQ(b.n_units, 8u);
  EXPECT_EQ(b.n_seeds, 2u);
  EXPECT_EQ(b.trials_ok, 4u);
  EXPECT_NEAR(*b.mean, std::accumulate(base.begin(), base.end(), 0.0) / 32.0, 1e-12);
  EXPECT_NEAR(*b.worst10, TailMean(base), 1e-12);
  double ss = 0.0;
  for (double v : base) ss += (v - *b.mean) * (v - *b.mean);
  EXPECT_NEAR(*b.std, std::sqrt(ss / 31.0), 1e-12);
  EXPECT_DOUBLE_EQ(*b.time_us, 100.0);
  EXPECT_DOUBLE_EQ(*b.rel_time, 1.0);
  ASSERT_TRUE(b.reference);
  EXPECT_EQ(b.reference->mean_pct, 37.1);

  const MethodSummary& better = Row(table(), "Better");
  EXPECT_EQ(better.n_windows, 32u);
  EXPECT_EQ(better.n_excluded, 1u);
  EXPECT_DOUBLE_EQ(*better.rel_time, 2.5);  // the below-floor window was still optimized: timed
  const std::vector<double> better_values = AllValues(BetterValue, units);
  EXPECT_NEAR(*better.worst10, TailMean(better_values), 1e-12);

  const MethodSummary& absent = Row(table(), "Absent");
  EXPECT_FALSE(absent.has_results());
  EXPECT_EQ(absent.cells_not_run, 4u);
  EXPECT_EQ(absent.no_results_reason, "not run: plugin 'absent' was not installed");
  const MethodSummary& flaky = Row(table(), "Flaky");
  EXPECT_EQ(flaky.trials_ok, 1u);
  EXPECT_EQ(flaky.trials_failed, 3u);
  EXPECT_EQ(flaky.n_windows, 4u);
  EXPECT_TRUE(AnyContains(table().footnotes, "Flaky failed: worker killed by signal 11"));
  EXPECT_TRUE(AnyContains(table().footnotes, "Absent (not run: plugin 'absent' was not installed)"));
  EXPECT_NE(table().caption.find("2 seeds × 8 units (1–6 scored as training units, 7, 8 held-out) × 2 windows"),
            std::string::npos)
      << table().caption;
  EXPECT_NE(table().caption.find("Failed trials: 3; windows below the raw-area floor"), std::string::npos);
}

TEST_F(ReportBuildTest, TestsPairByUnitAndByUnitSeed) {
  ASSERT_EQ(table().tests.size(), 2u);
  const TestBlock& by_unit = table().tests[0];
  EXPECT_EQ(by_unit.pairing, Pairing::kUnit);
  EXPECT_EQ(by_unit.comparisons, 2u);  // Better and Flaky; Absent has nothing to pair
  const Comparison& c = Compared(by_unit, "Better");
  ASSERT_TRUE(c.tested);
  EXPECT_EQ(c.n_pairs, 8u);
  // The per-unit differences are 2 + 0.1 u, u = 1..8.
  std::vector<double> d;
  for (int u = 1; u <= 8; ++u) d.push_back(2.0 + 0.1 * u);
  const double mean = std::accumulate(d.begin(), d.end(), 0.0) / 8.0;
  double ss = 0.0;
  for (double x : d) ss += (x - mean) * (x - mean);
  const double sd = std::sqrt(ss / 7.0);
  EXPECT_NEAR(c.mean_diff, mean, 1e-9);
  EXPECT_NEAR(c.t, mean / (sd / std::sqrt(8.0)), 1e-6 * c.t);
  EXPECT_EQ(c.df, 7.0);
  EXPECT_NEAR(c.d_z, mean / sd, 1e-6 * c.d_z);
  EXPECT_EQ(c.w_statistic, 0.0);
  EXPECT_EQ(c.w_method, "exact");
  EXPECT_DOUBLE_EQ(c.w_p, 2.0 / 256.0);
  EXPECT_DOUBLE_EQ(c.w_p_bonferroni, 2.0 * 2.0 / 256.0);
  EXPECT_DOUBLE_EQ(c.t_p_bonferroni, std::min(1.0, 2.0 * c.t_p));
  const Comparison& flaky = Compared(by_unit, "Flaky");
  EXPECT_EQ(flaky.n_pairs, 2u);  // units 7 and 8 of its one ok trial

  // n = 8 units: underpowered, and no exact Wilcoxon p can pass 0.01 / 2.
  EXPECT_TRUE(AnyContains(by_unit.notes, "Underpowered: 2 DRAM units (fewer than 9)")) << by_unit.notes[1];
  EXPECT_TRUE(AnyContains(by_unit.notes,
                          "With n = 8 pairs the smallest possible two-sided exact Wilcoxon p is "
                          "2/2^8 = 0.007812 (every difference of one sign): so no Wilcoxon comparison "
                          "can pass the Bonferroni threshold 0.01 / 2 = 0.005."));

  const TestBlock& by_seed = table().tests[1];
  EXPECT_EQ(by_seed.pairing, Pairing::kUnitSeed);
  EXPECT_EQ(Compared(by_seed, "Better").n_pairs, 16u);
  EXPECT_EQ(Compared(by_seed, "Flaky").n_pairs, 2u);  // repetition 1 of units 7 and 8
}

TEST_F(ReportBuildTest, UnitBootstrapIntervalsAndGeneralization) {
  const MethodSummary& b = Row(table(), "Base");
  ASSERT_TRUE(b.mean_ci && b.worst10_ci);
  EXPECT_LT(b.mean_ci->low, *b.mean);
  EXPECT_GT(b.mean_ci->high, *b.mean);
  EXPECT_LE(b.worst10_ci->low, b.worst10_ci->high);
  EXPECT_LT(b.worst10_ci->high, b.mean_ci->high);

  ASSERT_EQ(table().generalization.size(), 3u);  // the rows with results
  const GeneralizationRow& g = table().generalization[0];
  EXPECT_EQ(g.label, "Base");
  EXPECT_EQ(g.n_train_windows, 24u);
  EXPECT_EQ(g.n_heldout_windows, 8u);
  const std::vector<double> train = AllValues(BaseValue, {1, 2, 3, 4, 5, 6});
  const std::vector<double> held_out = AllValues(BaseValue, {7, 8});
  const double train_mean = std::accumulate(train.begin(), train.end(), 0.0) / 24.0;
  const double held_out_mean = std::accumulate(held_out.begin(), held_out.end(), 0.0) / 8.0;
  EXPECT_NEAR(*g.train_mean, train_mean, 1e-12);
  EXPECT_NEAR(*g.heldout_mean, held_out_mean, 1e-12);
  EXPECT_NEAR(*g.gap, train_mean - held_out_mean, 1e-12);
  EXPECT_FALSE(table().generalization[2].train_mean);  // Flaky was only scored on held-out units
  EXPECT_FALSE(g.epochs_to_95);                        // Base records no training curve
  ASSERT_TRUE(table().generalization[1].epochs_to_95);
  EXPECT_EQ(*table().generalization[1].epochs_to_95, 2.0);
  const std::string md = RenderMarkdown(*report_);
  EXPECT_NE(md.find("| Gap (pp) | Epochs to 95% |"), std::string::npos);
}

TEST_F(ReportBuildTest, TheSameStoreGivesByteIdenticalFiles) {
  const store::Store store = store::Store::Open(dir_->db(), store::OpenMode::kReadOnly);
  const Report again = BuildReport(store);
  EXPECT_EQ(RenderMarkdown(again), RenderMarkdown(*report_));
  EXPECT_EQ(RenderLatex(again), RenderLatex(*report_));
  EXPECT_EQ(RenderCsv(again), RenderCsv(*report_));
  EXPECT_EQ(RenderJson(again), RenderJson(*report_));
}

TEST(ReportBaselineTest, AMissingBaselineFallsBackToTheFirstRowWithResultsAndSaysSo) {
  const StoreDir dir;
  WriteRun(dir.db(), /*with_base=*/false);
  const store::Store store = store::Store::Open(dir.db(), store::OpenMode::kReadOnly);
  const Table table = BuildReport(store).tables.at(0);
  EXPECT_EQ(table.baseline, "Better");
  EXPECT_TRUE(Row(table, "Better").baseline);
  EXPECT_FALSE(Row(table, "Base").baseline);
  EXPECT_TRUE(AnyContains(table.footnotes,
                          "Baseline: the experiment names Base, which has no results (not run: "
                          "plugin 'base_plugin' was not installed); the rows are tested against "
                          "Better instead, the first row in the experiment's order with results"));
  EXPECT_EQ(table.tests[0].comparisons, 1u);  // Flaky only
  EXPECT_NE(table.caption.find("Rel. time: Time over the baseline row's (Better)"), std::string::npos);
}

TEST(ReportBaselineTest, AStoreWithoutARunIsRefused) {
  const StoreDir dir;
  { store::Store::Open(dir.db(), store::OpenMode::kReadWrite); }
  const store::Store store = store::Store::Open(dir.db(), store::OpenMode::kReadOnly);
  try {
    BuildReport(store);
    ADD_FAILURE() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("holds no run yet"), std::string::npos) << e.what();
  }
}

TEST(UnitBootstrapTest, PooledStatisticsOfAResampleEqualThoseOfItsWindows) {
  const std::map<int, std::vector<double>> by_unit = {
      {1, {3.0, -1.0, 7.5}}, {2, {2.0, 2.0, 10.0, 4.0}}, {5, {-6.0}}, {8, {0.5, 0.25, 9.0, 1.0, 1.0}}};
  const internal::UnitClusters clusters(by_unit);
  for (const std::vector<double>& picks :
       {std::vector<double>{0, 1, 2, 3}, std::vector<double>{1, 1, 3}, std::vector<double>{2, 2, 2, 0}}) {
    std::vector<double> pooled;
    for (double pick : picks) {
      const std::vector<double>& unit = std::next(by_unit.begin(), static_cast<long>(pick))->second;
      pooled.insert(pooled.end(), unit.begin(), unit.end());
    }
    EXPECT_NEAR(clusters.Mean(picks), stats::Mean(pooled), 1e-12);
    for (double alpha : {0.05, 0.1, 0.25, 0.5, 1.0})
      EXPECT_NEAR(clusters.Cvar(picks, alpha), stats::LowerTailCvar(pooled, alpha), 1e-12) << alpha;
  }
}

// Tables I/II's two ways of reporting held-out units apart from the main rows: a second split with
// a block (its own fit), or the main split's block_units (the same fit). The corner's units are
// 9-10 either way.
constexpr const char* kTwoSplits = R"([[split]]
label = "main"
train_units = [1, 2, 3, 4, 5, 6]
test_units = [5, 6, 7, 8]
[[split]]
label = "corner"
block = "Robustness to a shifted corner"
train_units = [1, 2, 3, 4, 5, 6]
test_units = [9, 10]
)";
constexpr const char* kBlockUnits = R"([[split]]
label = "main"
train_units = [1, 2, 3, 4, 5, 6]
test_units = [5, 6, 7, 8, 9, 10]
block_units = { "Robustness to a shifted corner" = [9, 10] }
)";

Report BlockedReport(const std::string& splits) {
  const std::string text = eqbench::testing::ExperimentFile("blocked")
                               .Baseline("Base")
                               .Generated(8, 40000, "shifted_units = 2\n")
                               .Windows(2)
                               .Table(splits)
                               .Method("base_plugin", "Base")
                               .Method("better_plugin", "Better")
                               .Text();
  StoreDir dir;
  {
    StoredRun run =
        BeginStoredRun(dir.db(), text, "blocked.toml", {{"plugin.base_plugin", "1"}, {"plugin.better_plugin", "1"}});
    for (const experiments::RunCell& cell : run.cells) {
      store::TrialRecord trial = OkTrial(run, cell);
      trial.training_windows = cell.row.label == "Better" ? 300 + 20 * static_cast<int>(cell.split) : 0;
      std::vector<store::WindowRecord> windows;
      for (int unit : run.experiment.splits[cell.split].test_units) {
        const bool corner = unit >= 9;
        for (int k = 0; k < 2; ++k) {
          // The corner closes the eyes; Better leads by 5 points on units 5-8, trails by 5 in the corner.
          const double base = corner ? -50.0 + k : 10.0 + k;
          windows.push_back(
              ScoredWindow(unit, 10000 * k, base + (cell.row.label == "Better" ? (corner ? -5.0 : 5.0) : 0.0)));
        }
      }
      run.store.WriteTrial(trial, windows, {});
    }
  }
  const store::Store store = store::Store::Open(dir.db(), store::OpenMode::kReadOnly);
  return BuildReport(store, ReportOptions{.bootstrap_resamples = 200});
}

// Held-out units reported apart get tables of their own, never pooled with the main rows, whether
// they are a split of their own or block_units of the main split.
void ExpectCornerApart(const Report& report, double corner_training_windows) {
  ASSERT_EQ(report.tables.size(), 2u);
  const Table& main = report.tables[0];
  const Table& corner = report.tables[1];
  EXPECT_EQ(main.block, "");
  EXPECT_EQ(corner.block, "Robustness to a shifted corner");
  EXPECT_EQ(corner.id, "blocked-robustness-to-a-shifted-corner");
  EXPECT_NE(corner.title.find("Robustness to a shifted corner"), std::string::npos) << corner.title;
  ASSERT_EQ(main.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(*main.rows[0].mean, 10.5);  // units 5-8 only: no corner window pooled in
  EXPECT_DOUBLE_EQ(*main.rows[1].mean, 15.5);
  EXPECT_EQ(main.rows[0].n_windows, 8u);
  EXPECT_EQ(corner.rows[0].n_windows, 4u);
  EXPECT_EQ(main.rows[0].n_units, 4u);
  EXPECT_DOUBLE_EQ(*corner.rows[0].mean, -49.5);
  EXPECT_DOUBLE_EQ(*corner.rows[1].mean, -54.5);
  EXPECT_EQ(main.rows[1].rank, 1);
  EXPECT_EQ(corner.rows[1].rank, 2);
  // The captions count each block's own units and windows.
  EXPECT_NE(main.caption.find("4 units"), std::string::npos) << main.caption;
  EXPECT_NE(corner.caption.find("2 units"), std::string::npos) << corner.caption;
  // The training windows of each block's fits; a search row has none.
  ASSERT_EQ(main.generalization.size(), 2u);
  EXPECT_FALSE(main.generalization[0].training_windows.has_value());
  EXPECT_DOUBLE_EQ(*main.generalization[1].training_windows, 300.0);
  EXPECT_DOUBLE_EQ(*corner.generalization[1].training_windows, corner_training_windows);
  // No [segments]: the generalization note says the windows may overlap.
  EXPECT_NE(main.generalization_note.find("no [segments]"), std::string::npos) << main.generalization_note;
}

TEST(ReportBlockTest, ABlockedSplitGetsItsOwnTablesAndTheRowsTheirTrainingWindows) {
  ExpectCornerApart(BlockedReport(kTwoSplits), 320.0);  // the corner split's own fit
}

TEST(ReportBlockTest, BlockUnitsOfTheMainSplitGetTheirOwnTablesFromTheSameFit) {
  ExpectCornerApart(BlockedReport(kBlockUnits), 300.0);  // the main split's fit, scored on 9-10 too
}

}  // namespace
}  // namespace eqbench::report
