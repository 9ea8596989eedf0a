// eqbench export --format iohprofiler on a real tiny run (the random and grid plugins), read back
// the way IOHanalyzer's data-format page describes the files, and checked against the store; and
// the anytime table of eqbench report against the same traces.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "../cli_run.hpp"
#include "../runner/tiny_dataset.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/store/store.hpp"
#include "tiny_experiment.hpp"

namespace eqbench::report {
namespace {

namespace fs = std::filesystem;
using eqbench::testing::CliResult;
using eqbench::testing::Slurp;

// One run of an .info block: "instance:evaluations|best f(x)".
struct InfoRun {
  int instance = 0;
  long evaluations = 0;
  double final_value = 0.0;
};

struct InfoBlock {
  std::map<std::string, std::string> header;  // name -> value, quotes removed
  std::string comment;
  fs::path datafile;
  std::vector<InfoRun> runs;
};

std::string Trim(const std::string& text) {
  const std::size_t first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(" \t") - first + 1);
}

// Splits at commas outside quotes (R's read.csv with quote = c("\"", "'")).
std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields(1);
  char quote = 0;
  for (char c : line) {
    if (quote != 0) {
      if (c == quote) quote = 0;
      fields.back() += c;
    } else if (c == '\'' || c == '"') {
      quote = c;
      fields.back() += c;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

// The .info file as the format describes it: blocks of three lines.
std::vector<InfoBlock> ReadInfo(const fs::path& file) {
  std::ifstream in(file);
  std::vector<InfoBlock> blocks;
  std::string first, second, third;
  while (std::getline(in, first)) {
    EXPECT_TRUE(std::getline(in, second) && std::getline(in, third)) << file << ": a block has three lines";
    InfoBlock block;
    for (const std::string& field : SplitFields(first)) {
      const std::size_t eq = field.find('=');
      EXPECT_NE(eq, std::string::npos) << "name = value: " << field;
      std::string value = Trim(field.substr(eq + 1));
      std::erase(value, '\'');
      block.header[Trim(field.substr(0, eq))] = value;
    }
    EXPECT_EQ(second.rfind('%', 0), 0u) << "the second line starts with %";
    block.comment = second;
    std::vector<std::string> record;
    std::stringstream parts(third);
    for (std::string part; std::getline(parts, part, ',');) record.push_back(Trim(part));
    EXPECT_GE(record.size(), 2u);
    block.datafile = file.parent_path() / record.at(0);
    const std::regex entry(R"((\d+):(\d+)\|(\S+))");
    for (std::size_t i = 1; i < record.size(); ++i) {
      std::smatch m;
      EXPECT_TRUE(std::regex_match(record[i], m, entry)) << record[i];
      block.runs.push_back({std::stoi(m[1]), std::stol(m[2]), std::stod(m[3])});
    }
    blocks.push_back(std::move(block));
  }
  return blocks;
}

// One run of a .dat file: (evaluation, best-so-far f(x)) per line.
using DatRun = std::vector<std::pair<long, double>>;

std::vector<DatRun> ReadDat(const fs::path& file) {
  std::ifstream in(file);
  std::vector<DatRun> runs;
  const std::string header =
      "\"function evaluation\" \"current f(x)\" \"best-so-far f(x)\" \"current af(x)+b\" \"best af(x)+b\"";
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("\"function evaluation\"", 0) == 0) {
      EXPECT_EQ(line, header) << "the separation line names the five columns";
      runs.emplace_back();
      continue;
    }
    EXPECT_FALSE(runs.empty()) << "data before the first separation line";
    std::stringstream fields(line);
    long evaluation = 0;
    double current = 0, best = 0, current_t = 0, best_t = 0;
    const bool five = static_cast<bool>(fields >> evaluation >> current >> best >> current_t >> best_t);
    EXPECT_TRUE(five) << "five numbers: " << line;
    if (!five) continue;
    std::string extra;
    EXPECT_FALSE(fields >> extra) << "no sixth column (it would be read as a parameter): " << line;
    EXPECT_EQ(std::count(line.begin(), line.end(), ' '), 4) << "single spaces: " << line;
    runs.back().emplace_back(evaluation, best);
  }
  return runs;
}

class ExportCliTest : public TinyRunTest {
 protected:
  static void SetUpTestSuite() { RunTinyExperiment("eqbench-export-cli"); }
  static void TearDownTestSuite() { RemoveFolder(); }
  static store::Store Store() { return store::Store::Open(*dir_ / "run" / "results.db", store::OpenMode::kReadOnly); }
};

TEST_F(ExportCliTest, IohProfilerFilesReadAsTheFormatDescribesAndHoldTheStoredTraces) {
  const CliResult exported = Cli("export " + Path("run") + " --format iohprofiler --out " + Path("ioh"));
  ASSERT_EQ(exported.status, 0) << exported.err;
  const fs::path out = *dir_ / "ioh";
  ASSERT_TRUE(fs::is_regular_file(out / "eqbench-export.md"));
  // The index lists each function's instances as "1: <offset>, 2: <offset>" (no separator first).
  const std::string index = eqbench::testing::Slurp(out / "eqbench-export.md");
  EXPECT_TRUE(std::regex_search(index, std::regex(R"(\| 1: [0-9]+, 2: [0-9]+ \|)"))) << index;
  EXPECT_EQ(index.find("| , "), std::string::npos) << index;

  // Nothing IOHanalyzer would take for another format (it scans for .csv and .txt) or index (.json).
  std::vector<fs::path> infos;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    EXPECT_FALSE(std::regex_search(name, std::regex(".csv|.txt|\\.json$"))) << name;
    if (entry.path().extension() == ".info") infos.push_back(entry.path());
  }
  // Two algorithms (the splits score different units, so no split in the names) x two functions
  // (dfe4 on units 1 and 2), one .info file each.
  ASSERT_EQ(infos.size(), 4u);

