// Data: return_distribution_<eq>.dat, one block per series: i tau predicted empirical (the first ok
// trial, lowest repetition, that recorded both; standardized reward units of the plugin).
#include "return_distribution_figure.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <map>

#include "eqbench/sdk/metrics.hpp"

namespace eqbench::plots {

namespace {

constexpr std::string_view kPredicted = sdk::metrics::kReturnQuantilePrefix;
constexpr std::string_view kEmpirical = sdk::metrics::kEmpiricalReturnQuantilePrefix;

// right_px: room for the key, whose entries are "<row label>: empirical" (up to ~45 characters).
constexpr PanelGrid kPanel{.rows = 1,
                           .columns = 1,
                           .panel_width_px = 620,
                           .panel_height_px = 380,
                           .left_px = 80,
                           .right_px = 400,
                           .bottom_px = 70,
                           .top_px = 60,
                           .gap_x_px = 0,
                           .gap_y_px = 0};

// The index i of "<prefix><i>", or 0.
int IndexOf(std::string_view metric, std::string_view prefix) {
  if (!metric.starts_with(prefix)) return 0;
  int i = 0;
  const std::string_view digits = metric.substr(prefix.size());
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), i);
  return error == std::errc() && end == digits.data() + digits.size() && i > 0 ? i : 0;
}

}  // namespace

bool IsReturnDistributionMetric(std::string_view metric) {
  return IndexOf(metric, kPredicted) > 0 || IndexOf(metric, kEmpirical) > 0;
}

FigureOrSkip ReturnDistributionFigure(const EqualizerRun& run, const StoredRun& stored) {
  const std::string name = "return_distribution_" + run.equalizer;
  std::string data = "# i tau predicted empirical  (quantiles at tau = (2i - 1) / 2N, standardized reward)\n";
  std::string plot;
  std::size_t block = 0;
  for (std::size_t k = 0; k < run.series.size(); ++k) {
    for (const std::vector<store::CurvePoint>& curve : run.series[k].curves) {
      std::map<int, std::pair<double, double>> quantiles;  // i -> (predicted, empirical)
      std::map<int, int> seen;
      for (const store::CurvePoint& p : curve) {
        if (const int i = IndexOf(p.metric, kPredicted)) quantiles[i].first = p.value, seen[i] |= 1;
        if (const int i = IndexOf(p.metric, kEmpirical)) quantiles[i].second = p.value, seen[i] |= 2;
      }
      if (quantiles.empty()) continue;
      const int n = quantiles.rbegin()->first;
      if (static_cast<int>(quantiles.size()) != n ||
          std::any_of(seen.begin(), seen.end(), [](auto& s) { return s.second != 3; }))
        continue;  // an incomplete record is not drawn
      if (block > 0) data += "\n\n";
      data += fmt::format("# block {}: series {}: {}\n", block, k, run.series[k].label);
      for (const auto& [i, values] : quantiles)
        data += fmt::format("{} {} {} {}\n", i, NumberText((2.0 * i - 1.0) / (2.0 * n)), NumberText(values.first),
                            NumberText(values.second));
      plot += fmt::format(
          "{}\"{}.dat\" index {} using 2:3 with linespoints pt 7 ps 0.5 lc rgb \"{}\" title {}, \\\n"
          "       \"{}.dat\" index {} using 2:4 with linespoints pt 6 ps 0.6 dt 2 lc rgb \"{}\" title {}",
          block > 0 ? ", \\\n       " : "", name, block, SeriesColour(k),
          GnuplotQuote(run.series[k].label + ": critic"), name, block, SeriesColour(k),
          GnuplotQuote(run.series[k].label + ": empirical"));
      ++block;
      break;  // the first trial of the series
    }
  }
  if (block == 0)
    return {std::nullopt, {name, "no trial recorded a return distribution (dr-ib-a2c records one after Fit)"}};
  PanelGrid grid = kPanel;
  std::string body =
      grid.Start(fmt::format("Return distribution of a training state, {}", EqualizerTitle(run.equalizer)));
  body += fmt::format(
      "{}  set xlabel \"quantile level τ\"\n  set ylabel \"return (standardized reward)\"\n"
      "  set xrange [0:1]\n  set grid lc rgb \"#E6E6E6\"\n  plot {}\n  unset multiplot",
      grid.KeyBesideTheFigure(), plot);
  Figure figure{.name = name,
                .title = fmt::format("Return distribution of a state, {}", EqualizerTitle(run.equalizer)),
                .caption = fmt::format(
                    "For one training state drawn after Fit, the quantile critic's return quantiles pooled over the "
                    "policy's action draws (solid) against the quantiles of the standardized rewards those actions got "
                    "(dashed), at tau = (2i - 1) / 2N; the first ok trial of each of {} series that recorded it.",
                    block),
                .script = {},
                .data = {{name + ".dat", data}}};
  return WithScript(std::move(figure), stored, grid.width_px(), grid.height_px(), body);
}

}  // namespace eqbench::plots
