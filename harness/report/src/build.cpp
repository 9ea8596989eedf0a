// BuildReport: from a store's trials and per-window results to the table model. What every
// number means is in docs/reports.md; the captions written here say it beside the numbers.
#include <algorithm>
#include <cctype>
#include <ctime>
#include <map>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "anytime.hpp"
#include "columns.hpp"
#include "comparisons.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/equalizers/equalizer.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "eqbench/experiments/stored_experiment.hpp"
#include "eqbench/report/report.hpp"
#include "eqbench/stats/descriptive.hpp"
#include "rank_stability.hpp"
#include "slug.hpp"
#include "unit_bootstrap.hpp"

namespace eqbench::report {

namespace {

using internal::GroupKey;
using internal::GroupMeans;
using internal::RowGroups;

// The paper's names of the equalizer configurations, for titles.
std::string EqualizerTitle(const std::string& equalizer) {
  if (equalizer == "dfe4") return "4-tap DFE";
  if (equalizer == "ctle-dfe4") return "cascaded CTLE + 4-tap DFE";
  return equalizer;
}

// "1–6, 8" for {1, 2, 3, 4, 5, 6, 8}.
std::string UnitList(const std::set<int>& units) {
  std::vector<std::string> parts;
  for (auto it = units.begin(); it != units.end();) {
    int first = *it;
    int last = first;
    for (++it; it != units.end() && *it == last + 1; ++it) last = *it;
    parts.push_back(first == last       ? std::to_string(first)
                    : last == first + 1 ? fmt::format("{}, {}", first, last)
                                        : fmt::format("{}–{}", first, last));
  }
  return parts.empty() ? "none" : fmt::format("{}", fmt::join(parts, ", "));
}

// FNV-1a: a bootstrap seed that depends on the table and row only, never on run order.
std::uint64_t BootstrapSeed(const std::string& table, const std::string& row) {
  std::uint64_t hash = 14695981039346656037ULL;
  for (char c : "eqbench-report/bootstrap/" + table + "/" + row) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ULL;
  }
  return hash;
}

// A block's title as a table id part: "Robustness to a shifted corner" -> "robustness-to-a-shifted-corner".
std::string BlockId(const std::string& block) { return internal::Slug(block, "block"); }

std::string UtcMinute(store::Timestamp time) {
  const std::time_t seconds = std::chrono::system_clock::to_time_t(time);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  return fmt::format("{:04}-{:02}-{:02} {:02}:{:02} UTC", utc.tm_year + 1900, utc.tm_mon + 1, utc.tm_mday, utc.tm_hour,
                     utc.tm_min);
}

// Where and when the run ran, from its first session (a resume or shard may differ: counted).
std::string Provenance(const store::RunRecord& run, const std::vector<store::SessionRecord>& sessions) {
  std::string text = "Run started " + UtcMinute(run.created_at);
  if (sessions.empty()) return text + ".";
  const std::map<std::string, std::string>& p = sessions.front().provenance;
  auto get = [&](const std::string& key) {
    const auto it = p.find(key);
    return it != p.end() ? it->second : std::string("unknown");
  };
  text += fmt::format(
      " on {} ({} hardware threads, {}), {}, {} build, eqbench {}; {} worker job(s), one thread per "
      "trial",
      get("cpu_model"), get("hardware_threads"), get("os"), get("compiler"), get("build_type"), get("git_revision"),
      get("jobs"));
  if (sessions.size() > 1) text += fmt::format("; {} sessions (resumes or shards)", sessions.size());
  return text + ".";
}

// Everything one row's ok trials scored in one table.
struct RowWindows {
  std::vector<double> improvements;  // run-matrix order, then (unit, offset)
  std::map<int, std::vector<double>> by_unit;
  std::map<GroupKey, std::vector<double>> by_unit_seed;
  std::vector<double> in_sample;  // windows of units the trial's split trains on
  std::vector<double> held_out;
  double time_sum_us = 0.0;
  std::size_t timed_windows = 0;
  std::set<std::uint64_t> seeds;
  std::vector<std::string> errors;             // of failed trials, in run-matrix order
  std::vector<std::int64_t> training_windows;  // of the ok trials that fitted (learning methods)
  internal::RowData columns;                   // what [report] columns read (filled only when the experiment has them)
  internal::AnytimeRowInput anytime;           // every scored window with its best-so-far trace
};

GroupMeans Means(const std::map<GroupKey, std::vector<double>>& groups) {
  GroupMeans means;
  for (const auto& [key, values] : groups) means[key] = stats::Mean(values);
  return means;
}

GroupMeans UnitMeans(const std::map<int, std::vector<double>>& by_unit) {
  GroupMeans means;
  for (const auto& [unit, values] : by_unit) means[{unit, 0}] = stats::Mean(values);
  return means;
}

std::optional<double> MeanOf(const std::vector<double>& values) {
  if (values.empty()) return std::nullopt;
  return stats::Mean(values);
}

class TableBuilder {
 public:
  TableBuilder(const experiments::Experiment& experiment, const std::vector<experiments::RunCell>& cells,
               const std::map<std::string, store::TrialRecord>& trials, const store::Store& store,
               const std::set<std::string>& installed_plugins, const ReportOptions& options)
      : experiment_(experiment),
        cells_(cells),
        trials_(trials),
        store_(store),
        installed_(installed_plugins),
        options_(options) {}

