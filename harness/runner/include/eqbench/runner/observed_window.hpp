// What an optimizer sees of a test window under a split's observation_noise (Table VIII): the
// window itself, or a copy with seeded Gaussian noise added. The answer is always scored on the
// clean window (trial.cpp), so the noise measures how an answer degrades when the observation is
// perturbed, not how the eye of a noisier channel looks.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace eqbench::runner {

class ObservedWindow {
 public:
  // sigma = 0: views `window`. sigma > 0: window + sigma * SD(window) * N(0, 1) per sample (the
  // noise is sigma on the window standardized by its own mean and SD, the scale the encoder's input
  // normalization gives it), drawn from `seed` (the window's stream in the trial).
  ObservedWindow(std::span<const float> window, double sigma, std::uint64_t seed);

  std::span<const float> view() const { return noisy_.empty() ? clean_ : std::span<const float>(noisy_); }

 private:
  std::span<const float> clean_;
  std::vector<float> noisy_;
};

}  // namespace eqbench::runner
