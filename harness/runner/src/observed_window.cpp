#include "eqbench/runner/observed_window.hpp"

#include <cmath>

#include "eqbench/datasets/random.hpp"

namespace eqbench::runner {

ObservedWindow::ObservedWindow(std::span<const float> window, double sigma, std::uint64_t seed) : clean_(window) {
  if (!(sigma > 0.0) || window.empty()) return;
  double sum = 0.0;
  for (float v : window) sum += v;
  const double mean = sum / static_cast<double>(window.size());
  double squares = 0.0;
  for (float v : window) squares += (v - mean) * (v - mean);
  const double scale = sigma * std::sqrt(squares / static_cast<double>(window.size()));
  Rng rng(eqbench::StreamSeed(seed, 0, "observation-noise"));
  noisy_.reserve(window.size());
  for (float v : window) noisy_.push_back(static_cast<float>(v + scale * rng.Normal()));
}

}  // namespace eqbench::runner