  // One table of `equalizer` for `objectives`: one objective, or with [report] objectives_as_rows
  // all of them, each (objective, method row) a row labelled "<row> [<objective>]", or when the
  // methods choose their objectives every row on its own. Only the trials of the splits of
  // `split_block` and the rows of `row_block` (empty: the main tables) enter it.
  Table Build(const std::string& equalizer, const std::vector<std::string>& objectives,
              const std::string& split_block = {}, const std::string& row_block = {}) {
    block_ = split_block;
    Table table;
    table.equalizer = equalizer;
    const std::string block = split_block.empty() ? row_block
                              : row_block.empty() ? split_block
                                                  : fmt::format("{}: {}", split_block, row_block);
    table.block = block;
    table.objective = fmt::format("{}", fmt::join(objectives, ", "));
    const bool merged = experiment_.report.objectives_as_rows;
    const bool per_objective = experiment_.objectives.size() > 1 && !merged && !experiment_.RowObjectives();
    const bool several = experiment_.equalizers.size() > 1 || per_objective;
    table.id = experiment_.name + (several ? "-" + equalizer : "") + (per_objective ? "-" + objectives.front() : "");
    table.title = fmt::format("Performance comparison, {}", EqualizerTitle(equalizer));
    if (!block.empty()) {
      table.id += "-" + BlockId(block);
      table.title = fmt::format("{}, {}", block, EqualizerTitle(equalizer));
    }
    if (per_objective) table.title += fmt::format(" (objective: {})", objectives.front());
    table.reference_source = experiment_.references.source;

    std::vector<RowWindows> windows;
    for (const std::string& objective : objectives) {
      for (const experiments::MethodRow& row : experiment_.Rows()) {
        if (!row.RunsOn(objective) || row.block != row_block) continue;
        const std::string label = merged ? fmt::format("{} [{}]", row.label, objective) : row.label;
        table.rows.push_back(Summarize(row, label, equalizer, objective, windows.emplace_back()));
        table.rows.back().objective = objective;
      }
    }
    ChooseBaseline(table);
    AddTimesAndIntervals(table, windows);
    AddTests(table, windows);
    AddGeneralization(table, windows);
    AddColumns(table, windows);
    table.caption = Caption(table);
    AddFootnotes(table, windows);
    std::vector<internal::AnytimeRowInput> anytime;
    for (std::size_t i = 0; i < table.rows.size(); ++i) {
      windows[i].anytime.label = table.rows[i].label;
      anytime.push_back(std::move(windows[i].anytime));
    }
    table.anytime = internal::BuildAnytime(anytime, equalizers::MakeEqualizer(equalizer)->param_names().size());
    return table;
  }

