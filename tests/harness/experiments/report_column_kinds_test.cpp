// The registry of [report] column kinds against the docs that list them: docs/reports.md's table
// (kinds in order, headers, the curve each reads) and docs/experiments.md's list of kinds.
#include "eqbench/experiments/report_column_kinds.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "eqbench/experiments/experiment.hpp"

namespace eqbench::experiments {
namespace {

namespace fs = std::filesystem;

std::string ReadDoc(const std::string& name) {
  std::ifstream in(fs::path(EQBENCH_SOURCE_DIR) / "docs" / name);
  EXPECT_TRUE(in) << name;
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The names in backticks in `text`, in order.
std::vector<std::string> CodeSpans(const std::string& text) {
  static const std::regex span("`([^`]+)`");
  std::vector<std::string> names;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), span); it != std::sregex_iterator(); ++it)
    names.push_back((*it)[1]);
  return names;
}

std::vector<std::string> Split(const std::string& text, const std::string& separator) {
  std::vector<std::string> parts;
  std::size_t from = 0;
  for (std::size_t at; (at = text.find(separator, from)) != std::string::npos; from = at + separator.size())
    parts.push_back(text.substr(from, at - from));
  parts.push_back(text.substr(from));
  return parts;
}

TEST(ReportColumnKindsTest, KindsAreDistinctAndComplete) {
  std::set<std::string_view> seen;
  for (const ReportColumnKind& k : ReportColumnKindTable()) {
    EXPECT_TRUE(seen.insert(k.kind).second) << k.kind << " twice";
    EXPECT_FALSE(k.header.empty()) << k.kind;
    EXPECT_FALSE(k.definition.empty()) << k.kind;
    EXPECT_EQ(FindReportColumnKind(k.kind), &k);
  }
  EXPECT_EQ(FindReportColumnKind("worst50"), nullptr);
  EXPECT_EQ(ReportColumnKinds().size(), ReportColumnKindTable().size());
}

// Each row of the table: `kind`, ... | header, ... | computed from | definition. A kind that reads a
// training curve names it in backticks in "computed from"; one that does not names no curve there.
TEST(ReportColumnKindsTest, ReportsDocTableIsTheRegistry) {
  const std::string doc = ReadDoc("reports.md");
  const std::string heading = "| kind | header | computed from | definition |\n|---|---|---|---|\n";
  const std::size_t start = doc.find(heading);
  ASSERT_NE(start, std::string::npos) << "docs/reports.md: the column kinds' table";
  std::istringstream rows(doc.substr(start + heading.size()));
  std::vector<std::string> documented;
  for (std::string row; std::getline(rows, row) && row.starts_with("| ");) {
    const std::vector<std::string> cells = Split(row.substr(2, row.size() - 4), " | ");
    ASSERT_EQ(cells.size(), 4u) << row;
    const std::vector<std::string> kinds = CodeSpans(cells[0]), headers = Split(cells[1], ", ");
    ASSERT_EQ(kinds.size(), headers.size()) << row;
    for (std::size_t i = 0; i < kinds.size(); ++i) {
      documented.push_back(kinds[i]);
      const ReportColumnKind* kind = FindReportColumnKind(kinds[i]);
      if (kind == nullptr) continue;  // reported by the comparison of the lists below
      EXPECT_EQ(headers[i], kind->header) << row;
      if (kind->metric.empty())
        EXPECT_EQ(cells[2].find("curve"), std::string::npos) << kinds[i] << " reads no curve: " << row;
      else
        EXPECT_NE(cells[2].find("`" + std::string(kind->metric) + "`"), std::string::npos)
            << kinds[i] << " reads curve " << kind->metric << ": " << row;
    }
  }
  EXPECT_EQ(documented, ReportColumnKinds());
}

TEST(ReportColumnKindsTest, ExperimentsDocListsTheRegistry) {
  const std::string doc = ReadDoc("experiments.md");
  const std::size_t row = doc.find("| `columns` |");
  ASSERT_NE(row, std::string::npos) << "docs/experiments.md: [report] columns";
  const std::size_t open = doc.find("column kinds (", row), close = doc.find(')', open);
  ASSERT_LT(close, doc.find('\n', row)) << "the kinds are listed in the row of `columns`";
  EXPECT_EQ(CodeSpans(doc.substr(open, close - open)), ReportColumnKinds());
}

}  // namespace
}  // namespace eqbench::experiments
