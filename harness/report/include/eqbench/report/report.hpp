// The comparison tables of a stored run (eqbench report): one table model built from a store,
// rendered to Markdown, LaTeX (booktabs), CSV and JSON. Every column, test and convention is in
// docs/reports.md. The model holds numbers; the renderers only format them, so the four formats
// always show the same values, and the same store gives byte-identical files.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "eqbench/experiments/experiment.hpp"
#include "eqbench/report/deployment.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::report {

// The conventions of the paper's Tables I and II and of its significance tests.
inline constexpr double kTailAlpha = 0.1;        // Worst-10%: lower-tail CVaR at alpha = 0.1
inline constexpr double kSignificance = 0.01;    // the paper's level ("paired t-tests at alpha = 0.01")
inline constexpr std::size_t kPoweredPairs = 9;  // fewer pairs than this: the tests are called underpowered
inline constexpr double kConfidence = 0.95;      // bootstrap confidence intervals

struct Interval {
  double low = 0.0;
  double high = 0.0;
};

// One method row of a table: what was run, and the per-window improvements behind it.
struct MethodSummary {
  std::string label;  // the experiment's row label ("PSO", "NLopt/DIRECT-L")
  std::string plugin;
  std::string objective;  // what the row optimized against
  bool baseline = false;  // the row the others are tested against
  std::size_t cells = 0;  // cells of the run matrix for this row and table
  std::size_t trials_ok = 0;
  std::size_t trials_failed = 0;      // their windows are left out
  std::size_t trials_incomplete = 0;  // started, not finished (interrupted); left out
  std::size_t cells_not_run = 0;      // no trial stored (missing plugin, other shard, not yet run)
  std::string no_results_reason;      // why the row has no windows; empty when it has some
  std::size_t n_windows = 0;          // scored windows of the ok trials (with an improvement)
  std::size_t n_excluded = 0;         // windows of ok trials below the raw-area floor (no improvement)
  std::size_t n_units = 0;            // distinct units among the scored windows
  std::size_t n_seeds = 0;            // distinct repetitions among the ok trials
  std::optional<double> mean;         // %, over every scored window
  std::optional<double> worst10;      // %, lower-tail CVaR at kTailAlpha of the same windows
  std::optional<double> std;          // %, sample SD (ddof 1) of the same windows
  std::optional<double> time_us;      // mean optimization time per window (every window of the ok trials)
  std::optional<double> rel_time;     // time_us / the baseline's time_us
  std::optional<Interval> mean_ci;    // bootstrap over units (percentile)
  std::optional<Interval> worst10_ci;
  std::optional<int> rank;          // by Mean among the rows with results (1 = best; ties share)
  std::optional<double> rank_kept;  // bootstrap probability (units and seeds resampled) of keeping it
  std::optional<experiments::ReferenceValues> reference;  // published values for this row, if any
  std::vector<std::optional<double>> column_values;       // parallel to Table::columns ([report] columns)

  bool has_results() const { return n_windows > 0; }
};

// How the per-window improvements are reduced to pairs for the tests.
enum class Pairing {
  kUnit,      // one value per DRAM unit: the mean over its windows and seeds (the paper's tests)
  kUnitSeed,  // one value per (unit, repetition)
};
// "unit", "unit-seed".
std::string_view ToString(Pairing pairing);

// One row tested against the baseline (differences row minus baseline, in percentage points).
struct Comparison {
  std::string label;
  std::size_t n_pairs = 0;
  bool tested = false;  // false: fewer than 2 pairs; `note` says so
  std::string note;     // why not tested, or a degenerate test (every difference equal)
  double mean_diff = 0.0;
  double t = 0.0;
  double df = 0.0;
  double t_p = 1.0;  // two-sided
  double t_p_bonferroni = 1.0;
  double t_p_holm = 1.0;
  double w_statistic = 0.0;  // min(R+, R-)
  double w_p = 1.0;          // two-sided
  double w_p_bonferroni = 1.0;
  double w_p_holm = 1.0;
  std::string w_method;  // exact, permutation or approx (scipy 1.15's auto rule)
  double d_z = 0.0;      // Cohen's d_z = mean(d) / sd(d)
};

// The tests of every row with results against the baseline, under one pairing.
struct TestBlock {
  Pairing pairing = Pairing::kUnit;
  std::size_t comparisons = 0;     // m: the tested comparisons, for Bonferroni and Holm
  std::vector<Comparison> rows;    // table order, baseline left out
  std::vector<std::string> notes;  // power, attainable Wilcoxon p, the Bonferroni threshold
};

// A row's mean on the units it was fitted on (in-sample) and on the others (held-out).
struct GeneralizationRow {
  std::string label;
  std::size_t n_train_windows = 0;
  std::size_t n_heldout_windows = 0;
  std::optional<double> train_mean;
  std::optional<double> heldout_mean;
  std::optional<double> gap;               // train_mean - heldout_mean, percentage points
  std::optional<double> epochs_to_95;      // learning rows: mean over trials (docs/reports.md, "epochs_to_95")
  std::optional<double> training_windows;  // learning rows: distinct training windows the Fit drew, mean over trials
};

// The anytime view of a table (docs/reports.md, "Anytime analysis"): from every scored window's
// stored best-so-far trace, the improvement a row had reached after a given number of objective
// evaluations, and when it reached targets set per window from the best area any row of the table
// found for that window. A "run" is one scored window of one ok trial (a window and a seed).
inline constexpr std::array<std::int64_t, 4> kAnytimeBudgets = {50, 200, 1000, 4000};
// Targets: these fractions of the window's best-known improvement (best area minus raw area).
inline constexpr std::array<double, 6> kAnytimeTargets = {0.5, 0.75, 0.9, 0.95, 0.99, 1.0};
// The data profiles' tolerances tau (Moré and Wild 2009): solved at 1 - tau of the best-known improvement.
inline constexpr std::array<double, 2> kDataProfileTolerances = {0.1, 0.01};