 private:
  MethodSummary Summarize(const experiments::MethodRow& row, const std::string& label, const std::string& equalizer,
                          const std::string& objective, RowWindows& scored) {
    MethodSummary s;
    s.label = label;
    s.plugin = row.plugin;
    for (const experiments::RunCell& cell : cells_) {
      if (cell.row.label != row.label || cell.equalizer != equalizer || cell.objective != objective ||
          !experiment_.splits[cell.split].Reaches(block_))
        continue;
      ++s.cells;
      const auto found = trials_.find(cell.run_id);
      if (found == trials_.end()) {
        ++s.cells_not_run;
        continue;
      }
      const store::TrialRecord& trial = found->second;
      if (trial.status == store::TrialStatus::kFailed) {
        ++s.trials_failed;
        scored.errors.push_back(trial.error);
        continue;
      }
      if (trial.status == store::TrialStatus::kIncomplete) {
        ++s.trials_incomplete;
        continue;
      }
      ++s.trials_ok;
      scored.seeds.insert(cell.repetition);
      if (trial.training_windows > 0) scored.training_windows.push_back(trial.training_windows);
      const std::vector<int>& train = experiment_.splits[cell.split].train_units;
      const bool columns = experiment_.report.custom();
      // Every trial's curve: the generalization rows give a learning row's epochs to 95 %.
      scored.columns.trials.push_back({cell.split, store_.TrainingCurve(cell.run_id)});
      // A learning trial's evaluations outside the scored windows are its Fit's.
      if (trial.training_windows > 0) scored.anytime.learning = true;
      std::int64_t window_evaluations = 0;
      for (store::WindowRecord& w : store_.WindowResults(cell.run_id)) {
        window_evaluations += w.evaluations;
        if (experiment_.splits[cell.split].BlockOf(w.unit) != block_) continue;  // another block's unit
        if (w.improvement_percent)
          scored.anytime.runs.push_back({.unit = w.unit,
                                         .offset = w.offset,
                                         .raw_area_mv_ps = w.raw_area_mv_ps,
                                         .scored_area_mv_ps = w.equalized_area_mv_ps,
                                         .evaluations = w.evaluations,
                                         .trace = std::move(w.best_so_far)});
        scored.time_sum_us += w.time_us;
        ++scored.timed_windows;
        if (columns)
          scored.columns.windows.push_back({w.improvement_percent, w.time_us, cell.split,
                                            std::find(train.begin(), train.end(), w.unit) != train.end()});
        if (!w.improvement_percent) {
          ++s.n_excluded;
          continue;
        }
        const double value = *w.improvement_percent;
        scored.improvements.push_back(value);
        scored.by_unit[w.unit].push_back(value);
        scored.by_unit_seed[{w.unit, cell.repetition}].push_back(value);
        const bool trained_on = std::find(train.begin(), train.end(), w.unit) != train.end();
        (trained_on ? scored.in_sample : scored.held_out).push_back(value);
      }
      if (trial.training_windows > 0)
        scored.anytime.training_evaluations.push_back(static_cast<double>(trial.evaluations - window_evaluations));
    }
    s.n_windows = scored.improvements.size();
    s.n_units = scored.by_unit.size();
    s.n_seeds = scored.seeds.size();
    if (s.has_results()) {
      s.mean = stats::Mean(scored.improvements);
      s.worst10 = stats::LowerTailCvar(scored.improvements, kTailAlpha);
      if (s.n_windows >= 2) s.std = stats::SampleStd(scored.improvements);
    }
    if (scored.timed_windows > 0) s.time_us = scored.time_sum_us / static_cast<double>(scored.timed_windows);
    s.no_results_reason = NoResultsReason(s);
    const auto reference = experiment_.references.values.find(label);
    if (reference != experiment_.references.values.end()) {
      const auto by_equalizer = reference->second.find(equalizer);
      if (by_equalizer != reference->second.end()) s.reference = by_equalizer->second;
    }
    return s;
  }

