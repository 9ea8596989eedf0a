// eqbench report on a real tiny run (the random and grid plugins on the runner tests' tiny
// dataset): the four files, their numbers against the store, byte-identical reruns, the LaTeX
// compiled where pdflatex exists, profiles kept apart, and one-line errors for bad input.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "../cli_run.hpp"
#include "../runner/tiny_dataset.hpp"
#include "eqbench/store/store.hpp"
#include "tiny_experiment.hpp"

namespace eqbench::report {
namespace {

namespace fs = std::filesystem;
using eqbench::testing::CliResult;
using eqbench::testing::Slurp;

class ReportCliTest : public TinyRunTest {
 protected:
  static void SetUpTestSuite() {
    RunTinyExperiment("eqbench-report-cli");
    if (::testing::Test::HasFatalFailure()) return;
    const CliResult report = Cli("report " + Path("run") + " --no-plots");
    ASSERT_EQ(report.status, 0) << report.err;
  }
  static void TearDownTestSuite() { RemoveFolder(); }
  static fs::path Tables() { return *dir_ / "run" / "tables"; }
};

TEST_F(ReportCliTest, WritesTheFourFormatsWithTheStoresNumbers) {
  for (const char* ext : {"md", "tex", "csv", "json"}) EXPECT_TRUE(fs::exists(Tables() / fmt::format("tiny.{}", ext)));
  EXPECT_TRUE(fs::exists(Tables() / "index.md"));
  const nlohmann::json json = nlohmann::json::parse(Slurp(Tables() / "tiny.json"));
  const nlohmann::json& rows = json.at("rows");
  ASSERT_EQ(rows.size(), 2u);

  // The mean and the time of each row straight from the store.
  const store::Store store = store::Store::Open(*dir_ / "run" / "results.db", store::OpenMode::kReadOnly);
  std::map<std::string, std::vector<double>> improvements;
  std::map<std::string, std::vector<double>> times;
  for (const store::TrialRecord& trial : store.Trials()) {
    ASSERT_EQ(trial.status, store::TrialStatus::kOk) << trial.error;
    for (const store::WindowRecord& w : store.WindowResults(trial.run_id)) {
      if (w.improvement_percent) improvements[trial.method_label].push_back(*w.improvement_percent);
      times[trial.method_label].push_back(w.time_us);
    }
  }
  for (const nlohmann::json& row : rows) {
    const std::string method = row.at("method");
    SCOPED_TRACE(method);
    const std::vector<double>& v = improvements.at(method);
    EXPECT_EQ(row.at("n_windows"), v.size());
    EXPECT_EQ(row.at("n_failed"), 0);
    EXPECT_EQ(row.at("n_units"), 2);
    EXPECT_EQ(row.at("n_seeds"), 2);
    double sum = 0.0;
    for (double x : v) sum += x;
    EXPECT_NEAR(row.at("mean").get<double>(), sum / static_cast<double>(v.size()), 1e-9);
    double time = 0.0;
    for (double t : times.at(method)) time += t;
    EXPECT_NEAR(row.at("time_us").get<double>(), time / static_cast<double>(times.at(method).size()), 1e-9);
    EXPECT_LE(row.at("worst10").get<double>(), row.at("mean").get<double>());
    EXPECT_TRUE(row.contains("std"));
  }
  EXPECT_EQ(rows[0].at("method"), "Random");
  EXPECT_EQ(rows[0].at("baseline"), true);
  EXPECT_DOUBLE_EQ(rows[1].at("reference").at("mean").get<double>(), 12.5);
  const std::string csv = Slurp(Tables() / "tiny.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);  // the header and two rows
}

TEST_F(ReportCliTest, TheMarkdownSaysTheTestsAreUnderpowered) {
  const std::string md = Slurp(Tables() / "tiny.md");
  EXPECT_NE(md.find("| **Random (baseline)** |"), std::string::npos) << md;
  EXPECT_NE(md.find("Underpowered: 2 DRAM units (fewer than 9)"), std::string::npos) << md;
  EXPECT_NE(md.find("smallest possible two-sided exact Wilcoxon p is 2/2^2 = 0.5"), std::string::npos) << md;
  EXPECT_NE(md.find("### Generalization: training units vs held-out units"), std::string::npos) << md;
  EXPECT_NE(md.find("(units 1); held-out: the others (units 2)"), std::string::npos) << md;
}

TEST_F(ReportCliTest, TheSameStoreGivesByteIdenticalFiles) {
  const CliResult again = Cli("report " + Path("run") + " --no-plots --out " + Path("again"));
  ASSERT_EQ(again.status, 0) << again.err;
  for (const char* ext : {"md", "tex", "csv", "json"}) {
    SCOPED_TRACE(ext);
    const std::string name = fmt::format("tiny.{}", ext);
    EXPECT_EQ(Slurp(*dir_ / "again" / name), Slurp(Tables() / name));
  }
}

TEST_F(ReportCliTest, FormatsCanBeChosen) {
  const CliResult r = Cli("report " + Path("run") + " --no-plots --format json,csv --out " + Path("some"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(*dir_ / "some" / "tiny.json"));
  EXPECT_TRUE(fs::exists(*dir_ / "some" / "tiny.csv"));
  EXPECT_FALSE(fs::exists(*dir_ / "some" / "tiny.md"));
  EXPECT_FALSE(fs::exists(*dir_ / "some" / "tiny.tex"));
}

TEST_F(ReportCliTest, TheLatexCompiles) {
  if (std::system("command -v pdflatex >/dev/null 2>&1") != 0) GTEST_SKIP() << "pdflatex is not installed";
  const fs::path build = *dir_ / "latex";
  fs::create_directories(build);
  fs::copy_file(Tables() / "tiny.tex", build / "tiny.tex", fs::copy_options::overwrite_existing);
  const CliResult r = eqbench::testing::RunCommand(
      fmt::format("cd '{}' && pdflatex -interaction=nonstopmode -halt-on-error tiny.tex", build.string()), build);
  EXPECT_EQ(r.status, 0) << r.out.substr(r.out.size() > 3000 ? r.out.size() - 3000 : 0);
  EXPECT_TRUE(fs::exists(build / "tiny.pdf"));
}

TEST_F(ReportCliTest, BadInputGetsOneLineErrors) {
  struct Case {
    std::string args;
    std::string expected;
  };
  fs::create_directories(*dir_ / "empty");
  for (const Case& c :
       {Case{"report " + Path("nowhere"), "not a folder"},
        Case{"report " + Path("empty"), "no results.db: not a run folder"},
        Case{"report " + Path("run") + " --format md,pdf", "--format: 'pdf' is not a format"},
        Case{"report " + Path("run") + " " + Path("run") + " --out " + Path("twice"), "holds experiment 'tiny' as"}}) {
    SCOPED_TRACE(c.args);
    const CliResult r = Cli(c.args);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

// Every file under `folder` with its bytes.
std::map<std::string, std::string> Snapshot(const fs::path& folder) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(folder))
    files[entry.path().lexically_relative(folder).string()] = entry.is_regular_file() ? Slurp(entry.path()) : "<dir>";
  return files;
}

TEST_F(ReportCliTest, AFailedReportLeavesTheFolderAsItWas) {
  const fs::path out = *dir_ / "atomic";
  ASSERT_EQ(Cli("report " + Path("run") + " --out " + out.string()).status, 0);
  std::ofstream(out / "notes.md") << "my notes\n";
  const std::map<std::string, std::string> before = Snapshot(out);
  ASSERT_TRUE(before.count("tiny-plots/index.md")) << "the plots folder is part of the report";
  // The first run folder's tables and figures are built, then the second one's store, which holds
  // no run, fails: nothing moves.
  fs::create_directories(*dir_ / "no-run");
  store::Store::Open(*dir_ / "no-run" / "results.db", store::OpenMode::kReadWrite);
  const CliResult midway = Cli("report " + Path("run") + " " + Path("no-run") + " --out " + out.string());
  eqbench::testing::ExpectOneLineUsageError(midway, "report run no-run", "holds no run");
  EXPECT_NE(midway.err.find("no-run"), std::string::npos) << midway.err;
  EXPECT_EQ(Snapshot(out), before);
  // A report into a folder that does not exist yet leaves none behind.
  const CliResult fresh = Cli("report " + Path("run") + " " + Path("no-run") + " --out " + Path("fresh/tables"));
  EXPECT_EQ(fresh.status, 2) << fresh.err;
  EXPECT_FALSE(fs::exists(*dir_ / "fresh"));
  EXPECT_EQ(Cli("report " + Path("nowhere-else")).status, 2);
  EXPECT_FALSE(fs::exists(*dir_ / "nowhere-else")) << "no DIR/tables made for a DIR that is not there";
  // An output folder that cannot be created: a file where its parent should be.
  std::ofstream(*dir_ / "a-file") << "x";
  const CliResult unwritable = Cli("report " + Path("run") + " --out " + Path("a-file/tables"));
  eqbench::testing::ExpectOneLineUsageError(unwritable, "report --out a-file/tables",
                                            "cannot create the output folder");
  EXPECT_EQ(Slurp(*dir_ / "a-file"), "x");
  // A report that succeeds replaces the files and leaves no staging folder.
  ASSERT_EQ(Cli("report " + Path("run") + " --no-plots --out " + out.string()).status, 0);
  for (const auto& entry : fs::directory_iterator(out))
    EXPECT_NE(entry.path().filename().string().rfind(".eqbench-report", 0), 0u) << entry.path();
}

TEST_F(ReportCliTest, IndexListsEveryTableInTheFolderAfterSeveralReports) {
  TinyExperiment("tiny-two").Write(*dir_ / "other.toml");
  ASSERT_EQ(Cli("run " + Path("other.toml") + " --out " + Path("other")).status, 0);
  const fs::path out = *dir_ / "shared";
  ASSERT_EQ(Cli("report " + Path("run") + " --no-plots --out " + out.string()).status, 0);
  std::ofstream(out / "notes.md") << "# notes: not a table\n";
  ASSERT_EQ(Cli("report " + Path("other") + " --no-plots --format md,json --out " + out.string()).status, 0);
  const std::string index = Slurp(out / "index.md");
  EXPECT_NE(index.find("## tiny-two\n\nTables: [md](tiny-two.md) [json](tiny-two.json)"), std::string::npos) << index;
  EXPECT_NE(index.find("## tiny\n\nTables (an earlier report): [md](tiny.md) [tex](tiny.tex) [csv](tiny.csv) "
                       "[json](tiny.json)"),
            std::string::npos)
      << index;
  EXPECT_EQ(index.find("notes"), std::string::npos) << index;
  // A report of fewer formats still lists the other formats an earlier report left.
  ASSERT_EQ(Cli("report " + Path("run") + " --no-plots --format csv --out " + out.string()).status, 0);
  const std::string again = Slurp(out / "index.md");
  EXPECT_NE(again.find("## tiny\n\nTables: [csv](tiny.csv)\n\nPlots: not drawn (--no-plots).\n\nTables of an "
                       "earlier report: [md](tiny.md) [tex](tiny.tex) [json](tiny.json)"),
            std::string::npos)
      << again;
  EXPECT_NE(again.find("## tiny-two\n\nTables (an earlier report): [md](tiny-two.md) [json](tiny-two.json)"),
            std::string::npos)
      << again;
}

TEST_F(ReportCliTest, ProfilesNeverShareARunFolderAndTheReportNamesIt) {
  TinyExperiment().Table("[profile.small]\nrepetitions = 1\n[profile.big]").Write(*dir_ / "profiled.toml");
  const CliResult small = Cli("run " + Path("profiled.toml") + " --profile small --out " + Path("profiled"));
  ASSERT_EQ(small.status, 0) << small.err;
  const CliResult big = Cli("run " + Path("profiled.toml") + " --profile big --out " + Path("profiled"));
  EXPECT_EQ(big.status, 2);
  EXPECT_NE(big.err.find("holds a run of this experiment with profile small, not profile big"), std::string::npos)
      << big.err;
  const CliResult none = Cli("run " + Path("profiled.toml") + " --out " + Path("other"));
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("defines profiles big, small: choose one"), std::string::npos) << none.err;
  const CliResult report = Cli("report " + Path("profiled") + " --no-plots --format json");
  ASSERT_EQ(report.status, 0) << report.err;
  const nlohmann::json json = nlohmann::json::parse(Slurp(*dir_ / "profiled" / "tables" / "tiny.json"));
  EXPECT_EQ(json.at("profile"), "small");
  EXPECT_EQ(json.at("rows")[0].at("n_seeds"), 1);
}

}  // namespace
}  // namespace eqbench::report