  // The stored traces, by (method, unit): improvements per window and seed.
  std::map<std::pair<std::string, int>, std::vector<std::pair<long, double>>> finals;
  const store::Store store = Store();
  for (const store::TrialRecord& trial : store.Trials())
    for (const store::WindowRecord& w : store.WindowResults(trial.run_id)) {
      ASSERT_FALSE(w.best_so_far.empty());
      finals[{trial.method_label, w.unit}].emplace_back(
          w.evaluations, *eye::ImprovementPercent(w.raw_area_mv_ps, w.best_so_far.back().best_area_mv_ps));
    }

  std::size_t runs = 0;
  std::map<std::string, int> functions;  // funcName -> funcId
  for (const fs::path& info : infos) {
    SCOPED_TRACE(info.string());
    const std::vector<InfoBlock> blocks = ReadInfo(info);
    ASSERT_EQ(blocks.size(), 1u) << "one function and dimension per file";
    for (const InfoBlock& block : blocks) {
      for (const char* mandatory : {"funcId", "DIM", "algId"})
        EXPECT_TRUE(block.header.contains(mandatory)) << mandatory;
      EXPECT_EQ(block.header.at("DIM"), "4");
      EXPECT_EQ(block.header.at("maximization"), "T");
      const std::string algorithm = block.header.at("algId");
      EXPECT_TRUE(algorithm == "Random" || algorithm == "Grid") << algorithm;
      const std::string name = block.header.at("funcName");
      const int unit = name == "dfe4 unit 1" ? 1 : 2;
      const auto [known, added] = functions.emplace(name, std::stoi(block.header.at("funcId")));
      EXPECT_EQ(known->second, std::stoi(block.header.at("funcId"))) << "a function keeps its id across algorithms";
      const std::vector<DatRun> dat = ReadDat(block.datafile);
      ASSERT_EQ(dat.size(), block.runs.size()) << "one block of lines per run, in the .info's order";
      std::vector<std::pair<long, double>> expected = finals.at({algorithm, unit});
      std::vector<std::pair<long, double>> seen;
      std::map<int, int> runs_per_instance;
      for (std::size_t r = 0; r < dat.size(); ++r) {
        const InfoRun& meta = block.runs[r];
        ++runs_per_instance[meta.instance];
        ASSERT_FALSE(dat[r].empty());
        EXPECT_EQ(dat[r].back().first, meta.evaluations) << "a run ends with its last evaluation";
        EXPECT_EQ(dat[r].back().second, meta.final_value);
        for (std::size_t i = 1; i < dat[r].size(); ++i) {
          EXPECT_GT(dat[r][i].first, dat[r][i - 1].first);
          EXPECT_GE(dat[r][i].second, dat[r][i - 1].second) << "best-so-far, maximized";
        }
        EXPECT_LE(meta.evaluations, 16);
        seen.emplace_back(meta.evaluations, meta.final_value);
      }
      EXPECT_EQ(runs_per_instance, (std::map<int, int>{{1, 2}, {2, 2}})) << "two windows, two seeds each";
      std::sort(expected.begin(), expected.end());
      std::sort(seen.begin(), seen.end());
      EXPECT_EQ(seen, expected);
      runs += dat.size();
    }
  }
  EXPECT_EQ(functions.size(), 2u);
  EXPECT_NE(exported.out.find(fmt::format("{} runs", runs)), std::string::npos) << exported.out;