  std::string NoResultsReason(const MethodSummary& s) const {
    if (s.has_results()) return "";
    if (s.cells_not_run == s.cells)
      return installed_.count(s.plugin) == 0
                 ? fmt::format("not run: plugin '{}' was not installed", s.plugin)
                 : "not run: no trial of it is stored (another shard, or the run has not reached it)";
    if (s.trials_ok == 0 && s.trials_failed > 0) return "every trial that ran failed";
    if (s.trials_ok == 0) return "no trial finished (interrupted)";
    return "every window was below the raw-area floor";
  }

  // The experiment's baseline, or (documented fallback) the first row in file order with results.
  void ChooseBaseline(Table& table) {
    const auto has = [&](const MethodSummary& s) { return s.has_results(); };
    auto chosen = std::find_if(table.rows.begin(), table.rows.end(), [&](const MethodSummary& s) {
      return s.label == experiment_.baseline && s.has_results();
    });
    if (chosen == table.rows.end()) {
      chosen = std::find_if(table.rows.begin(), table.rows.end(), has);
      const auto wanted = std::find_if(table.rows.begin(), table.rows.end(),
                                       [&](const MethodSummary& s) { return s.label == experiment_.baseline; });
      const std::string why = wanted != table.rows.end() ? wanted->no_results_reason : "not a row";
      table.footnotes.push_back(
          chosen == table.rows.end()
              ? fmt::format("No row has results, so nothing is tested (the experiment's baseline {}: {}).",
                            experiment_.baseline, why)
              : fmt::format("Baseline: the experiment names {}, which has no results ({}); the rows are tested "
                            "against {} instead, the first row in the experiment's order with results (the "
                            "report's fallback rule, docs/reports.md).",
                            experiment_.baseline, why, chosen->label));
    }
    if (chosen == table.rows.end()) return;
    chosen->baseline = true;
    table.baseline = chosen->label;
  }

  void AddTimesAndIntervals(Table& table, const std::vector<RowWindows>& windows) {
    const MethodSummary* baseline = Baseline(table);
    for (std::size_t i = 0; i < table.rows.size(); ++i) {
      MethodSummary& s = table.rows[i];
      if (baseline != nullptr && s.time_us && baseline->time_us && *baseline->time_us > 0.0)
        s.rel_time = *s.time_us / *baseline->time_us;
      if (!s.has_results()) continue;
      const internal::UnitIntervals ci = internal::BootstrapOverUnits(windows[i].by_unit, options_.bootstrap_resamples,
                                                                      BootstrapSeed(table.id, s.label));
      s.mean_ci = ci.mean;
      s.worst10_ci = ci.worst10;
    }
    std::vector<internal::GroupSums> sums(table.rows.size());
    for (std::size_t i = 0; i < table.rows.size(); ++i)
      for (const auto& [key, values] : windows[i].by_unit_seed) {
        double sum = 0.0;
        for (double v : values) sum += v;
        sums[i].groups[key] = {sum, values.size()};
      }
    const internal::RankStability ranks =
        internal::BootstrapRanks(sums, options_.bootstrap_resamples, BootstrapSeed(table.id, "rank stability"));
    for (std::size_t i = 0; i < table.rows.size(); ++i) {
      table.rows[i].rank = ranks.rank[i];
      table.rows[i].rank_kept = ranks.keep_rank[i];
    }
    table.intervals_note = fmt::format(
        "95% confidence intervals of Mean and Worst-10% by the bootstrap over DRAM units: {} resamples of the units "
        "with replacement, each pooling all windows and seeds of the units drawn, percentile intervals; the "
        "generator is seeded from the table and row names, so the intervals are reproducible. A row scored on one "
        "unit has none. Rank: the row's place by Mean (1 = best; equal means share the better place). P(rank kept): "
        "over {} resamples that draw the units and, independently, the seeds with replacement (every window of each "
        "drawn (unit, seed) pair pooled, counted as often as drawn), the fraction in which the row holds that place "
        "among the rows with results; an ordering is stable only where neighbouring rows are both near 1.",
        options_.bootstrap_resamples, options_.bootstrap_resamples);
  }

