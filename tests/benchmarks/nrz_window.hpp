// The window the eye benchmarks time (BM_EyeAnalyze, and BM_PythonEye beside it).
#pragma once

#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

#include "eqbench/datasets/signal.hpp"

namespace eqbench::benchmarks {

// Random NRZ at ±200 mV with edge jitter (σ 3 ps), first-order ISI (τ 40 ps) and 10 mV of noise:
// a partly open eye, so that neither the fold nor the run search gets an easy case.
inline std::vector<float> RealisticNrzWindow(std::size_t n_samples) {
  std::mt19937_64 rng(6400);
  std::bernoulli_distribution bit(0.5);
  std::normal_distribution<double> jitter_ps(0.0, 3.0), noise_v(0.0, 0.010);
  const double dt = eqbench::kDefaultDtPs, ui = eqbench::kDdr5UiPs, decay = std::exp(-dt / 40.0);
  std::vector<float> window(n_samples);
  double level = 0.0, next_edge_ps = ui + jitter_ps(rng), target = 0.2;
  for (std::size_t i = 0; i < n_samples; ++i) {
    const double t = static_cast<double>(i) * dt;
    while (t >= next_edge_ps) {
      target = bit(rng) ? 0.2 : -0.2;
      next_edge_ps = (std::floor(next_edge_ps / ui + 0.5) + 1.0) * ui + jitter_ps(rng);
    }
    level = decay * level + (1.0 - decay) * target;
    window[i] = static_cast<float>(level + noise_v(rng));
  }
  return window;
}

}  // namespace eqbench::benchmarks