  // Exporting again replaces the earlier export as a whole.
  std::ofstream(out / "random" / "stale.info") << "left by hand\n";
  ASSERT_EQ(Cli("export " + Path("run") + " --format iohprofiler --out " + Path("ioh")).status, 0);
  EXPECT_FALSE(fs::exists(out / "random" / "stale.info"));
  EXPECT_TRUE(fs::is_directory(out / "random" / "data_f1"));
  EXPECT_TRUE(fs::is_regular_file(out / "eqbench-export.md"));
}

TEST_F(ExportCliTest, BadInputIsOneLineAndWritesNothing) {
  eqbench::testing::ExpectOneLineUsageError(Cli("export " + Path("run") + " --format coco"), "--format coco",
                                            "--format");
  eqbench::testing::ExpectOneLineUsageError(Cli("export " + Path("tiny.toml") + " --format iohprofiler"), "a file",
                                            "tiny.toml");
  fs::create_directories(*dir_ / "taken");
  std::ofstream(*dir_ / "taken" / "notes.md") << "mine\n";
  eqbench::testing::ExpectOneLineUsageError(
      Cli("export " + Path("run") + " --format iohprofiler --out " + Path("taken")), "a folder of other files",
      "taken");
  EXPECT_EQ(Slurp(*dir_ / "taken" / "notes.md"), "mine\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(*dir_ / "taken"), fs::directory_iterator()), 1);
}

TEST_F(ExportCliTest, TheReportsAnytimeTableHoldsTheTracesQuartiles) {
  const CliResult report = Cli("report " + Path("run") + " --no-plots --format md,json");
  ASSERT_EQ(report.status, 0) << report.err;
  const nlohmann::json json = nlohmann::json::parse(Slurp(*dir_ / "run" / "tables" / "tiny.json"));
  const nlohmann::json& anytime = json.at("tables").at(0).at("anytime");
  EXPECT_EQ(anytime.at("budgets"), nlohmann::json({50, 200, 1000, 4000}));
  // Every budget is above the run's 16 evaluations: each row's value is the median of its final bests.
  std::map<std::string, std::vector<double>> finals;
  const store::Store store = Store();
  for (const store::TrialRecord& trial : store.Trials())
    for (const store::WindowRecord& w : store.WindowResults(trial.run_id))
      if (w.improvement_percent)
        finals[trial.method_label].push_back(
            *eye::ImprovementPercent(w.raw_area_mv_ps, w.best_so_far.back().best_area_mv_ps));
  ASSERT_EQ(anytime.at("rows").size(), 2u);
  for (const nlohmann::json& row : anytime.at("rows")) {
    std::vector<double> values = finals.at(row.at("method"));
    std::sort(values.begin(), values.end());
    ASSERT_EQ(values.size(), 8u);
    EXPECT_EQ(row.at("kind"), "search");
    EXPECT_EQ(row.at("evaluations"), 16);
    EXPECT_NEAR(row.at("at_budget").at(0).at("median").get<double>(), (values[3] + values[4]) / 2, 1e-12);
    EXPECT_NEAR(row.at("at_budget").at(3).at("q1").get<double>(), values[1] + 0.75 * (values[2] - values[1]), 1e-12);
  }
  const std::string markdown = Slurp(*dir_ / "run" / "tables" / "tiny.md");
  EXPECT_NE(markdown.find("Anytime: improvement at fixed budgets"), std::string::npos);
  EXPECT_NE(markdown.find("At 4,000 (%)"), std::string::npos);
  EXPECT_NE(markdown.find(" †"), std::string::npos) << "budgets above the row's own are marked";
}

}  // namespace
}  // namespace eqbench::report