  static const MethodSummary* Baseline(const Table& table) {
    for (const MethodSummary& s : table.rows)
      if (s.baseline) return &s;
    return nullptr;
  }

  void AddTests(Table& table, const std::vector<RowWindows>& windows) {
    const auto base =
        std::find_if(table.rows.begin(), table.rows.end(), [](const MethodSummary& s) { return s.baseline; });
    if (base == table.rows.end()) return;
    const RowWindows& baseline = windows[static_cast<std::size_t>(base - table.rows.begin())];
    std::vector<RowGroups> by_unit;
    std::vector<RowGroups> by_unit_seed;
    for (std::size_t i = 0; i < table.rows.size(); ++i) {
      if (table.rows[i].baseline || !table.rows[i].has_results()) continue;
      by_unit.push_back({table.rows[i].label, UnitMeans(windows[i].by_unit)});
      by_unit_seed.push_back({table.rows[i].label, Means(windows[i].by_unit_seed)});
    }
    table.tests.push_back(internal::PairedTests(Pairing::kUnit, UnitMeans(baseline.by_unit), by_unit));
    table.tests.push_back(internal::PairedTests(Pairing::kUnitSeed, Means(baseline.by_unit_seed), by_unit_seed));
  }

  void AddGeneralization(Table& table, const std::vector<RowWindows>& windows) {
    bool any_in_sample = false;
    for (std::size_t i = 0; i < table.rows.size(); ++i) {
      if (!table.rows[i].has_results()) continue;
      GeneralizationRow g;
      g.label = table.rows[i].label;
      g.n_train_windows = windows[i].in_sample.size();
      g.n_heldout_windows = windows[i].held_out.size();
      g.train_mean = MeanOf(windows[i].in_sample);
      g.heldout_mean = MeanOf(windows[i].held_out);
      if (g.train_mean && g.heldout_mean) g.gap = *g.train_mean - *g.heldout_mean;
      g.epochs_to_95 = internal::ColumnValue("epochs_to_95", std::nullopt, windows[i].columns, nullptr);
      if (!windows[i].training_windows.empty()) {
        double sum = 0.0;
        for (std::int64_t n : windows[i].training_windows) sum += static_cast<double>(n);
        g.training_windows = sum / static_cast<double>(windows[i].training_windows.size());
      }
      any_in_sample = any_in_sample || g.n_train_windows > 0;
      table.generalization.push_back(std::move(g));
    }
    const auto [in_sample, held_out] = ScoredUnits();
    table.generalization_note =
        any_in_sample
            ? fmt::format(
                  "Training units: the scored windows of units a trial's split fits on (units {}); held-out: "
                  "the others (units {}). {} Gap = training minus held-out, in percentage points. For a "
                  "method that does not learn (per-window search) the gap only says how much harder the "
                  "held-out units are; for a learning method it is its generalization gap. Epochs to 95%: per "
                  "trial the first epoch whose validation mean improvement reaches 95 % of the way from the "
                  "untrained answer to the best epoch, mean over the trials (learning rows only). Training windows: "
                  "the distinct "
                  "training windows a learning row's Fit drew, mean over its trials.",
                  UnitList(in_sample), UnitList(held_out), SegmentsNote())
            : "This experiment scores no training units (every split's test units are disjoint from its training "
              "units), so only the held-out mean exists and no gap can be given; a split whose test units are its "
              "training units adds the training-unit mean.";
  }

