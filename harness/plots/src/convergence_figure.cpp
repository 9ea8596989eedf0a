// The training figure: every training curve the learning rows' trials stored (the training_curve
// table), one panel per metric in a grid, one line per series: the mean over its ok trials (seeds) at
// each epoch, with a band from the smallest to the largest trial's value. A metric each trial
// records once (a one-shot metric: the adversarial check, the certified radius) is drawn as one
// point per series with a bar from the smallest to the largest trial, not as a line joining trials.
// The search rows' best-so-far traces are drawn by the fixed-budget figure (anytime_figures.cpp).
// Panels: the validation mean and CVaR first, then the other metrics by name.
// Data: NAME.dat, one block per (metric, series): step mean min max n (n: trials with a finite
// value at that step; a NaN value, a diverged loss, is left out of the mean and the band); a
// one-shot metric's block has one line, its step the series' index.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>

#include "eqbench/sdk/metrics.hpp"
#include "report_figures.hpp"
#include "return_distribution_figure.hpp"

namespace eqbench::plots {

namespace {

constexpr PanelGrid kPanel{.rows = 1,
                           .columns = 3,
                           .panel_width_px = 400,
                           .panel_height_px = 210,
                           .left_px = 80,
                           .right_px = 320,
                           .bottom_px = 60,
                           .top_px = 80,
                           .gap_x_px = 80,
                           .gap_y_px = 95};

struct StepValues {
  double sum = 0.0, min = 0.0, max = 0.0;
  std::size_t n = 0;
  void Add(double value) {
    if (!std::isfinite(value)) return;
    min = n == 0 ? value : std::min(min, value);
    max = n == 0 ? value : std::max(max, value);
    sum += value;
    ++n;
  }
};

// Every series' steps of `metric`, across its trials.
std::map<std::int64_t, StepValues> CurveOverSeeds(const Series& series, const std::string& metric) {
  std::map<std::int64_t, StepValues> steps;
  for (const std::vector<store::CurvePoint>& curve : series.curves) {
    for (const store::CurvePoint& point : curve)
      if (point.metric == metric) steps[point.step].Add(point.value);
  }
  return steps;
}

// A metric no trial recorded more than once.
bool IsOneShot(const std::vector<Series>& series, const std::string& metric) {
  for (const Series& s : series)
    for (const std::vector<store::CurvePoint>& curve : s.curves)
      if (std::count_if(curve.begin(), curve.end(), [&](const store::CurvePoint& p) { return p.metric == metric; }) > 1)
        return false;
  return true;
}

// A metric's title and axis in words: the ones eqbench's plugins record, else its name with spaces.
std::pair<std::string, std::string> MetricWords(const std::string& metric) {
  // The validator's "improvement" is the gain of the row's own objective over the centre parameters,
  // not the tables' percentage: mV·ps for a row on the true eye, the proxy's reward units for a row on
  // a latent proxy (whose curves then sit near 0 on an axis the eye rows scale).
  constexpr const char* kGain = "gain on the row's objective (eye: mV·ps)";
  namespace m = sdk::metrics;
  static const std::map<std::string_view, std::pair<std::string, std::string>> kKnown = {
      {m::kValidationMeanImprovement, {"Validation: mean gain over the centre parameters", kGain}},
      {m::kValidationCvarImprovement, {"Validation: lower-tail CVaR of that gain", kGain}},
      {m::kElapsedSeconds, {"Training time so far", "seconds"}},
      {m::kFgsmCleanImprovement, {"Validation gain, clean states", kGain}},
      {m::kFgsmImprovement, {"Validation gain under an FGSM attack", kGain}},
      {m::kCertifiedRadius, {"Certified radius", "latent-state distance"}},
      {m::kActorLoss, {"Actor loss", "loss (the plugin's units)"}},
      {m::kCriticLoss, {"Critic loss", "loss (the plugin's units)"}},
      {m::kMeanReward, {"Mean reward of the epoch's episodes", "reward (the plugin's units)"}},
      {m::kReturnKl, {"KL of rewards against the critic's return distribution", "nats"}},
      {m::kKlPosteriorPrior, {"KL of the policy posterior from its prior", "nats"}},
      {m::kPolicyLipschitzBound, {"Lipschitz bound of the policy", "action change per state change"}},
  };
  if (const auto known = kKnown.find(metric); known != kKnown.end()) return known->second;
  std::string words = metric;
  std::replace(words.begin(), words.end(), '_', ' ');
  if (!words.empty()) words[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(words[0])));
  return {words, "value (the plugin's units)"};
}

}  // namespace

