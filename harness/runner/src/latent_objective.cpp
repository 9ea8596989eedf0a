#include "eqbench/runner/latent_objective.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace eqbench::runner {

namespace {

LatentState StateOf(const LatentEvaluator& evaluator, const latent::McStats& stats) {
  LatentState state;
  state.values = stats.mean;
  state.values.insert(state.values.end(), stats.spread.begin(), stats.spread.end());
  state.sigma_unc = stats.sigma_unc.front();
  state.distance = evaluator.Distances(stats).front();
  return state;
}

bool NeedsSamples(latent::Distance distance) { return distance == latent::Distance::kMmd; }

}  // namespace

bool LatentObjectiveOptions::IsValid(std::string* error) const {
  auto fail = [error](std::string message) {
    if (error) *error = std::move(message);
    return false;
  };
  if (mc_samples < 2) return fail(fmt::format("mc_samples: {} passes, at least 2", mc_samples));
  if (!(std::isfinite(lambda_unc) && lambda_unc >= 0.0))
    return fail(fmt::format("lambda_unc: {} is not a finite number >= 0", lambda_unc));
  return true;
}

LatentEvaluator::LatentEvaluator(latent::LatentModel model, const LatentObjectiveOptions& options)
    : model_(std::move(model)), distance_(model_.header().geometry), options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("latent objective: " + error);
  latent::SetTorchThreads(1);  // the harness gives a trial one thread
}

std::vector<double> LatentEvaluator::Distances(const latent::McStats& stats) const {
  std::vector<double> distances(stats.count);
  const std::size_t l = stats.dim;
  const std::size_t passes = NeedsSamples(options_.distance) ? stats.samples.size() / (stats.count * l) : 0;
  std::vector<float> samples(passes * l);
  for (std::size_t i = 0; i < stats.count; ++i) {
    for (std::size_t m = 0; m < passes; ++m)  // stats.samples is M x count x l
      std::copy_n(stats.samples.begin() + static_cast<std::ptrdiff_t>((m * stats.count + i) * l), l,
                  samples.begin() + static_cast<std::ptrdiff_t>(m * l));
    distances[i] = distance_(options_.distance, std::span<const float>(stats.mean).subspan(i * l, l), samples);
  }
  return distances;
}

LatentObjective::LatentObjective(std::span<const float> window_v, std::string_view equalizer,
                                 const eye::EyeOptions& eye_options, const LatentEvaluator& evaluator,
                                 std::uint64_t mask_seed, std::size_t budget)
    : sdk::Objective(static_cast<std::size_t>(equalizers::MakeEqualizer(equalizer)->num_params()), budget),
      equalizer_(window_v, equalizer, eye_options),
      evaluator_(evaluator),
      dropout_(evaluator.model(), evaluator.options().mc_samples, mask_seed) {
  if (window_v.size() != evaluator.model().input_length())
    throw std::invalid_argument(fmt::format("a window of {} samples for a latent model of {}", window_v.size(),
                                            evaluator.model().input_length()));
  raw_ = StateOf(evaluator_, dropout_.Encode(window_v, NeedsSamples(evaluator.options().distance)));
}

void LatentObjective::EvaluateBatch(std::span<const double> points_row_major, std::span<double> values,
                                    std::span<double> uncertainty) {
  const std::size_t d = dim();
  const std::size_t n = equalizer_.raw().size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::size_t> encoded;  // which candidates are in the batch
  batch_.clear();
  for (std::size_t i = 0; i < values.size(); ++i) {
    values[i] = nan;
    if (!uncertainty.empty()) uncertainty[i] = nan;
    try {
      const std::span<const float> equalized = equalizer_.Apply(points_row_major.subspan(i * d, d));
      bool finite = true;
      for (float v : equalized) finite = finite && std::isfinite(v);
      if (!finite) continue;
      batch_.insert(batch_.end(), equalized.begin(), equalized.end());
      encoded.push_back(i);
    } catch (const std::exception&) {
    }
  }
  if (encoded.empty()) return;
  const LatentObjectiveOptions& options = evaluator_.options();
  latent::McStats stats;
  try {
    stats = dropout_.Encode(std::span<const float>(batch_.data(), encoded.size() * n), NeedsSamples(options.distance));
  } catch (const std::exception&) {
    return;  // every value stays NaN: EvaluateBatch must not throw
  }
  const std::vector<double> distances = evaluator_.Distances(stats);
  for (std::size_t k = 0; k < encoded.size(); ++k) {
    const std::size_t i = encoded[k];
    const double sigma = stats.sigma_unc[k];
    values[i] = latent::RewardValue(options.reward, distances[k], sigma, raw_.distance, options.lambda_unc);
    if (!uncertainty.empty()) uncertainty[i] = sigma;
  }
}

LatentState ComputeLatentState(const LatentEvaluator& evaluator, std::span<const float> window_v,
                               std::uint64_t mask_seed) {
  const latent::McDropout dropout(evaluator.model(), evaluator.options().mc_samples, mask_seed);
  return StateOf(evaluator, dropout.Encode(window_v, NeedsSamples(evaluator.options().distance)));
}

}  // namespace eqbench::runner