  // The [report] columns of every row; convergence_rate divides by relative_to's row (default the baseline).
  void AddColumns(Table& table, const std::vector<RowWindows>& windows) const {
    table.columns = experiment_.report.columns;
    if (table.columns.empty()) return;
    const std::string& relative_label =
        experiment_.report.relative_to.empty() ? table.baseline : experiment_.report.relative_to;
    const internal::RowData* relative = nullptr;
    for (std::size_t i = 0; i < table.rows.size(); ++i)
      if (table.rows[i].label == relative_label) relative = &windows[i].columns;
    for (std::size_t i = 0; i < table.rows.size(); ++i) {
      for (const experiments::ReportColumn& column : table.columns)
        table.rows[i].column_values.push_back(
            internal::ColumnValue(column.kind, SplitIndex(column.split), windows[i].columns, relative));
    }
  }

  std::optional<std::size_t> SplitIndex(const std::string& label) const {
    for (std::size_t s = 0; s < experiment_.splits.size(); ++s)
      if (!label.empty() && experiment_.splits[s].label == label) return s;
    return std::nullopt;
  }

  // What the [report] columns are, for the caption.
  std::string ColumnsCaption(const Table& table) const {
    std::vector<std::string> kinds;
    std::vector<std::string> parts;
    bool by_split = false;
    for (const experiments::ReportColumn& column : table.columns) {
      by_split = by_split || !column.split.empty();
      if (std::find(kinds.begin(), kinds.end(), column.kind) != kinds.end()) continue;
      kinds.push_back(column.kind);
      parts.push_back(internal::ColumnDefinition(column.kind));
    }
    std::string text = fmt::format("Columns: {}.", fmt::join(parts, "; "));
    if (by_split) text += " A column marked [split] uses only that split's trials and windows.";
    if (std::find(kinds.begin(), kinds.end(), "convergence_rate") != kinds.end())
      text += fmt::format(" The convergence rate is relative to {}.",
                          experiment_.report.relative_to.empty() ? table.baseline : experiment_.report.relative_to);
    return text + " Windows: scored windows behind the row; Failed: failed trials, whose windows are left out.";
  }

  // What the rows optimized against: one evaluator, or (methods choosing their objectives) each
  // objective with its rows.
  std::string ObjectivesCaption(const Table& table) const {
    if (!experiment_.RowObjectives())
      return fmt::format("The methods optimized against the '{}' evaluator", table.objective);
    std::vector<std::string> parts;
    for (const std::string& objective : experiment_.objectives) {
      std::vector<std::string> labels;
      for (const MethodSummary& s : table.rows)
        if (s.objective == objective) labels.push_back(s.label);
      if (!labels.empty()) parts.push_back(fmt::format("'{}': {}", objective, fmt::join(labels, ", ")));
    }
    return fmt::format("Each row optimized against its own objective evaluator ({})", fmt::join(parts, "; "));
  }

  // Where the scored windows lie against the windows the learning methods fitted on.
  std::string SegmentsNote() const {
    const experiments::Segments& s = experiment_.segments;
    if (!s.record.segmented())
      return "Caution: this experiment has no [segments], so a learning method's training and validation windows "
             "were drawn from the whole record and may share samples with the scored windows of its training units.";
    return fmt::format(
        "Each record is cut into a training segment (the first {:.0f} % of its samples: {} training "
        "windows per unit), a validation segment (the next {:.0f} %: {} windows per unit, for early "
        "stopping) and the scored segment (the rest): the training-unit windows scored here are unseen "
        "windows of those units.",
        100.0 * s.record.train, s.train_windows_per_unit, 100.0 * s.record.validation, s.validation_windows_per_unit);
  }

  // The units scored as training units by some split, and those scored as held-out.
  std::pair<std::set<int>, std::set<int>> ScoredUnits() const {
    std::set<int> in_sample;
    std::set<int> held_out;
    for (const experiments::DataSplit& split : experiment_.splits) {
      for (int unit : split.test_units) {
        if (split.BlockOf(unit) != block_) continue;
        const bool trained =
            std::find(split.train_units.begin(), split.train_units.end(), unit) != split.train_units.end();
        (trained ? in_sample : held_out).insert(unit);
      }
    }
    return {in_sample, held_out};
  }

