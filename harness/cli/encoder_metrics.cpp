#include "encoder_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <fmt/format.h>

#include "eqbench/datasets/random.hpp"
#include "eqbench/equalizers/equalizer.hpp"
#include "eqbench/latent/training_data.hpp"
#include "eqbench/runner/eye_objective.hpp"
#include "eqbench/runner/latent_objective.hpp"
#include "eqbench/runner/window_objectives.hpp"
#include "eqbench/stats/clustering.hpp"
#include "eqbench/stats/correlation.hpp"

namespace eqbench::cli {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
// Probabilities are clipped here before the log: a classifier that is sure and wrong costs 23 bits, not infinity.
constexpr double kMinProbability = 1e-7;

double Entropy2(double p) {
  if (p <= 0.0 || p >= 1.0) return 0.0;
  return -(p * std::log2(p) + (1.0 - p) * std::log2(1.0 - p));
}

std::vector<double> AverageRanks(const std::vector<double>& x) {
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> ranks(x.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && x[order[j + 1]] == x[order[i]]) ++j;
    for (std::size_t k = i; k <= j; ++k) ranks[order[k]] = 0.5 * static_cast<double>(i + j) + 1.0;
    i = j + 1;
  }
  return ranks;
}

// E_d KL(N(mu_d, s2_d) || N(m, v)) in bits, with N(m, v) the diagonal Gaussian matching the
// aggregate posterior's moments: an upper bound on I(Z; D) for the stochastic encoder N(mu_d, s2_d).
double MutualInformationUpperBits(const std::vector<float>& mean, const std::vector<double>& variance,
                                  std::size_t dim) {
  const std::size_t n = mean.size() / dim;
  double kl = 0.0;
  for (std::size_t k = 0; k < dim; ++k) {
    double m = 0.0, mean_variance = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      m += mean[i * dim + k] / static_cast<double>(n);
      mean_variance += variance[i * dim + k] / static_cast<double>(n);
    }
    double spread = 0.0;
    for (std::size_t i = 0; i < n; ++i) spread += std::pow(mean[i * dim + k] - m, 2) / static_cast<double>(n);
    const double v = spread + mean_variance;
    for (std::size_t i = 0; i < n; ++i) {
      const double s2 = std::max(variance[i * dim + k], 1e-30);
      kl += 0.5 * (s2 / v + std::pow(mean[i * dim + k] - m, 2) / v - 1.0 + std::log(v / s2)) / static_cast<double>(n);
    }
  }
  return kl / std::log(2.0);
}

struct Fidelity {
  double pooled = kNan;
  double within = kNan;
  std::size_t pairs = 0;
  std::size_t closed = 0;  // pairs whose equalized eye has no window (area 0)
};

// The proxy's improvement (D(raw) - D(eq)) / D(raw) against the true eye's improvement (%) for
// random parameter vectors on held-out raw windows.
Fidelity MeasureFidelity(const latent::LatentModel& model, const Dataset& dataset,
                         const EncoderMetricsOptions& options) {
  latent::WindowSetOptions cut;
  cut.units = options.units;
  cut.windows_per_unit = options.fidelity_windows_per_unit;
  cut.length = model.input_length();
  cut.equalized_per_window = 0;
  cut.validation_fraction = 0.0;
  const latent::TrainingWindows windows = latent::BuildTrainingWindows(dataset, cut);
  runner::LatentObjectiveOptions objective_options;
  objective_options.reward = latent::Reward::kImprovement;
  objective_options.mc_samples = options.mc_samples;
  const runner::LatentEvaluator evaluator(model, objective_options);
  const eye::EyeOptions eye_options = runner::EyeOptionsOf(dataset);
  const std::size_t dim = static_cast<std::size_t>(equalizers::MakeEqualizer(options.fidelity_equalizer)->num_params());
  Rng rng(StreamSeed(options.seed, 0, "latent-fidelity"));
  std::vector<double> proxy_all, eye_all;
  std::vector<double> within;
  std::size_t closed = 0;
  for (std::size_t w = 0; w < windows.train.count(); ++w) {
    const std::span<const float> raw = windows.train.window(w);
    runner::LatentObjective proxy(raw, options.fidelity_equalizer, eye_options, evaluator, options.seed + w,
                                  options.fidelity_vectors);
    runner::EyeObjective truth(raw, options.fidelity_equalizer, eye_options, options.fidelity_vectors);
    std::vector<double> points(options.fidelity_vectors * dim);
    for (double& x : points) x = rng.Uniform();
    std::vector<double> proxy_values(options.fidelity_vectors), areas(options.fidelity_vectors);
    proxy.Evaluate(points, proxy_values);
    truth.Evaluate(points, areas);
    const double raw_area = eye::AnalyzeEye(raw, eye_options).window_area_mv_ps;
    std::vector<double> p, e;
    for (std::size_t i = 0; i < options.fidelity_vectors; ++i) {
      const std::optional<double> improvement = eye::ImprovementPercent(raw_area, areas[i]);
      if (!improvement || !std::isfinite(proxy_values[i])) continue;
      p.push_back(proxy_values[i]);
      e.push_back(*improvement);
      if (areas[i] <= 0.0) ++closed;
    }
    if (const double rho = Spearman(p, e); std::isfinite(rho)) within.push_back(rho);
    proxy_all.insert(proxy_all.end(), p.begin(), p.end());
    eye_all.insert(eye_all.end(), e.begin(), e.end());
  }
  Fidelity f;
  f.pairs = proxy_all.size();
  f.closed = closed;
  f.pooled = Spearman(proxy_all, eye_all);
  if (!within.empty())
    f.within = std::accumulate(within.begin(), within.end(), 0.0) / static_cast<double>(within.size());
  return f;
}

