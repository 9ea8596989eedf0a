// The report figures from a tiny stored run (trials run in process with the runner's RunTrial and
// written to a store as `eqbench run` writes them): every figure is a valid PNG and SVG, the data
// files hold the store's numbers (histogram counts, the CVaR of eqbench_stats, parameter means,
// curves over seeds, eyes that reproduce the stored areas), the same store gives the same bytes, and
// a missing, failing or hanging gnuplot is reported with nothing half-written left behind.
#include "eqbench/plots/report_plots.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "../runner/tiny_dataset.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "eqbench/experiments/stored_experiment.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/runner/eye_objective.hpp"
#include "eqbench/runner/trial.hpp"
#include "eqbench/sdk/best_point.hpp"
#include "eqbench/stats/descriptive.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::plots {
namespace {

namespace fs = std::filesystem;
using runner::testing::FreshTempDir;
using runner::testing::TinyDataset;

constexpr std::size_t kWindowsPerTrial = 3;
constexpr int kRepetitions = 2;

// Random search in the box [centre - reach, centre + reach]^d: two settings give two methods that
// choose visibly different parameters. With a curve metric set it also "fits", recording a curve.
class BoxSearch final : public sdk::Optimizer {
 public:
  BoxSearch(double centre, double reach, std::string curve_metric = {})
      : centre_(centre), reach_(reach), curve_metric_(std::move(curve_metric)) {}

  void Fit(sdk::TrainingSet& training, sdk::Progress& progress) override {
    for (std::int64_t epoch = 0; epoch < 4 && !curve_metric_.empty(); ++epoch)
      progress.Record(curve_metric_, epoch, static_cast<double>(epoch) + training.rng().Uniform());
  }

  sdk::OptimizeResult Optimize(sdk::Task& task) override {
    sdk::BestPoint best(task.objective.dim());
    std::vector<double> points(4 * task.objective.dim()), values(4);
    while (!task.objective.budget_spent()) {
      for (double& x : points) x = centre_ + reach_ * (2.0 * task.rng.Uniform() - 1.0);
      best.Update(points, values, task.objective.Evaluate(points, values));
    }
    return {best.point(), sdk::Status::kBudgetSpent, 0, "best"};
  }