  std::string Caption(const Table& table) const {
    const auto [in_sample, held_out] = ScoredUnits();
    std::set<int> units = in_sample;
    units.insert(held_out.begin(), held_out.end());
    const std::size_t samples = experiment_.dataset.samples_per_unit;
    const std::size_t per_unit = OffsetsIn(experiment_.windows, experiment_.segments.record.Scored(samples)).size();
    std::size_t windows = 0;
    for (const experiments::DataSplit& split : experiment_.splits)
      for (int unit : split.test_units)
        if (split.BlockOf(unit) == block_) windows += per_unit;
    const std::size_t seeds = experiment_.repetitions.size();
    std::size_t excluded = 0;
    std::size_t failed = 0;
    for (const MethodSummary& s : table.rows) {
      excluded += s.n_excluded;
      failed += s.trials_failed;
    }
    const std::string columns =
        table.columns.empty()
            ? fmt::format(
                  "Mean (%): mean window-area improvement 100·(A_eq − A_raw)/A_raw over every scored window; "
                  "Worst-10% (%): lower-tail CVaR at α = {} of the same per-window improvements (the mean of the worst "
                  "10%, fractional tail); Std (%): their sample standard deviation; Time (µs): mean optimization time "
                  "per window on one thread, as measured by the harness on the run's machine; Rel. time: Time over the "
                  "baseline row's ({}); Windows: scored windows behind the row; Failed: failed trials, whose windows "
                  "are left out.",
                  kTailAlpha, table.baseline.empty() ? "none" : table.baseline)
            : ColumnsCaption(table);
    std::string text = fmt::format(
        "Experiment {}{}. {} Each row: {} seed{} × {} units ({} scored as training units, {} held-out) × {} window{} "
        "per unit and split, {} scored windows when every trial succeeds. {}; every answer was scored with the true "
        "eye. Failed trials: {}; windows below the raw-area floor (no improvement defined, left out): {}.",
        experiment_.name, experiment_.profile.empty() ? "" : ", profile " + experiment_.profile, columns, seeds,
        seeds == 1 ? "" : "s", units.size(), UnitList(in_sample), UnitList(held_out), per_unit,
        per_unit == 1 ? "" : "s", windows * seeds, ObjectivesCaption(table), failed, excluded);
    for (const experiments::DataSplit& split : experiment_.splits)
      if (split.observation_noise > 0.0 && split.Reaches(block_))
        text += fmt::format(
            " Split {}: each method saw every test window with Gaussian noise of rms {} × the "
            "window's standard deviation added (its state and objective were of the noisy copy) and "
            "was scored on the clean window.",
            split.label, split.observation_noise);
    if (table.has_reference() && !table.columns.empty())
      text += fmt::format(" Reference columns ({}): the source's published values, not ours.", table.reference_source);
    else if (table.has_reference())
      text += fmt::format(
          " Reference columns ({}): the source's published values, not ours; its Time is its own "
          "hardware's and its Rel. time is relative to its first row.",
          table.reference_source);
    return text;
  }

  void AddFootnotes(Table& table, const std::vector<RowWindows>& windows) {
    std::vector<std::string> not_run;
    for (std::size_t i = 0; i < table.rows.size(); ++i) {
      const MethodSummary& s = table.rows[i];
      if (!s.has_results()) not_run.push_back(fmt::format("{} ({})", s.label, s.no_results_reason));
      if (s.has_results() && s.trials_failed + s.trials_incomplete + s.cells_not_run > 0)
        table.footnotes.push_back(fmt::format("{}: {} of {} trials ok, {} failed, {} incomplete, {} not run.", s.label,
                                              s.trials_ok, s.cells, s.trials_failed, s.trials_incomplete,
                                              s.cells_not_run));
      std::set<std::string> reasons(windows[i].errors.begin(), windows[i].errors.end());
      for (const std::string& reason : reasons)
        table.footnotes.push_back(fmt::format("{} failed: {}", s.label, reason));
    }
    if (!not_run.empty())
      table.footnotes.insert(table.footnotes.begin(), fmt::format("Without results: {}.", fmt::join(not_run, "; ")));
  }

