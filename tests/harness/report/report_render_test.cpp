// The four renderers on a hand-built table model: every check names the exact text a wrong
// column, a swapped number or a lost row would change.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "eqbench/report/report.hpp"

namespace eqbench::report {
namespace {

Report HandBuilt() {
  Report report;
  report.experiment = "hand";
  report.description = "A hand-built table";
  report.profile = "quick";
  report.provenance = "Run started 2026-01-01 00:00 UTC on a test machine.";
  Table table;
  table.id = "hand-dfe4";
  table.title = "Performance comparison, 4-tap DFE";
  table.equalizer = "dfe4";
  table.objective = "eye";
  table.caption = "Caption: 100·(A_eq − A_raw)/A_raw at α = 0.1 & 50% of #1 ~ $x^2$ {braces} back\\slash";
  table.baseline = "Base";
  table.reference_source = "paper, Table I";

  MethodSummary base;
  base.label = "Base";
  base.plugin = "base_plugin";
  base.baseline = true;
  base.cells = 4;
  base.trials_ok = 4;
  base.n_windows = 64;
  base.n_units = 8;
  base.n_seeds = 2;
  base.mean = 37.126;
  base.worst10 = 33.75;
  base.std = 1.4234;
  base.time_us = 167.44;
  base.rel_time = 1.0;
  base.mean_ci = Interval{35.2, 39.04};
  base.worst10_ci = Interval{31.9, 35.7};
  base.rank = 1;
  base.rank_kept = 0.8734;
  base.reference = experiments::ReferenceValues{37.1, 33.8, 1.42, 167.4, 1.0};

  MethodSummary other;
  other.label = "Other|pipe";
  other.plugin = "other_plugin";
  other.cells = 4;
  other.trials_ok = 3;
  other.trials_failed = 1;
  other.n_windows = 48;
  other.n_excluded = 2;
  other.n_units = 8;
  other.n_seeds = 2;
  other.mean = 19.8049;
  other.worst10 = -15.3;
  other.std = 2.1212;
  other.time_us = 340.9;
  other.rel_time = 2.036;

  MethodSummary missing;
  missing.label = "Missing";
  missing.plugin = "m";
  missing.cells = 4;
  missing.cells_not_run = 4;
  missing.no_results_reason = "not run: plugin 'm' was not installed";
  missing.reference = experiments::ReferenceValues{26.1, 18.7, 3.45, 1177.5, 7.03};
  table.rows = {base, other, missing};

  Comparison c;
  c.label = "Other|pipe";
  c.n_pairs = 8;
  c.tested = true;
  c.mean_diff = -17.321;
  c.t = -4.234;
  c.df = 7;
  c.t_p = 0.0038;
  c.t_p_bonferroni = 0.0038;
  c.t_p_holm = 0.0038;
  c.w_statistic = 2;
  c.w_p = 0.0234;
  c.w_p_bonferroni = 0.0234;
  c.w_p_holm = 0.0234;
  c.w_method = "exact";
  c.d_z = -1.4969;
  TestBlock by_unit{Pairing::kUnit, 1, {c}, {"Underpowered: 8 DRAM units (fewer than 9)."}};
  Comparison untested;
  untested.label = "Other|pipe";
  untested.n_pairs = 1;
  untested.note = "not tested: 1 (unit, seed) pair in common with the baseline (at least 2 needed)";
  TestBlock by_seed{Pairing::kUnitSeed, 0, {untested}, {"nothing is tested."}};
  table.tests = {by_unit, by_seed};
  table.intervals_note = "Intervals note.";
  table.generalization = {{"Base", 48, 16, 38.5, 33.0, 5.5, 12.5, 2400.0},
                          {"Other|pipe", 0, 48, std::nullopt, 19.8, std::nullopt, std::nullopt}};
  table.generalization_note = "Generalization note.";
  table.footnotes = {"Without results: Missing (not run: plugin 'm' was not installed)."};
  report.tables = {table};
  return report;
}

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(ReportRenderTest, MarkdownColumnsAndNumbers) {
  const std::string md = RenderMarkdown(HandBuilt());
  EXPECT_EQ(md.rfind("# hand: comparison tables\n\nA hand-built table. Profile: quick. Run started", 0), 0u) << md;
  EXPECT_TRUE(Contains(md, "## Performance comparison, 4-tap DFE\n\nCaption: 100·(A_eq − A_raw)/A_raw")) << md;
  EXPECT_TRUE(Contains(md,
                       "\n| Method | Mean (%) | Worst-10% (%) | Std (%) | Time (µs) | Rel. time | Windows | Failed | "
                       "Ref. mean (%) | Ref. worst-10% (%) | Ref. std (%) | Ref. time (µs) | Ref. rel. time |\n"
                       "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n"))
      << md;
  EXPECT_TRUE(Contains(md,
                       "\n| **Base (baseline)** | **37.13** | **33.75** | **1.42** | **167.4** | **1.00×** | **64** | "
                       "**0** | **37.1** | **33.8** | **1.42** | **167.4** | **1.00×** |\n"))
      << md;
  EXPECT_TRUE(Contains(md, "\n| Other\\|pipe | 19.80 | -15.30 | 2.12 | 340.9 | 2.04× | 48 | 1 | — | — | — | — | — |\n"))
      << md;
  EXPECT_TRUE(Contains(md, "\n| Missing | — | — | — | — | — | 0 | 0 | 26.1 | 18.7 | 3.45 | 1177.5 | 7.03× |\n")) << md;
  EXPECT_TRUE(Contains(md, "- Without results: Missing (not run: plugin 'm' was not installed).\n")) << md;
  EXPECT_TRUE(Contains(md, "### Tests against the baseline (Base), paired by DRAM unit\n")) << md;
  EXPECT_TRUE(Contains(md,
                       "\n| Other\\|pipe | 8 | -17.32 | -4.23 | 0.0038 | 0.0038 | 0.0038 | 2 | 0.0234 | 0.0234 | "
                       "0.0234 | exact | -1.50 | t** |\n"))
      << md;
  EXPECT_TRUE(Contains(md, "- Underpowered: 8 DRAM units (fewer than 9).\n")) << md;
  EXPECT_TRUE(Contains(md, "### Tests against the baseline (Base), paired by (unit, seed)\n")) << md;
  EXPECT_TRUE(Contains(md, "\n| Other\\|pipe | 1 | — | — | — | — | — | — | — | — | — | — | — |  |\n")) << md;
  EXPECT_TRUE(Contains(md, "- Other|pipe: not tested: 1 (unit, seed) pair")) << md;
  EXPECT_TRUE(Contains(md, "\n| Base | 37.13 | [35.20, 39.04] | 33.75 | [31.90, 35.70] | 8 | 1 | 0.87 |\n")) << md;
  EXPECT_FALSE(Contains(md, "| Missing | 37")) << "a row without results has no interval";
  EXPECT_TRUE(Contains(
      md,
      "\n| Base | 38.50 | 48 | 33.00 | 16 | 5.50 | 12.5 | 2400 |\n| Other\\|pipe | — | 0 | 19.80 | 48 | — | — | — |\n"))
      << md;
}

TEST(ReportRenderTest, LatexIsAStandaloneBooktabsDocumentWithEscapedText) {
  const std::string tex = RenderLatex(HandBuilt());
  EXPECT_TRUE(Contains(tex, "\\documentclass{article}\n")) << tex;
  EXPECT_TRUE(Contains(tex, "\\usepackage{booktabs}\n")) << tex;
  EXPECT_EQ(tex.substr(tex.size() - 15), "\\end{document}\n");
  EXPECT_TRUE(Contains(tex,
                       "\\begin{tabular}{lrrrrrrrrrrrr}\n\\toprule\n"
                       "\\multicolumn{1}{c}{} & \\multicolumn{7}{c}{eqbench (this run)} & "
                       "\\multicolumn{5}{c}{reference: paper, Table I} \\\\\n"
                       "\\cmidrule(lr){2-8}\\cmidrule(lr){9-13}\n"
                       "Method & Mean (\\%) & Worst-10\\% (\\%) & Std (\\%) & Time (\\textmu{}s) & Rel. time & "
                       "Windows & Failed & Ref. mean (\\%)"))
      << tex;
  EXPECT_TRUE(Contains(tex,
                       "\\textbf{Base (baseline)} & \\textbf{37.13} & \\textbf{33.75} & \\textbf{1.42} & "
                       "\\textbf{167.4} & \\textbf{1.00$\\times$} & \\textbf{64} & \\textbf{0} & \\textbf{37.1}"))
      << tex;
  EXPECT_TRUE(Contains(tex,
                       "Other|pipe & 19.80 & -15.30 & 2.12 & 340.9 & 2.04$\\times$ & 48 & 1 & --- & --- & --- & "
                       "--- & --- \\\\\n"))
      << tex;
  // Every LaTeX special and the report's own Unicode characters are escaped.
  EXPECT_TRUE(Contains(tex,
                       "Caption: 100$\\cdot$(A\\_eq $-$ A\\_raw)/A\\_raw at $\\alpha$ = 0.1 \\& 50\\% of \\#1 "
                       "\\textasciitilde{} \\$x\\textasciicircum{}2\\$ \\{braces\\} back\\textbackslash{}slash"))
      << tex;
  EXPECT_TRUE(Contains(tex, "\\label{tab:hand-dfe4}")) << tex;
  EXPECT_TRUE(Contains(tex, "\\bottomrule\n\\end{tabular}}")) << tex;
  EXPECT_FALSE(Contains(tex, "µ")) << "pdflatex cannot typeset a raw µ";
  EXPECT_FALSE(Contains(tex, "—"));
}

TEST(ReportRenderTest, CsvHasOneLinePerRowAtFullPrecision) {
  const std::string csv = RenderCsv(HandBuilt());
  const std::string header =
      "table,equalizer,objective,method,plugin,baseline,mean,worst10,std,time_us,rel_time,n_windows,n_failed,"
      "n_excluded,n_units,n_seeds,cells,trials_ok,trials_incomplete,cells_not_run,mean_ci_low,mean_ci_high,"
      "worst10_ci_low,worst10_ci_high,rank,rank_kept,ref_mean,ref_worst10,ref_std,ref_time_us,ref_rel_time,"
      "no_results_reason,median_at_50,median_at_200,median_at_1000,median_at_4000\n";
  EXPECT_EQ(csv.rfind(header, 0), 0u) << csv;
  EXPECT_TRUE(Contains(csv,
                       "\nhand-dfe4,dfe4,eye,Base,base_plugin,1,37.126,33.75,1.4234,167.44,1,64,0,0,8,2,4,4,0,0,"
                       "35.2,39.04,31.9,35.7,1,0.8734,37.1,33.8,1.42,167.4,1,,,,,\n"))
      << csv;
  EXPECT_TRUE(Contains(csv,
                       "\nhand-dfe4,dfe4,eye,Other|pipe,other_plugin,0,19.8049,-15.3,2.1212,340.9,2.036,48,1,2,8,2,"
                       "4,3,0,0,,,,,,,,,,,,,,,,\n"))
      << csv;
  EXPECT_TRUE(Contains(csv,
                       "\nhand-dfe4,dfe4,eye,Missing,m,0,,,,,,0,0,0,0,0,4,0,0,4,,,,,,,26.1,18.7,3.45,1177.5,7.03,"
                       "not run: plugin 'm' was not installed,,,,\n"))
      << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
}

TEST(ReportRenderTest, JsonRowsAndTests) {
  const nlohmann::json j = nlohmann::json::parse(RenderJson(HandBuilt()));
  EXPECT_EQ(j.at("format"), "eqbench-report/1");
  EXPECT_EQ(j.at("profile"), "quick");
  const nlohmann::json& rows = j.at("rows");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].at("method"), "Base");
  EXPECT_EQ(rows[0].at("baseline"), true);
  EXPECT_DOUBLE_EQ(rows[0].at("mean").get<double>(), 37.126);
  EXPECT_DOUBLE_EQ(rows[0].at("worst10").get<double>(), 33.75);
  EXPECT_DOUBLE_EQ(rows[0].at("std").get<double>(), 1.4234);
  EXPECT_DOUBLE_EQ(rows[0].at("time_us").get<double>(), 167.44);
  EXPECT_EQ(rows[0].at("n_windows"), 64);
  EXPECT_EQ(rows[0].at("n_failed"), 0);
  EXPECT_DOUBLE_EQ(rows[0].at("reference").at("worst10").get<double>(), 33.8);
  EXPECT_DOUBLE_EQ(rows[0].at("mean_ci")[1].get<double>(), 39.04);
  EXPECT_EQ(rows[1].at("n_failed"), 1);
  EXPECT_EQ(rows[1].at("n_excluded"), 2);
  EXPECT_DOUBLE_EQ(rows[1].at("rel_time").get<double>(), 2.036);
  EXPECT_TRUE(rows[1].at("reference").is_null());
  EXPECT_TRUE(rows[2].at("mean").is_null());
  EXPECT_EQ(rows[2].at("no_results_reason"), "not run: plugin 'm' was not installed");
  const nlohmann::json& table = j.at("tables").at(0);
  EXPECT_EQ(table.at("baseline"), "Base");
  const nlohmann::json& test = table.at("tests").at(0);
  EXPECT_EQ(test.at("pairing"), "unit");
  EXPECT_EQ(test.at("comparisons"), 1);
  EXPECT_DOUBLE_EQ(test.at("rows")[0].at("t_test").at("t").get<double>(), -4.234);
  EXPECT_DOUBLE_EQ(test.at("rows")[0].at("wilcoxon").at("p").get<double>(), 0.0234);
  EXPECT_DOUBLE_EQ(test.at("rows")[0].at("cohens_dz").get<double>(), -1.4969);
  EXPECT_EQ(table.at("tests").at(1).at("rows")[0].at("tested"), false);
  EXPECT_DOUBLE_EQ(table.at("generalization")[0].at("gap").get<double>(), 5.5);
  EXPECT_TRUE(table.at("generalization")[1].at("gap").is_null());
  EXPECT_DOUBLE_EQ(table.at("generalization")[0].at("epochs_to_95").get<double>(), 12.5);
  EXPECT_TRUE(table.at("generalization")[1].at("epochs_to_95").is_null());
}

TEST(ReportRenderTest, FormatsParseTheirExtensions) {
  for (Format format : {Format::kMarkdown, Format::kLatex, Format::kCsv, Format::kJson})
    EXPECT_EQ(ParseFormat(ToString(format)), format);
  EXPECT_FALSE(ParseFormat("pdf"));
  EXPECT_FALSE(ParseFormat(""));
}

}  // namespace
}  // namespace eqbench::report