 private:
  double centre_, reach_;
  std::string curve_metric_;
};

std::string ExperimentText() {
  return runner::testing::TinyExperimentFile("tiny_plots")
      .Seed(3)
      .Repetitions(kRepetitions + 1)
      .Budget(16)
      .Baseline("Wide")
      .Windows(static_cast<int>(kWindowsPerTrial))
      .EyeObjective()
      .Method("wide", "Wide")
      .Method("narrow", "Narrow")
      .Method("learner", "Learner")
      .Text();
}

store::TrialRecord TrialRecordOf(const std::string& label, int repetition, const std::string& run_id) {
  store::TrialRecord record;
  record.run_id = run_id;
  record.method_label = label;
  record.plugin = label;
  record.options_json = "{}";
  record.equalizer = "dfe4";
  record.evaluator = "eye";
  record.scoring_evaluator = "eye";
  record.data_split = "tiny";
  record.repetition = repetition;
  record.seed = static_cast<std::uint64_t>(1000 * repetition + label.size());
  record.status = store::TrialStatus::kOk;
  record.started_at = store::Now();
  record.finished_at = store::Now();
  return record;
}

// The run_ids of the cells of the experiment stored in `store`, by (row label, repetition).
std::map<std::pair<std::string, int>, std::string> CellRunIds(const store::Store& store) {
  std::map<std::pair<std::string, int>, std::string> run_ids;
  const experiments::Experiment experiment = experiments::StoredExperiment(*store.Run(), store.Sessions());
  for (const experiments::RunCell& cell : experiments::BuildRunMatrix(experiment))
    run_ids[{cell.row.label, static_cast<int>(cell.repetition)}] = cell.run_id;
  return run_ids;
}

// A run folder with results.db: Wide, Narrow and Learner for two repetitions each (Learner also
// records a training curve), plus a failed Narrow trial in the third repetition that no figure may
// draw, and an ok trial of a row the experiment does not have (a removed row: not drawn either).
void WriteTinyRun(const fs::path& dir, const std::string& provenance_dataset) {
  fs::create_directories(dir);
  store::Store store = store::Store::Open(dir / "results.db", store::OpenMode::kReadWrite);
  store.BeginRun("tiny_plots", ExperimentText());
  store.RecordProvenance({{"dataset", provenance_dataset},
                          {"dataset_checksum", TinyDataset().manifest().Checksum()},
                          {"experiment_file", (dir / "tiny_plots.toml").string()}});
  const std::map<std::pair<std::string, int>, std::string> run_ids = CellRunIds(store);
  const std::map<std::string, std::pair<double, double>> boxes = {
      {"Wide", {0.5, 0.5}}, {"Narrow", {0.55, 0.08}}, {"Learner", {0.45, 0.2}}};
  for (const auto& [label, box] : boxes) {
    for (int repetition = 1; repetition <= kRepetitions; ++repetition) {
      BoxSearch search(box.first, box.second, label == "Learner" ? "episode_return" : "");
      runner::TrialSpec spec;  // fields by name: the spec grows (latent objective) and keeps its defaults
      spec.equalizer = "dfe4";
      spec.objective = "eye";
      spec.train_units = {1};
      spec.test_units = {2};
      spec.windows = {.length = 10000, .stride = 10000, .count = kWindowsPerTrial};
      spec.budget = 16;
      spec.seed = static_cast<std::uint64_t>(17 * repetition + label.size());
      const runner::TrialOutcome outcome = runner::RunTrial(spec, TinyDataset(), search);
      ASSERT_TRUE(outcome.ok) << outcome.error;
      store.WriteTrial(TrialRecordOf(label, repetition, run_ids.at({label, repetition})), outcome.windows,
                       outcome.curve);
      if (label == "Wide" && repetition == 1)
        store.WriteTrial(TrialRecordOf(label, repetition, "removed-row"), outcome.windows, outcome.curve);
    }
  }
  store::TrialRecord failed = TrialRecordOf("Narrow", 3, run_ids.at({"Narrow", 3}));
  failed.status = store::TrialStatus::kFailed;
  failed.error = "worker signal 11 (Segmentation fault)";
  store.WriteTrial(failed, {}, {});
}

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The non-comment lines of a gnuplot data file, split into blocks at blank lines, each line into words.
std::vector<std::vector<std::vector<std::string>>> Blocks(const fs::path& path) {
  std::vector<std::vector<std::vector<std::string>>> blocks(1);
  std::istringstream lines(Slurp(path));
  std::string line;
  while (std::getline(lines, line)) {
    if (line.empty()) {
      if (!blocks.back().empty()) blocks.emplace_back();
      continue;
    }
    if (line[0] == '#') continue;
    std::istringstream words(line);
    std::vector<std::string> row;
    for (std::string word; words >> word;) row.push_back(word);
    blocks.back().push_back(row);
  }
  if (blocks.back().empty()) blocks.pop_back();
  return blocks;
}

double Number(const std::string& word) { return std::strtod(word.c_str(), nullptr); }

std::set<std::string> FilesIn(const fs::path& dir) {
  std::set<std::string> names;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename().string());
  return names;
}

bool GnuplotInstalled() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

class ReportPlotsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(FreshTempDir("eqbench-report-plots"));
    WriteTinyRun(*root_ / "run", TinyDataset().dir().string());
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }

  static store::Store OpenRun(const std::string& name = "run") {
    return store::Store::Open(*root_ / name / "results.db", store::OpenMode::kReadOnly);
  }

  // The figures of the tiny run drawn once by the real gnuplot, shared by the tests that read them.
  static const ReportPlots& Drawn() {
    static const ReportPlots plots = WriteReportPlots(OpenRun(), *root_ / "run" / "plots");
    return plots;
  }

  // Data and scripts only: a gnuplot that does not exist.
  static ReportPlots WithoutGnuplot(const fs::path& out) {
    ReportPlotOptions options;
    options.gnuplot = *root_ / "no-such-gnuplot";
    return WriteReportPlots(OpenRun(), out, options);
  }

  static fs::path* root_;
};

fs::path* ReportPlotsTest::root_ = nullptr;