  const experiments::Experiment& experiment_;
  const std::vector<experiments::RunCell>& cells_;
  const std::map<std::string, store::TrialRecord>& trials_;
  const store::Store& store_;
  const std::set<std::string>& installed_;
  const ReportOptions& options_;
  std::string block_;  // the block of the table being built
};

}  // namespace

std::string_view ToString(Pairing pairing) { return pairing == Pairing::kUnit ? "unit" : "unit-seed"; }

bool ReportOptions::IsValid(std::string* error) const {
  if (bootstrap_resamples >= 100) return true;
  if (error != nullptr) *error = fmt::format("bootstrap_resamples: {} is fewer than 100", bootstrap_resamples);
  return false;
}

Report BuildReport(const store::Store& store, const ReportOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("ReportOptions: " + error);
  const std::optional<store::RunRecord> run = store.Run();
  if (!run) throw InputError(store.path().string(), "holds no run yet");
  const std::vector<store::SessionRecord> sessions = store.Sessions();
  const experiments::Experiment experiment = experiments::StoredExperiment(*run, sessions);
  const std::vector<experiments::RunCell> cells = experiments::BuildRunMatrix(experiment);
  std::map<std::string, store::TrialRecord> trials;
  for (store::TrialRecord& trial : store.Trials()) trials.emplace(trial.run_id, std::move(trial));
  // The runner records "plugin.<name>" for every plugin it loaded.
  std::set<std::string> installed;
  for (const store::SessionRecord& session : sessions)
    for (const auto& [key, value] : session.provenance)
      if (key.starts_with("plugin.")) installed.insert(key.substr(7));

  Report report;
  report.experiment = experiment.name;
  report.description = experiment.description;
  report.profile = experiment.profile;
  report.provenance = Provenance(*run, sessions);
  TableBuilder builder(experiment, cells, trials, store, installed, options);
  // The main tables (splits and rows without a block), then each block's, in file order.
  const auto blocks_of = [](auto&& items) {
    std::vector<std::string> blocks = {""};
    for (const auto& item : items)
      if (std::find(blocks.begin(), blocks.end(), item.block) == blocks.end()) blocks.push_back(item.block);
    return blocks;
  };
  std::vector<std::string> split_blocks = blocks_of(experiment.splits);
  for (const experiments::DataSplit& split : experiment.splits)
    for (const auto& [unit, block] : split.unit_blocks)
      if (std::find(split_blocks.begin(), split_blocks.end(), block) == split_blocks.end())
        split_blocks.push_back(block);
  const std::vector<std::string> row_blocks = blocks_of(experiment.Rows());
  const bool all_objectives = experiment.report.objectives_as_rows || experiment.RowObjectives();
  for (const std::string& row_block : row_blocks) {
    for (const std::string& split_block : split_blocks) {
      const auto has_cells = [&](const std::string& objective) {
        return std::any_of(cells.begin(), cells.end(), [&](const experiments::RunCell& cell) {
          return cell.row.block == row_block && experiment.splits[cell.split].Reaches(split_block) &&
                 (objective.empty() || cell.objective == objective);
        });
      };
      if (!has_cells("")) continue;
      if (all_objectives) {
        for (const std::string& equalizer : experiment.equalizers)
          report.tables.push_back(builder.Build(equalizer, experiment.objectives, split_block, row_block));
        continue;
      }
      for (const std::string& objective : experiment.objectives)
        for (const std::string& equalizer : experiment.equalizers)
          if (has_cells(objective))
            report.tables.push_back(builder.Build(equalizer, {objective}, split_block, row_block));
    }
  }
  report.deployment = BuildDeployment(experiment, cells, trials, store);
  return report;
}

}  // namespace eqbench::report
