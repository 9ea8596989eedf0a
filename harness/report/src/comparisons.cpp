#include "comparisons.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "eqbench/stats/effect_size.hpp"
#include "eqbench/stats/p_adjust.hpp"
#include "eqbench/stats/t_test.hpp"
#include "eqbench/stats/wilcoxon.hpp"

namespace eqbench::report::internal {

namespace {

// Beyond this many pairs the smallest attainable Wilcoxon p is far below any threshold; the note
// about it is only worth its line for small samples.
constexpr std::size_t kWilcoxonNoteMaxPairs = 20;

// The Wilcoxon test as the paper's readers would run it: scipy.stats.wilcoxon's defaults
// (two-sided, zeros dropped, scipy 1.15's automatic choice of exact or normal null, no
// continuity correction).
stats::WilcoxonOptions PaperWilcoxon() { return {}; }

std::string PairsName(Pairing pairing, std::size_t n) {
  return pairing == Pairing::kUnit ? fmt::format("{} DRAM unit{}", n, n == 1 ? "" : "s")
                                   : fmt::format("{} (unit, seed) pair{}", n, n == 1 ? "" : "s");
}

Comparison Compare(Pairing pairing, const GroupMeans& baseline, const RowGroups& row) {
  Comparison c;
  c.label = row.label;
  std::vector<double> a;
  std::vector<double> b;
  for (const auto& [key, value] : row.means) {
    const auto other = baseline.find(key);
    if (other == baseline.end()) continue;
    a.push_back(value);
    b.push_back(other->second);
  }
  c.n_pairs = a.size();
  if (a.size() < 2) {
    c.note =
        fmt::format("not tested: {} in common with the baseline (at least 2 needed)", PairsName(pairing, a.size()));
    return c;
  }
  c.tested = true;
  const stats::TTestResult t = stats::PairedTTest(a, b);
  c.mean_diff = t.mean_diff;
  c.t = t.t;
  c.df = t.df;
  c.t_p = t.p;
  const stats::WilcoxonResult w = stats::Wilcoxon(a, b, PaperWilcoxon());
  c.w_statistic = w.statistic;
  c.w_p = w.p;
  c.w_method = std::string(stats::ToString(w.method));
  c.d_z = stats::CohensDz(a, b);
  if (t.degenerate) c.note = t.message;
  if (w.degenerate) c.note += (c.note.empty() ? "" : "; ") + w.message;
  return c;
}

// Bonferroni and Holm over the tested comparisons. A p that is not a number (every difference
// zero: no evidence either way) enters the adjustment as 1.
void Adjust(std::vector<Comparison>& rows, double Comparison::*p, double Comparison::*bonferroni,
            double Comparison::*holm) {
  std::vector<double> raw;
  for (const Comparison& c : rows)
    if (c.tested) raw.push_back(std::isnan(c.*p) ? 1.0 : c.*p);
  if (raw.empty()) return;
  const std::vector<double> bonf = stats::BonferroniAdjust(raw);
  const std::vector<double> step = stats::HolmAdjust(raw);
  std::size_t i = 0;
  for (Comparison& c : rows) {
    if (!c.tested) continue;
    c.*bonferroni = bonf[i];
    c.*holm = step[i];
    ++i;
  }
}

std::vector<std::string> Notes(const TestBlock& block) {
  std::vector<std::string> notes;
  std::size_t n_min = 0;
  std::size_t n_max = 0;
  for (const Comparison& c : block.rows) {
    if (!c.tested) continue;
    n_min = n_min == 0 ? c.n_pairs : std::min(n_min, c.n_pairs);
    n_max = std::max(n_max, c.n_pairs);
  }
  if (block.comparisons == 0) {
    notes.push_back("No row besides the baseline has pairs in common with it: nothing is tested.");
    return notes;
  }
  const double threshold = kSignificance / static_cast<double>(block.comparisons);
  const std::string pairs = n_min == n_max ? PairsName(block.pairing, n_max)
                                           : fmt::format("{} to {}", n_min, PairsName(block.pairing, n_max));
  notes.push_back(fmt::format(
      "{} comparison{} against the baseline, {} each; Bonferroni threshold {} / {} = {:.3g} "
      "(Holm's step-down is never stricter).",
      block.comparisons, block.comparisons == 1 ? "" : "s", pairs, kSignificance, block.comparisons, threshold));
  if (n_min < kPoweredPairs)
    notes.push_back(
        fmt::format("Underpowered: {} (fewer than {}) cannot show a difference unless it is large and "
                    "consistent; a non-significant result here is no evidence of equal performance.",
                    PairsName(block.pairing, n_min), kPoweredPairs));
  if (n_max <= kWilcoxonNoteMaxPairs) {
    const double smallest = SmallestExactWilcoxonP(n_max);
    std::string consequence;
    if (smallest >= kSignificance) {
      consequence = fmt::format("no Wilcoxon comparison can reach p < {} at all", kSignificance);
    } else if (smallest > threshold) {
      consequence = fmt::format("so no Wilcoxon comparison can pass the Bonferroni threshold {} / {} = {:.3g}",
                                kSignificance, block.comparisons, threshold);
    } else {
      consequence = fmt::format("below the Bonferroni threshold {:.3g}", threshold);
    }
    notes.push_back(
        fmt::format("With n = {} pairs the smallest possible two-sided exact Wilcoxon p is 2/2^{} = {:.4g} "
                    "(every difference of one sign): {}.",
                    n_max, n_max, smallest, consequence));
  }
  return notes;
}

}  // namespace

double SmallestExactWilcoxonP(std::size_t n) {
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = static_cast<double>(i + 1);  // distinct, all positive
  stats::WilcoxonOptions options;
  options.method = stats::WilcoxonMethod::kExact;
  return stats::WilcoxonOfDifferences(d, options).p;
}

TestBlock PairedTests(Pairing pairing, const GroupMeans& baseline, const std::vector<RowGroups>& rows) {
  TestBlock block;
  block.pairing = pairing;
  for (const RowGroups& row : rows) block.rows.push_back(Compare(pairing, baseline, row));
  block.comparisons = static_cast<std::size_t>(
      std::count_if(block.rows.begin(), block.rows.end(), [](const Comparison& c) { return c.tested; }));
  Adjust(block.rows, &Comparison::t_p, &Comparison::t_p_bonferroni, &Comparison::t_p_holm);
  Adjust(block.rows, &Comparison::w_p, &Comparison::w_p_bonferroni, &Comparison::w_p_holm);
  block.notes = Notes(block);
  return block;
}

}  // namespace eqbench::report::internal