TEST_F(ReportPlotsTest, EveryFigureIsAValidPngAndSvgShownInTheIndex) {
  if (!GnuplotInstalled()) GTEST_SKIP() << "gnuplot is not installed (scripts/setup.sh installs gnuplot-nox)";
  const ReportPlots& plots = Drawn();
  std::set<std::string> names;
  for (const PlotFile& plot : plots.plots) names.insert(plot.name);
  EXPECT_EQ(names, (std::set<std::string>{"eye_dfe4", "distribution_dfe4", "convergence_dfe4", "params_dfe4",
                                          "risk_return_dfe4", "fixed_budget_dfe4", "runtime_dfe4"}));
  for (const SkippedPlot& skipped : plots.skipped) ADD_FAILURE() << skipped.name << ": " << skipped.reason;

  const std::string index = Slurp(plots.index);
  for (const PlotFile& plot : plots.plots) {
    const std::string png = Slurp(plot.png);
    ASSERT_GT(png.size(), 24u) << plot.name;
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << plot.name;
    EXPECT_EQ(png.substr(12, 4), "IHDR") << plot.name;
    const auto be32 = [&](std::size_t at) {
      return (static_cast<unsigned char>(png[at]) << 24) | (static_cast<unsigned char>(png[at + 1]) << 16) |
             (static_cast<unsigned char>(png[at + 2]) << 8) | static_cast<unsigned char>(png[at + 3]);
    };
    EXPECT_GE(be32(16), 800u) << plot.name << " width";
    EXPECT_GE(be32(20), 300u) << plot.name << " height";

    const std::string svg = Slurp(plot.svg);
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u) << plot.name;
    const std::size_t root = svg.find("<svg");
    ASSERT_NE(root, std::string::npos) << plot.name;
    EXPECT_EQ(svg.find('<', svg.find("?>") + 2), root) << plot.name << ": <svg> is the first element";
    EXPECT_NE(svg.find("xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos) << plot.name;
    EXPECT_NE(svg.rfind("</svg>"), std::string::npos) << plot.name;

    EXPECT_TRUE(fs::exists(plot.script)) << plot.name;
    for (const fs::path& data : plot.data) EXPECT_TRUE(fs::exists(data)) << data;
    EXPECT_NE(index.find(fmt::format("]({}.png)", plot.name)), std::string::npos) << plot.name;
    EXPECT_NE(plots.markdown.find(fmt::format("](plots/{}.png)", plot.name)), std::string::npos) << plot.name;
  }
  for (const std::string& file : FilesIn(plots.index.parent_path()))
    EXPECT_EQ(file.find(".partial"), std::string::npos) << file << " left behind";
}

TEST_F(ReportPlotsTest, HistogramCountsEveryWindowAndTheCvarIsTheStatsLibrarys) {
  const fs::path out = *root_ / "data-only";
  WithoutGnuplot(out);
  const store::Store store = OpenRun();
  const std::vector<std::vector<std::vector<std::string>>> histogram = Blocks(out / "distribution_dfe4.dat");
  const std::vector<std::vector<std::vector<std::string>>> summary = Blocks(out / "distribution_dfe4_stats.dat");
  ASSERT_EQ(histogram.size(), 3u);  // Wide, Narrow, Learner
  ASSERT_EQ(summary.size(), 1u);
  ASSERT_EQ(summary[0].size(), 3u);
  const std::vector<std::string> labels = {"Wide", "Narrow", "Learner"};
  for (std::size_t k = 0; k < labels.size(); ++k) {
    std::vector<double> improvements;
    std::size_t excluded = 0;
    for (int repetition = 1; repetition <= kRepetitions; ++repetition) {
      for (const store::WindowRecord& w : store.WindowResults(CellRunIds(store).at({labels[k], repetition}))) {
        if (w.improvement_percent) {
          improvements.push_back(*w.improvement_percent);
        } else {
          ++excluded;
        }
      }
    }
    ASSERT_EQ(improvements.size() + excluded, kWindowsPerTrial * kRepetitions) << labels[k];
    std::size_t counted = 0;
    for (const std::vector<std::string>& bin : histogram[k]) counted += std::stoul(bin[3]);
    EXPECT_EQ(counted, improvements.size()) << labels[k];
    std::size_t in_tail = 0;
    for (const std::vector<std::string>& bin : histogram[k]) in_tail += std::stoul(bin[5]);
    const double var = stats::LowerTailVar(improvements, 0.1);
    EXPECT_EQ(in_tail, std::count_if(improvements.begin(), improvements.end(), [&](double x) { return x <= var; }))
        << labels[k];
    EXPECT_EQ(histogram[k].size(), 30u) << labels[k] << ": the default bin count";

    const std::vector<std::string>& line = summary[0][k];
    EXPECT_EQ(std::stoul(line[1]), improvements.size());
    EXPECT_EQ(Number(line[2]), stats::Mean(improvements)) << labels[k];
    EXPECT_EQ(Number(line[3]), stats::LowerTailVar(improvements, 0.1)) << labels[k];
    EXPECT_EQ(Number(line[4]), stats::LowerTailCvar(improvements, 0.1)) << labels[k];
    EXPECT_EQ(std::stoul(line[6]), excluded);
    EXPECT_NE(line[7].find(labels[k]), std::string::npos);
  }
  // The shaded tail and the CVaR line of the script are those numbers.
  const std::string script = Slurp(out / "distribution_dfe4.gp");
  EXPECT_NE(script.find(fmt::format("to first {}, graph 1", summary[0][0][3])), std::string::npos);
  EXPECT_NE(script.find(fmt::format("from first {0}, graph 0 to first {0}, graph 1 nohead lc rgb \"#B03A2E\"",
                                    summary[0][0][4])),
            std::string::npos);
}

TEST_F(ReportPlotsTest, EyePanelsReproduceTheStoredAreasOfTheMedianWindow) {
  const fs::path out = *root_ / "data-only-eye";
  WithoutGnuplot(out);
  const store::Store store = OpenRun();
  // The window of median raw area among the first series' (Wide's) first trial.
  std::vector<store::WindowRecord> windows = store.WindowResults(CellRunIds(store).at({"Wide", 1}));
  std::sort(windows.begin(), windows.end(),
            [](const auto& a, const auto& b) { return a.raw_area_mv_ps < b.raw_area_mv_ps; });
  const store::WindowRecord& median = windows[(windows.size() - 1) / 2];
  EXPECT_NE(Slurp(out / "eye_dfe4.gp").find(fmt::format("window at sample {} ", median.offset)), std::string::npos);

  const std::vector<std::vector<std::string>> panels = Blocks(out / "eye_dfe4_panels.dat").at(0);
  ASSERT_EQ(panels.size(), 4u);  // raw, Wide, Narrow, Learner
  EXPECT_EQ(Number(panels[0][2]), median.raw_area_mv_ps) << "raw area, recomputed";
  EXPECT_EQ(Number(panels[0][3]), median.raw_area_mv_ps) << "raw area, stored";
  for (std::size_t k = 1; k < panels.size(); ++k) {
    EXPECT_EQ(panels[k][1], "1") << "the first repetition's answer";
    EXPECT_EQ(Number(panels[k][2]), Number(panels[k][3])) << panels[k][8] << ": equalized again, the stored area";
  }
  EXPECT_NE(Number(panels[1][2]), Number(panels[2][2])) << "two methods, two answers";
  // Each panel's density: 250 cell times over two UIs, then 160 rows of a voltage and 250 counts.
  const std::vector<std::vector<std::vector<std::string>>> matrix = Blocks(out / "eye_dfe4_0.dat");
  ASSERT_EQ(matrix.size(), 1u);
  ASSERT_EQ(matrix[0].size(), 1u + 160u);
  ASSERT_EQ(matrix[0][0].size(), 1u + 250u);
  EXPECT_EQ(matrix[0][0][0], "250");
  EXPECT_DOUBLE_EQ(Number(matrix[0][0][1]), -156.25 + 0.625);
  EXPECT_DOUBLE_EQ(Number(matrix[0][0][250]), 156.25 - 0.625);
  std::size_t hits = 0;
  for (std::size_t row = 1; row < matrix[0].size(); ++row) {
    ASSERT_EQ(matrix[0][row].size(), 251u);
    for (std::size_t cell = 1; cell < 251; ++cell)
      if (matrix[0][row][cell] != "NaN") hits += std::stoul(matrix[0][row][cell]);
  }
  EXPECT_GT(hits, 3 * 10000u) << "every segment walks at least one cell in each of its three copies that are in view";
}

TEST_F(ReportPlotsTest, ParametersAreMeansPerUnitAndCurvesAreOverSeeds) {
  const fs::path out = *root_ / "data-only-params";
  WithoutGnuplot(out);
  const store::Store store = OpenRun();
  const std::vector<std::vector<std::vector<std::string>>> params = Blocks(out / "params_dfe4.dat");
  ASSERT_EQ(params.size(), 3u);
  const std::vector<std::string> labels = {"Wide", "Narrow", "Learner"};
  for (std::size_t k = 0; k < labels.size(); ++k) {
    ASSERT_EQ(params[k].size(), 1u) << "one test unit";
    const std::vector<std::string>& row = params[k][0];
    ASSERT_EQ(row.size(), 3u + 2 * 4);
    EXPECT_EQ(row[0], "2");
    EXPECT_EQ(std::stoul(row[2]), kWindowsPerTrial * kRepetitions);
    for (std::size_t p = 0; p < 4; ++p) {
      std::vector<double> values;
      for (int repetition = 1; repetition <= kRepetitions; ++repetition)
        for (const store::WindowRecord& w : store.WindowResults(CellRunIds(store).at({labels[k], repetition})))
          values.push_back(w.params[p]);
      EXPECT_NEAR(Number(row[3 + 2 * p]), stats::Mean(values), 1e-12) << labels[k] << " t" << p + 1;
      EXPECT_NEAR(Number(row[4 + 2 * p]), stats::SampleStd(values), 1e-12) << labels[k] << " t" << p + 1;
    }
  }
  // Narrow searches within 0.08 of 0.55: its every mean lies there, Wide's need not.
  for (std::size_t p = 0; p < 4; ++p) EXPECT_NEAR(Number(params[1][0][3 + 2 * p]), 0.55, 0.08);

  // The training curves: only the learner's (the search rows' best-so-far traces are the
  // fixed-budget figure's). Each line: the mean, min and max over the series' two trials.
  const std::vector<std::vector<std::vector<std::string>>> curves = Blocks(out / "convergence_dfe4.dat");
  ASSERT_EQ(curves.size(), 1u);
  std::vector<store::CurvePoint> first, second;
  for (const store::CurvePoint& p : store.TrainingCurve(CellRunIds(store).at({"Learner", 1})))
    if (p.metric == "episode_return") first.push_back(p);
  for (const store::CurvePoint& p : store.TrainingCurve(CellRunIds(store).at({"Learner", 2})))
    if (p.metric == "episode_return") second.push_back(p);
  ASSERT_EQ(curves[0].size(), first.size());
  ASSERT_EQ(curves[0].size(), second.size());
  for (std::size_t i = 0; i < curves[0].size(); ++i) {
    const std::vector<std::string>& row = curves[0][i];
    EXPECT_EQ(row[0], std::to_string(i));
    EXPECT_DOUBLE_EQ(Number(row[1]), (first[i].value + second[i].value) / 2);
    EXPECT_EQ(Number(row[2]), std::min(first[i].value, second[i].value));
    EXPECT_EQ(Number(row[3]), std::max(first[i].value, second[i].value));
    EXPECT_EQ(row[4], "2");
  }

  // The fixed-budget curves: per row, at its last evaluation, the median over its windows and seeds
  // of the improvement of the best point of each window's stored trace.
  const std::vector<std::vector<std::vector<std::string>>> budget = Blocks(out / "fixed_budget_dfe4.dat");
  ASSERT_EQ(budget.size(), labels.size());
  for (std::size_t k = 0; k < labels.size(); ++k) {
    std::vector<double> finals;
    for (int repetition = 1; repetition <= kRepetitions; ++repetition)
      for (const store::WindowRecord& w : store.WindowResults(CellRunIds(store).at({labels[k], repetition})))
        finals.push_back(*eye::ImprovementPercent(w.raw_area_mv_ps, w.best_so_far.back().best_area_mv_ps));
    std::sort(finals.begin(), finals.end());
    ASSERT_EQ(finals.size(), 6u);
    const std::vector<std::string>& last = budget[k].back();
    EXPECT_EQ(last[0], "16") << labels[k] << ": the line ends at the budget";
    EXPECT_NEAR(Number(last[1]), (finals[2] + finals[3]) / 2, 1e-12) << labels[k];
    EXPECT_NEAR(Number(last[2]), finals[1] + 0.25 * (finals[2] - finals[1]), 1e-12) << labels[k];
    EXPECT_EQ(last[4], "6");
    for (std::size_t i = 1; i < budget[k].size(); ++i)
      EXPECT_GE(Number(budget[k][i][1]), Number(budget[k][i - 1][1])) << "a median of bests so far never falls";
  }
}

TEST_F(ReportPlotsTest, TheSameStoreGivesByteIdenticalDataAndScripts) {
  const ReportPlots a = WithoutGnuplot(*root_ / "same-a");
  const ReportPlots b = WithoutGnuplot(*root_ / "same-b");
  const std::set<std::string> files = FilesIn(*root_ / "same-a");
  EXPECT_EQ(files, FilesIn(*root_ / "same-b"));
  EXPECT_GE(files.size(), 4u + 4u + 1u);  // scripts, data, index
  for (const std::string& file : files)
    EXPECT_EQ(Slurp(*root_ / "same-a" / file), Slurp(*root_ / "same-b" / file)) << file;
}

TEST_F(ReportPlotsTest, MissingGnuplotSkipsEveryFigureAndLeavesNoPicture) {
  const fs::path out = *root_ / "no-gnuplot";
  // Pictures of an earlier report would be stale once their data is rewritten.
  fs::create_directories(out);
  std::ofstream(out / "eye_dfe4.png") << "stale";
  const ReportPlots plots = WithoutGnuplot(out);
  EXPECT_TRUE(plots.plots.empty());
  ASSERT_EQ(plots.skipped.size(), 7u);
  for (const SkippedPlot& skipped : plots.skipped) EXPECT_NE(skipped.reason.find("no-such-gnuplot"), std::string::npos);
  for (const std::string& file : FilesIn(out)) {
    EXPECT_NE(fs::path(file).extension(), ".png") << file;
    EXPECT_NE(fs::path(file).extension(), ".svg") << file;
  }
  EXPECT_TRUE(fs::exists(out / "distribution_dfe4.gp"));
  EXPECT_TRUE(fs::exists(out / "distribution_dfe4.dat"));
  const std::string index = Slurp(out / "index.md");
  EXPECT_EQ(index.find(".png)"), std::string::npos) << "no picture is linked";
  EXPECT_NE(index.find("- `eye_dfe4`: "), std::string::npos);

  // Looked up on a PATH without it.
  const std::string saved_path = std::getenv("PATH");
  setenv("PATH", (*root_ / "empty-bin").c_str(), 1);
  const ReportPlots on_path = WriteReportPlots(OpenRun(), *root_ / "no-gnuplot-on-path");
  setenv("PATH", saved_path.c_str(), 1);
  ASSERT_FALSE(on_path.skipped.empty());
  EXPECT_NE(on_path.skipped.front().reason.find("gnuplot not found on PATH"), std::string::npos);
}

// A stand-in gnuplot: a shell script with `body`, arguments as the real one gets them
// (-e "cd ...; output_stem = ..." NAME.gp).
fs::path FakeGnuplot(const fs::path& dir, const std::string& body) {
  const fs::path program = dir / "fake-gnuplot";
  std::ofstream(program) << "#!/bin/sh\n" << body;
  fs::permissions(program, fs::perms::owner_all);
  return program;
}

TEST_F(ReportPlotsTest, FailingOrHangingGnuplotIsReportedWithNothingHalfWritten) {
  const fs::path bin = *root_ / "fake-bin";
  fs::create_directories(bin);
  // Starts both pictures (and leaves a final one as a crashed earlier run might), then fails.
  ReportPlotOptions failing;
  failing.gnuplot = FakeGnuplot(bin, R"(dir=$(dirname "$3"); name=$(basename "$3" .gp)
printf '\211PNG' > "$dir/.$name.partial.png"
printf 'half' > "$dir/$name.svg"
echo "\"$name.gp\" line 7: undefined variable: oops" >&2
exit 1
)");
  const fs::path out = *root_ / "failing";
  const ReportPlots plots = WriteReportPlots(OpenRun(), out, failing);
  EXPECT_TRUE(plots.plots.empty());
  ASSERT_EQ(plots.skipped.size(), 7u);
  EXPECT_EQ(plots.skipped[0].reason, "gnuplot exit status 1: \"eye_dfe4.gp\" line 7: undefined variable: oops");
  for (const std::string& file : FilesIn(out)) {
    EXPECT_NE(fs::path(file).extension(), ".png") << file;
    EXPECT_NE(fs::path(file).extension(), ".svg") << file;
    EXPECT_NE(fs::path(file).extension(), ".log") << file;
  }

  ReportPlotOptions hanging;
  hanging.gnuplot = FakeGnuplot(bin, "exec sleep 30\n");
  hanging.gnuplot_timeout_s = 0.3;
  const ReportPlots timed_out = WriteReportPlots(OpenRun(), *root_ / "hanging", hanging);
  ASSERT_EQ(timed_out.skipped.size(), 7u);
  EXPECT_EQ(timed_out.skipped[0].reason, "gnuplot timed out after 0.3 s");
}

TEST_F(ReportPlotsTest, AGoneDatasetSkipsOnlyTheEyes) {
  WriteTinyRun(*root_ / "moved", (*root_ / "gone").string());
  const ReportPlots plots = WriteReportPlots(OpenRun("moved"), *root_ / "moved" / "plots", [] {
    ReportPlotOptions options;
    options.gnuplot = "/no/such/gnuplot";
    return options;
  }());
  ASSERT_EQ(plots.skipped.size(), 7u);
  EXPECT_EQ(plots.skipped[0].name, "eye_dfe4");
  EXPECT_NE(plots.skipped[0].reason.find("gone"), std::string::npos) << plots.skipped[0].reason;
  EXPECT_NE(plots.skipped[0].reason.find("the eye figures need the dataset the run used"), std::string::npos);
  EXPECT_FALSE(fs::exists(*root_ / "moved" / "plots" / "eye_dfe4.gp"));
  EXPECT_TRUE(fs::exists(*root_ / "moved" / "plots" / "distribution_dfe4.dat"));

  // Given explicitly, the dataset draws the eyes again.
  ReportPlotOptions given;
  given.gnuplot = "/no/such/gnuplot";
  given.dataset = TinyDataset().dir();
  WriteReportPlots(OpenRun("moved"), *root_ / "moved" / "plots", given);
  EXPECT_TRUE(fs::exists(*root_ / "moved" / "plots" / "eye_dfe4.gp"));
}

TEST_F(ReportPlotsTest, BadInputIsAnInputError) {
  ReportPlotOptions bad_alpha;
  bad_alpha.tail_alpha = 0.0;
  EXPECT_THROW(WriteReportPlots(OpenRun(), *root_ / "bad", bad_alpha), InputError);
  ReportPlotOptions bad_bins;
  bad_bins.histogram_bins = 0;
  EXPECT_THROW(WriteReportPlots(OpenRun(), *root_ / "bad", bad_bins), InputError);
  ReportPlotOptions no_dataset;
  no_dataset.dataset = *root_ / "nowhere";
  try {
    WriteReportPlots(OpenRun(), *root_ / "bad", no_dataset);
    ADD_FAILURE() << "a dataset option naming nothing must throw";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("nowhere"), std::string::npos) << error.what();
  }
  { store::Store empty = store::Store::Open(*root_ / "empty.db", store::OpenMode::kReadWrite); }
  EXPECT_THROW(WriteReportPlots(store::Store::Open(*root_ / "empty.db", store::OpenMode::kReadOnly), *root_ / "bad"),
               InputError);
  std::ofstream(*root_ / "a_file") << "x";
  EXPECT_THROW(WriteReportPlots(OpenRun(), *root_ / "a_file" / "plots", ReportPlotOptions{}), InputError);
}

}  // namespace
}  // namespace eqbench::plots