struct Quartiles {
  double q1 = 0.0, median = 0.0, q3 = 0.0;  // linear interpolation between order statistics
  double mean = 0.0;
  std::size_t n = 0;  // runs with a value
};

enum class AnytimeKind {
  kSearch,    // optimizes each window: its trace gives the improvement after every evaluation
  kLearning,  // fitted on training units: answers each window at its inference cost
  kNoTrace,   // per-window search without a stored trace (a latent objective, or an older store)
};
// "search", "learning", "no trace".
std::string_view ToString(AnytimeKind kind);

struct AnytimeRow {
  std::string label;
  AnytimeKind kind = AnytimeKind::kSearch;
  std::size_t runs = 0;
  std::int64_t evaluations =
      0;  // the most objective evaluations a run spent (search: its budget; learning: at least 1)
  std::optional<double> training_evaluations;       // learning rows: objective evaluations of Fit, mean over trials
  std::vector<std::optional<Quartiles>> at_budget;  // parallel to kAnytimeBudgets; nothing for a kNoTrace row
  std::vector<std::optional<Quartiles>> curve;      // parallel to AnytimeView::grid
  std::vector<std::vector<double>> reached;         // [target][grid]: fraction of the target runs that had reached it
  std::size_t target_runs = 0;                      // runs on windows with a positive best-known improvement
};

struct AnytimeView {
  std::vector<std::int64_t> grid;          // evaluation counts, log-spaced from 1 to the largest row's evaluations
  std::size_t dimension = 0;               // parameters of the equalizer (the data profiles' n_p)
  std::size_t windows = 0;                 // distinct windows scored by some row
  std::size_t windows_without_target = 0;  // of them, no row improved on the raw window: no target
  std::vector<AnytimeRow> rows;            // the table's rows with results, in order
  std::string caption;

  bool empty() const { return rows.empty(); }
  // Index into `grid` of the last count <= evaluations (0 when none).
  std::size_t GridIndex(std::int64_t evaluations) const;
};

// One table: an equalizer and objective evaluator of the experiment, every method row.
struct Table {
  std::string id;     // "<experiment>-<equalizer>", plus "-<objective>" when several
  std::string title;  // "Performance comparison, DFE-4"
  std::string equalizer;
  std::string objective;         // what the methods optimized against; scoring is always the true eye
  std::string block;             // the splits' and rows' block it reports (empty: the main tables)
  std::string caption;           // every column, seeds, units, windows, evaluators, failed/excluded counts
  std::string baseline;          // the row tested against; empty when no row has results
  std::string reference_source;  // empty: no reference column group
  std::vector<experiments::ReportColumn> columns;  // the experiment's [report] columns; empty: Tables I/II's
  std::vector<MethodSummary> rows;                 // the experiment's row order
  std::vector<TestBlock> tests;                    // kUnit, then kUnitSeed
  std::string intervals_note;                      // how the confidence intervals were computed
  std::vector<GeneralizationRow> generalization;
  std::string generalization_note;     // what in-sample and held-out mean here, or why one is missing
  std::vector<std::string> footnotes;  // not-run rows, failures, baseline fallback
  AnytimeView anytime;

  bool has_reference() const { return !reference_source.empty(); }
};

struct Report {
  std::string experiment;  // the experiment's name: the files are tables/<experiment>.*
  std::string description;
  std::string profile;     // empty: the experiment has no profiles
  std::string provenance;  // one line: where and when the run ran (from the store)
  std::vector<Table> tables;
  std::vector<DeploymentTable> deployment;  // Table IX and the deployment classes ([evaluators.deployment])
};

struct ReportOptions {
  std::size_t bootstrap_resamples = 10000;  // resamples of the unit bootstrap (at least 100)

  bool IsValid(std::string* error) const;
};

// Reads a store (one run, or shards merged with eqbench merge) and its stored experiment. Throws
// InputError for a store without a run or one whose experiment cannot be read.
Report BuildReport(const store::Store& store, const ReportOptions& options = {});

// The renderers: each takes any model (BuildReport's, or one built by hand) and returns the file.
std::string RenderMarkdown(const Report& report);
std::string RenderLatex(const Report& report);  // a standalone article (booktabs) that pdflatex compiles
std::string RenderCsv(const Report& report);    // one line per method row of every table
std::string RenderJson(const Report& report);   // {"rows": [...], "tables": [...], ...}, documented keys

enum class Format { kMarkdown, kLatex, kCsv, kJson };
// "md", "tex", "csv", "json" (the file extensions); Parse is the inverse.
std::string_view ToString(Format format);
std::optional<Format> ParseFormat(std::string_view text);

// Writes out_dir/<experiment>.<ext> for every format (created atomically), returning the files.
std::vector<std::filesystem::path> WriteReport(const Report& report, const std::filesystem::path& out_dir,
                                               const std::vector<Format>& formats);

// The table files WriteReport wrote into `folder` (by any earlier report), by experiment, each
// experiment's in format order. A file counts when its name is <experiment>.<ext> of a format and
// its content begins as that format's rendering of <experiment> does, so a user's notes.md is no
// table. Empty for a folder that does not exist.
std::map<std::string, std::vector<std::filesystem::path>> ReportFilesIn(const std::filesystem::path& folder);

}  // namespace eqbench::report