nlohmann::json Number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

}  // namespace

double Spearman(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 3) return kNan;
  try {
    return stats::Pearson(AverageRanks(x), AverageRanks(y)).r;
  } catch (const std::invalid_argument&) {
    return kNan;  // a constant side: no rank correlation
  }
}

nlohmann::json EncoderMetrics::ToJson() const {
  return {{"kind", kind},
          {"windows", windows},
          {"valid_fraction", valid_fraction},
          {"silhouette", Number(silhouette)},
          {"reconstruction_mse", Number(reconstruction_mse)},
          {"accuracy", Number(accuracy)},
          {"mi_zy_lower_bits", Number(mi_zy_lower_bits)},
          {"mi_zd_upper_bits", Number(mi_zd_upper_bits)},
          {"fidelity_spearman", Number(fidelity_spearman)},
          {"fidelity_spearman_within_window", Number(fidelity_spearman_within)},
          {"fidelity_pairs", fidelity_pairs},
          {"fidelity_closed_fraction", Number(fidelity_closed_fraction)}};
}

EncoderMetrics MeasureEncoder(const latent::LatentModel& model, const Dataset& dataset,
                              const EncoderMetricsOptions& options, HeldOutLatents* latents) {
  latent::WindowSetOptions cut;
  cut.units = options.units;
  cut.windows_per_unit = options.windows_per_unit;
  cut.length = model.input_length();
  cut.equalized_per_window = options.equalized_per_window;
  cut.validation_fraction = 0.0;
  cut.seed = options.seed;
  const latent::WindowSet held_out = latent::BuildTrainingWindows(dataset, cut).train;
  const std::size_t n = held_out.count();
  const std::size_t l = model.latent_dim();

  EncoderMetrics m;
  m.kind = std::string(latent::KindName(model.config().kind));
  m.windows = n;
  m.valid_fraction = held_out.valid_fraction();
  std::vector<float> mean, log_variance;
  model.EncodeGaussian(held_out.samples, &mean, &log_variance);

  std::vector<int> labels(held_out.valid.begin(), held_out.valid.end());
  const bool both = m.valid_fraction > 0.0 && m.valid_fraction < 1.0;
  m.silhouette = both ? stats::Silhouette(std::vector<double>(mean.begin(), mean.end()), l, labels) : kNan;
  const std::vector<double> errors = model.ReconstructionError(held_out.samples);
  m.reconstruction_mse = std::accumulate(errors.begin(), errors.end(), 0.0) / static_cast<double>(n);

  const std::vector<float> p = model.PredictValidity(mean);
  double correct = 0.0, cross_entropy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool valid = held_out.valid[i] != 0;
    correct += (p[i] >= 0.5) == valid ? 1.0 : 0.0;
    const double q = std::clamp(valid ? static_cast<double>(p[i]) : 1.0 - p[i], kMinProbability, 1.0);
    cross_entropy -= std::log2(q) / static_cast<double>(n);
  }
  m.accuracy = correct / static_cast<double>(n);
  m.mi_zy_lower_bits = Entropy2(m.valid_fraction) - cross_entropy;

  // The stochastic encoder: the MC-dropout spread, plus the ib encoder's own variance.
  const latent::McStats mc = latent::McDropout(model, options.mc_samples, options.seed).Encode(held_out.samples);
  std::vector<double> variance(mc.spread.size());
  for (std::size_t i = 0; i < variance.size(); ++i)
    variance[i] = static_cast<double>(mc.spread[i]) * mc.spread[i] +
                  (log_variance.empty() ? 0.0 : std::exp(static_cast<double>(log_variance[i])));
  m.mi_zd_upper_bits = MutualInformationUpperBits(mc.mean, variance, l);

  const Fidelity fidelity = MeasureFidelity(model, dataset, options);
  m.fidelity_spearman = fidelity.pooled;
  m.fidelity_spearman_within = fidelity.within;
  m.fidelity_pairs = fidelity.pairs;
  m.fidelity_closed_fraction =
      fidelity.pairs == 0 ? kNan : static_cast<double>(fidelity.closed) / static_cast<double>(fidelity.pairs);
  if (latents != nullptr) *latents = {std::move(mean), std::move(labels)};
  return m;
}

}  // namespace eqbench::cli
