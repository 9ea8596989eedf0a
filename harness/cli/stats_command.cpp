// eqbench stats paired: the paired t-test, the Wilcoxon signed-rank test and Cohen's d_z of two
// samples given as CSV files (docs/statistics.md, "eqbench stats paired").
#include <charconv>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/waveform_io.hpp"
#include "eqbench/stats/effect_size.hpp"
#include "eqbench/stats/t_test.hpp"
#include "eqbench/stats/wilcoxon.hpp"

namespace eqbench::cli {

namespace {

struct PairedFlags {
  std::string a;
  std::string b;
  std::string column;  // a header's column name; empty: the first column
  std::string alternative = "two-sided";
  std::string zero_method = "wilcox";
  std::string wilcoxon_method = "auto";
  bool correction = false;
  double confidence = 0.95;
  bool json = false;
};

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// Fields separated by commas, semicolons or whitespace (as the waveform CSV reader).
std::vector<std::string_view> Fields(std::string_view line) {
  std::vector<std::string_view> fields;
  const bool delimited = line.find_first_of(",;") != std::string_view::npos;
  std::size_t start = 0;
  while (start <= line.size()) {
    const std::size_t end = line.find_first_of(delimited ? ",;" : " \t", start);
    const std::string_view field = Trim(line.substr(start, end == std::string_view::npos ? end : end - start));
    if (delimited || !field.empty()) fields.push_back(field);
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return fields;
}

std::optional<double> Number(std::string_view text) {
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

// One sample per file: a number per line, or the `column` (named in a header line) / first
// column of a table. Empty lines and lines starting with '#' are skipped; a first line whose
// fields are not all numbers is the header.
std::vector<double> ReadSample(const std::string& file, const std::string& column) {
  const std::string text = ReadFileBytes(file);
  std::vector<double> values;
  std::optional<std::size_t> index = column.empty() ? std::optional<std::size_t>(0) : std::nullopt;
  bool first = true;
  const std::vector<std::string_view> lines = SplitLines(text);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string_view line = Trim(lines[i]);
    if (line.empty() || line.front() == '#') continue;
    const std::vector<std::string_view> fields = Fields(line);
    if (first) {
      first = false;
      bool header = false;
      for (std::string_view f : fields) header = header || !Number(f);
      if (header) {
        if (!column.empty()) {
          for (std::size_t c = 0; c < fields.size(); ++c) {
            if (fields[c] == column) index = c;
          }
          if (!index) throw InputError::AtLine(file, i + 1, fmt::format("the header has no column '{}'", column));
        }
        continue;
      }
      if (!column.empty())
        throw InputError::AtLine(file, i + 1, fmt::format("--column {} needs a header line", column));
    }
    if (*index >= fields.size()) throw InputError::AtLine(file, i + 1, fmt::format("has no column {}", *index + 1));
    const std::optional<double> value = Number(fields[*index]);
    if (!value) throw InputError::AtLine(file, i + 1, fmt::format("'{}' is not a number", fields[*index]));
    if (!std::isfinite(*value))
      throw InputError::AtLine(file, i + 1, fmt::format("{} is not a finite number", fields[*index]));
    values.push_back(*value);
  }
  return values;
}

template <typename T>
T Choice(std::optional<T> parsed, const char* flag, const std::string& text, const char* choices) {
  if (!parsed) throw InputError(flag, fmt::format("'{}' is not one of {}", text, choices));
  return *parsed;
}

// JSON has no infinity: a non-finite value (a degenerate t) is written as null.
nlohmann::json Finite(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

std::string MethodText(const stats::WilcoxonResult& w, stats::WilcoxonMethod asked) {
  std::string text(ToString(w.method));
  if (asked == stats::WilcoxonMethod::kAuto) text += ", chosen by the auto rule of scipy 1.15";
  if (w.method == stats::WilcoxonMethod::kApprox) {
    text += w.correction ? ", with continuity correction" : ", no continuity correction";
  }
  return text;
}

void Paired(const PairedFlags& flags) {
  const auto alternative = Choice(stats::ParseAlternative(flags.alternative), "--alternative", flags.alternative,
                                  "two-sided, less, greater");
  stats::WilcoxonOptions options;
  options.alternative = alternative;
  options.zero_method =
      Choice(stats::ParseZeroMethod(flags.zero_method), "--zero-method", flags.zero_method, "wilcox, pratt, zsplit");
  options.method = Choice(stats::ParseWilcoxonMethod(flags.wilcoxon_method), "--wilcoxon-method", flags.wilcoxon_method,
                          "auto, exact, permutation, approx");
  options.correction = flags.correction;
  if (!(flags.confidence > 0.0 && flags.confidence < 1.0))
    throw InputError("--confidence", fmt::format("{} is not in (0, 1)", flags.confidence));

  const std::vector<double> a = ReadSample(flags.a, flags.column);
  const std::vector<double> b = ReadSample(flags.b, flags.column);
  if (a.size() != b.size()) {
    throw InputError("", fmt::format("{} has {} values and {} has {}; paired samples need one value of each per pair",
                                     flags.a, a.size(), flags.b, b.size()));
  }
  if (a.size() < 2) throw InputError(flags.a, fmt::format("needs at least 2 pairs, has {}", a.size()));
  bool all_zero = true;
  for (std::size_t i = 0; i < a.size(); ++i) all_zero = all_zero && a[i] - b[i] == 0.0;
  if (all_zero) {
    throw InputError("", fmt::format("every difference {} - {} is 0 ({} pairs): neither test is defined "
                                     "(t is 0/0, no non-zero difference to rank)",
                                     flags.a, flags.b, a.size()));
  }

  const stats::TTestResult t = stats::PairedTTest(a, b, alternative, flags.confidence);
  const stats::WilcoxonResult w = stats::Wilcoxon(a, b, options);
  const double dz = stats::CohensDz(a, b);
  if (t.degenerate) fmt::print(stderr, "eqbench: warning: t-test: {}\n", t.message);

  if (flags.json) {
    const nlohmann::json out = {{"n", t.n},
                                {"t_test",
                                 {{"t", Finite(t.t)},
                                  {"df", t.df},
                                  {"p", Finite(t.p)},
                                  {"mean_diff", t.mean_diff},
                                  {"ci_low", Finite(t.ci_low)},
                                  {"ci_high", Finite(t.ci_high)}}},
                                {"wilcoxon",
                                 {{"statistic", w.statistic},
                                  {"r_plus", w.r_plus},
                                  {"r_minus", w.r_minus},
                                  {"p", w.p},
                                  {"method", ToString(w.method)},
                                  {"zero_method", ToString(w.zero_method)},
                                  {"correction", w.correction}}},
                                {"cohens_dz", Finite(dz)}};
    fmt::print("{}\n", out.dump());
    return;
  }
  const std::string side = std::string(ToString(alternative));
  fmt::print("paired samples   n = {} pairs, d = A - B (A = {}, B = {})\n", t.n, flags.a, flags.b);
  fmt::print("mean difference  {:.6g}, {:g}% CI [{:.6g}, {:.6g}] ({} t interval)\n", t.mean_diff,
             100.0 * flags.confidence, t.ci_low, t.ci_high, side);
  fmt::print("paired t-test    t = {:.6g}, df = {:g}, p = {:.6g} ({})\n", t.t, t.df, t.p, side);
  fmt::print("Wilcoxon         W = {:g} ({}), R+ = {:g}, R- = {:g}, p = {:.6g} ({})\n", w.statistic,
             alternative == stats::Alternative::kTwoSided ? "min(R+, R-)" : "R+", w.r_plus, w.r_minus, w.p, side);
  fmt::print("                 method: {}; zeros: {} ({} of {} differences are 0)\n", MethodText(w, options.method),
             ToString(w.zero_method), w.n_zero, w.n);
  if (!w.message.empty()) fmt::print("                 note: {}\n", w.message);
  fmt::print("Cohen's d_z      {:.6g} (mean / SD of the differences)\n", dz);
}

}  // namespace

void AddStatsCommands(CLI::App& app) {
  CLI::App* stats_cmd = app.add_subcommand("stats", "Statistical tests on samples");
  stats_cmd->require_subcommand(1);
  auto* paired = stats_cmd->add_subcommand(
      "paired", "Paired t-test, Wilcoxon signed-rank test and Cohen's d_z of A - B (one value per CSV line)");
  auto flags = std::make_shared<PairedFlags>();
  paired->add_option("--a", flags->a, "CSV of sample A: one number per line, or a table with --column")->required();
  paired->add_option("--b", flags->b, "CSV of sample B, paired with A line by line")->required();
  paired->add_option("--column", flags->column, "Column named in the header line (default: the first column)");
  paired->add_option("--alternative", flags->alternative, "two-sided, less (A < B) or greater (A > B)")
      ->default_val("two-sided");
  paired->add_option("--zero-method", flags->zero_method, "Zero differences: wilcox (drop), pratt or zsplit")
      ->default_val("wilcox");
  paired
      ->add_option("--wilcoxon-method", flags->wilcoxon_method,
                   "auto (scipy 1.15's rule), exact, permutation or approx (normal)")
      ->default_val("auto");
  paired->add_flag("--correction", flags->correction, "Continuity correction of the normal approximation");
  paired->add_option("--confidence", flags->confidence, "Level of the t interval of the mean difference")
      ->default_val(0.95);
  paired->add_flag("--json", flags->json, "Print one JSON object");
  paired->callback([flags] { Paired(*flags); });
}

}  // namespace eqbench::cli