FigureOrSkip ConvergenceFigure(const EqualizerRun& run, const StoredRun& stored, const ReportPlotOptions& /*options*/) {
  const std::string name = "convergence_" + run.equalizer;
  // The validation curves first (what early stopping and the tables judge), then the rest by name.
  std::set<std::pair<int, std::string>> metrics;
  for (const Series& s : run.series)
    for (const std::vector<store::CurvePoint>& curve : s.curves)
      for (const store::CurvePoint& point : curve)
        if (!IsReturnDistributionMetric(point.metric) && point.metric != sdk::metrics::kBestSoFarImprovement)
          metrics.emplace(point.metric == sdk::metrics::kValidationMeanImprovement   ? 0
                          : point.metric == sdk::metrics::kValidationCvarImprovement ? 1
                                                                                     : 2,
                          point.metric);
  if (metrics.empty())
    return {std::nullopt,
            {name,
             "no learning row stored a training curve (the search rows' best-so-far traces are drawn in the "
             "fixed_budget figures)"}};

  std::string data = "# Curves per metric and series over the series' ok trials (seeds).\n# step mean min max n\n";
  struct Panel {
    std::string settings;  // title, axes
    std::string lines;     // the plot command's arguments
  };
  std::vector<Panel> panels;
  std::size_t block = 0, trials = 0, one_shot = 0;
  std::set<std::size_t> keyed;  // the series that drew something
  for (const auto& [priority, metric] : metrics) {
    const bool once = IsOneShot(run.series, metric);
    std::string lines;
    std::size_t one_shot_points = 0;  // a one-shot metric's points sit at 1, 2, ... in series order
    std::int64_t last_step = 0;
    for (std::size_t k = 0; k < run.series.size(); ++k) {
      const Series& s = run.series[k];
      const std::map<std::int64_t, StepValues> steps = CurveOverSeeds(s, metric);
      // A series without one finite value of the metric has no line (gnuplot refuses an empty plot).
      if (std::none_of(steps.begin(), steps.end(), [](const auto& step) { return step.second.n > 0; })) continue;
      if (block > 0) data += "\n\n";
      data +=
          fmt::format("# block {}: metric {}, series {}: {}, {} trials{}\n", block, metric, k, s.label, s.curves.size(),
                      once ? " (one value per trial: step = the position among the rows that have it)" : "");
      const SeriesStyle style = StyleOf(k);
      keyed.insert(k);
      if (!lines.empty()) lines += ", \\\n       ";
      if (once) {
        StepValues all;  // each trial's one value
        for (const std::vector<store::CurvePoint>& curve : s.curves)
          for (const store::CurvePoint& point : curve)
            if (point.metric == metric) all.Add(point.value);
        data += fmt::format("{} {} {} {} {}\n", ++one_shot_points, NumberText(all.sum / all.n), NumberText(all.min),
                            NumberText(all.max), all.n);
        lines += fmt::format("\"{}.dat\" index {} using 1:2:3:4 with yerrorbars {} ps 1.5 lw 1.5 notitle", name, block,
                             style.Line());
      } else {
        last_step = std::max(last_step, steps.rbegin()->first);
        for (const auto& [step, values] : steps) {
          if (values.n == 0) {
            data += fmt::format("{} NaN NaN NaN 0\n", step);
            continue;
          }
          data += fmt::format("{} {} {} {} {}\n", step, NumberText(values.sum / values.n), NumberText(values.min),
                              NumberText(values.max), values.n);
        }
        lines += fmt::format(
            "\"{0}.dat\" index {1} using 1:3:4 with filledcurves lc rgb \"{2}\" notitle, \\\n"
            "       \"{0}.dat\" index {1} using 1:2 with linespoints {3} lw 2 pi 10 ps 0.8 notitle",
            name, block, style.colour, style.Line());
      }
      ++block;
    }
    if (lines.empty()) continue;
    one_shot += once ? 1 : 0;
    const auto [title, unit] = MetricWords(metric);
    panels.push_back(
        {fmt::format("  set title {}\n  set ylabel {}\n{}", GnuplotQuote(once ? title + " (once per trial)" : title),
                     GnuplotQuote(unit),
                     once ? fmt::format("  set xrange [0.5:{}]\n  unset xtics\n  unset xlabel\n",
                                        NumberText(one_shot_points + 0.5))
                          // whole epochs: a short run's axis would otherwise show 1.5, 2.5
                          : fmt::format("  set autoscale x\n  set xtics {}\n  set xlabel \"training epoch\"\n",
                                        last_step <= 12 ? "1" : "autofreq")),
         lines});
  }
  if (panels.empty()) return {std::nullopt, {name, "every stored curve value is NaN"}};
  for (std::size_t k : keyed) trials += run.series[k].curves.size();
  PanelGrid grid = kPanel;
  grid.columns = static_cast<int>(std::min<std::size_t>(panels.size(), kPanel.columns));
  grid.rows = static_cast<int>((panels.size() + grid.columns - 1) / grid.columns);
  grid.FitKey(keyed.size());
  std::string body =
      grid.Start(fmt::format("Training curves, {} (mean over seeds; band and bars: smallest to largest trial)",
                             EqualizerTitle(run.equalizer)));
  body +=
      grid.KeyBesideTheFigure() + "  set grid lc rgb \"#E6E6E6\"\n  set style fill transparent solid 0.2 noborder\n";
  // The key: one entry per series that drew something, in its style.
  std::string key;
  for (std::size_t k : keyed)
    key += fmt::format("{}NaN with linespoints {} lw 2 title {}", key.empty() ? "" : ", ", StyleOf(k).Line(),
                       GnuplotQuote(run.series[k].label));
  for (std::size_t p = 0; p < panels.size(); ++p) {
    // The last panel carries the figure's key (in the right margin: gnuplot wraps a key into columns
    // where it would reach below its panel's bottom); every curve itself is untitled.
    const bool last = p + 1 == panels.size();
    body += panels[p].settings + "  plot " + (last ? key + ", \\\n       " : "") + panels[p].lines + "\n";
  }
  body += "  unset multiplot";

  Figure figure{
      .name = name,
      .title = fmt::format("Training curves, {}", EqualizerTitle(run.equalizer)),
      .caption = fmt::format(
          "Every training curve the {} ok trials stored, one panel per metric: per learning row the mean over "
          "its trials (seeds) at each epoch with a band from the smallest to the largest trial. {} metric(s) "
          "each trial records once are drawn as one point per row with a bar from the smallest to the largest "
          "trial. The search rows' best-so-far traces are in the fixed-budget figures.",
          trials, one_shot),
      .script = {},
      .data = {{name + ".dat", data}}};
  return WithScript(std::move(figure), stored, grid.width_px(), grid.height_px(), body);
}

}  // namespace eqbench::plots
