// The distribution figure: a histogram of every window's improvement per series, one panel per
// series in a grid of up to three columns over a shared range, with the worst-alpha tail (at or below VaR_alpha) shaded
// and lines at the mean and at CVaR_alpha (the tables' Worst-10% for alpha = 0.1) -- the paper's distribution
// comparison. Data: NAME.dat (one block per series: bin_low bin_high bin_centre count fraction
// tail_count, tail_count the windows of the bin at or below VaR) and NAME_stats.dat (one line per
// series: n, mean, VaR, CVaR).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "eqbench/stats/descriptive.hpp"
#include "report_figures.hpp"

namespace eqbench::plots {

namespace {

// One panel per series, its two title lines above it, the x axis labelled under each column's last.
constexpr PanelGrid kPanel{.rows = 1,
                           .columns = 3,
                           .panel_width_px = 360,
                           .panel_height_px = 170,
                           .left_px = 70,
                           .right_px = 230,
                           .bottom_px = 60,
                           .top_px = 100,
                           .gap_x_px = 60,
                           .gap_y_px = 90};

struct Bins {
  double low = 0.0, width = 1.0;
  int count = 1;
  double high() const { return low + width * count; }
  int Of(double x) const { return std::clamp(static_cast<int>(std::floor((x - low) / width)), 0, count - 1); }
};

// Equal bins over the range of every series' values (a range of one value is widened to 1 %).
Bins SharedBins(const std::vector<const Series*>& series, int count) {
  double low = series.front()->improvements.front(), high = low;
  for (const Series* s : series) {
    const auto [min, max] = std::minmax_element(s->improvements.begin(), s->improvements.end());
    low = std::min(low, *min);
    high = std::max(high, *max);
  }
  if (high - low < 1e-9) {
    low -= 0.5;
    high += 0.5;
  }
  return {low, (high - low) / count, count};
}

}  // namespace

FigureOrSkip DistributionFigure(const EqualizerRun& run, const StoredRun& stored, const ReportPlotOptions& options) {
  const std::string name = "distribution_" + run.equalizer;
  std::vector<const Series*> drawn;
  std::vector<std::size_t> colour_of;
  for (std::size_t i = 0; i < run.series.size(); ++i) {
    if (run.series[i].improvements.empty()) continue;
    drawn.push_back(&run.series[i]);
    colour_of.push_back(i);
  }
  if (drawn.empty()) return {std::nullopt, {name, "no window with an improvement (every raw area is below the floor)"}};

  const Bins bins = SharedBins(drawn, options.histogram_bins);
  const std::string alpha_pct = NumberText(100.0 * options.tail_alpha);
  std::string histogram = fmt::format(
      "# Improvement (%) of every scored window per series, {} bins of {} %.\n"
      "# bin_low bin_high bin_centre count fraction tail_count (tail: at or below VaR)\n",
      bins.count, NumberText(bins.width));
  std::string summary =
      fmt::format("# series n mean_pct var_pct cvar_pct alpha excluded label  (VaR and CVaR: lower tail at alpha)\n");
  PanelGrid grid = kPanel;
  grid.columns = static_cast<int>(std::min<std::size_t>(drawn.size(), kPanel.columns));
  grid.rows = static_cast<int>((drawn.size() + grid.columns - 1) / grid.columns);
  std::string body = grid.Start(
      fmt::format("Per-window improvement, {} (worst {} % shaded)", EqualizerTitle(run.equalizer), alpha_pct));
  body += fmt::format(
      "  set xrange [{}:{}]\n  set ylabel \"windows\"\n  set style fill solid 0.7 noborder\n"
      "{}  set grid ytics lc rgb \"#E6E6E6\"\n",
      NumberText(bins.low), NumberText(bins.high()), grid.KeyBesideTheFigure());
  std::size_t windows_total = 0;
  for (std::size_t k = 0; k < drawn.size(); ++k) {
    const Series& s = *drawn[k];
    const double mean = stats::Mean(s.improvements);
    const double var = stats::LowerTailVar(s.improvements, options.tail_alpha);
    const double cvar = stats::LowerTailCvar(s.improvements, options.tail_alpha);
    std::vector<std::size_t> counts(bins.count, 0), tail_counts(bins.count, 0);
    for (const double x : s.improvements) {
      ++counts[bins.Of(x)];
      if (x <= var) ++tail_counts[bins.Of(x)];
    }
    if (k > 0) histogram += "\n\n";
    histogram += fmt::format("# series {}: {}\n", k, s.label);
    for (int b = 0; b < bins.count; ++b) {
      const double low = bins.low + b * bins.width;
      histogram += fmt::format("{} {} {} {} {} {}\n", NumberText(low), NumberText(low + bins.width),
                               NumberText(low + bins.width / 2), counts[b],
                               NumberText(static_cast<double>(counts[b]) / s.improvements.size()), tail_counts[b]);
    }
    summary += fmt::format("{} {} {} {} {} {} {} {}\n", k, s.improvements.size(), NumberText(mean), NumberText(var),
                           NumberText(cvar), NumberText(options.tail_alpha), s.no_improvement, GnuplotQuote(s.label));
    windows_total += s.windows;

    const std::string colour = SeriesColour(colour_of[k]);
    const std::size_t highest = *std::max_element(counts.begin(), counts.end());
    body += fmt::format("  unset object\n  unset arrow\n  set yrange [0:{}]\n  set ytics {}\n",
                        highest + 1 + highest / 10, std::max<std::size_t>(1, (highest + 4) / 5));
    body += fmt::format(
        "  set object 1 rect from first {}, graph 0 to first {}, graph 1 fc rgb \"#BBBBBB\" "
        "fs transparent solid 0.35 noborder behind\n",
        NumberText(bins.low), NumberText(var));
    body += fmt::format(
        "  set arrow 1 from first {0}, graph 0 to first {0}, graph 1 nohead lc rgb \"#B03A2E\" lw 2 front\n",
        NumberText(cvar));
    body += fmt::format(
        "  set arrow 2 from first {0}, graph 0 to first {0}, graph 1 nohead lc rgb \"#222222\" lw 1.5 dt 2 front\n",
        NumberText(mean));
    body += fmt::format("  set title {}\n",
                        GnuplotQuote(fmt::format("{}\nn = {}, mean {:.2f} %, worst {} % (CVaR) {:.2f} %", s.label,
                                                 s.improvements.size(), mean, alpha_pct, cvar)));
    // Only the lowest panel of each column names the x axis; the first panel carries the key.
    body += k + grid.columns >= drawn.size() ? "  set xlabel \"window-area improvement (%)\"\n" : "  unset xlabel\n";
    body += fmt::format(
        "  plot \"{0}.dat\" index {1} using 3:4:($2-$1) with boxes lc rgb \"{2}\" {3}, \\\n"
        "       \"{0}.dat\" index {1} using 3:6:($2-$1) with boxes fs solid 0.85 lc rgb \"#555555\" {4}",
        name, k, colour, k == 0 ? "title \"windows (row colour)\"" : "notitle",
        k == 0 ? "title " + GnuplotQuote("worst " + alpha_pct + " %") : std::string("notitle"));
    body +=
        k == 0
            ? ", \\\n       NaN with lines lc rgb \"#B03A2E\" lw 2 title \"CVaR\", NaN with lines lc rgb \"#222222\" "
              "lw 1.5 dt 2 title \"mean\"\n  unset key\n"
            : "\n";
  }
  body += "  unset multiplot";

  Figure figure{
      .name = name,
      .title = fmt::format("Per-window improvement, {}", EqualizerTitle(run.equalizer)),
      .caption = fmt::format(
          "Histogram of the window-area improvement (%) of every scored window, pooled over each method's ok "
          "trials (seeds), {} windows in all; {} bins of {:.3g} % over a shared range. Dark bars: the worst {} % "
          "of the windows (at or below VaR), over a grey band up to VaR; red line: CVaR at alpha = {} (the tables' "
          "Worst-10% for 0.1); dashed: the mean. "
          "Windows whose raw area is below the floor have no percentage and are left out (counted in {}_stats.dat).",
          windows_total, bins.count, bins.width, alpha_pct, NumberText(options.tail_alpha), name),
      .script = {},
      .data = {{name + ".dat", histogram}, {name + "_stats.dat", summary}}};
  return WithScript(std::move(figure), stored, grid.width_px(), grid.height_px(), body);
}

}  // namespace eqbench::plots
