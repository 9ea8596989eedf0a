// Channel estimation for the model-based plugin: the sampled impulse response from a window's own
// input/output pair by regularized least squares, the single-symbol pulse response, and its
// cursors at one-UI spacing. No eqbench types: plain vectors in samples, so it is unit-testable.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace eqbench::plugins::model_based {

struct ImpulseEstimate {
  std::ptrdiff_t first_lag = 0;  // h[i] is the response at lag first_lag + i samples
  std::vector<double> h;         // volts out per volt in
  double offset_v = 0.0;         // the output's constant part (DC not explained by the input)
};

struct EstimateOptions {
  std::size_t max_delay_samples = 2000;  // the channel's flight time is searched in [0, this]
  std::size_t lags_before = 32;          // taps before the correlation peak (the rise of the response)
  std::size_t lags_after = 200;          // taps after it (dispersion and reflections)
  double ridge = 1e-4;                   // Tikhonov weight, relative to the input's power
};

// The lag (samples) at which the first differences of output and input correlate most, in
// [0, max_delay]: the channel's delay. Throws std::invalid_argument for inputs of different or
// too-short lengths.
std::ptrdiff_t EstimateDelay(std::span<const float> input, std::span<const float> output, std::size_t max_delay);

// y[n] ~ offset + sum_i h[i] x[n - first_lag - i] by ridge regression over every n where all lags lie
// in the window (Eigen's LDLT on the normal equations).
ImpulseEstimate EstimateImpulse(std::span<const float> input, std::span<const float> output,
                                const EstimateOptions& options);

// The response to one symbol of amplitude `amplitude_v` lasting `ui_samples` (not an integer: the
// last sample covered is weighted by its fraction), on the estimate's lag grid starting at
// first_lag, `tail_samples` longer than the impulse response.
std::vector<double> PulseResponse(const ImpulseEstimate& impulse, double amplitude_v, double ui_samples,
                                  std::size_t tail_samples);

// Linear interpolation of `pulse` at fractional index t (0 outside the pulse).
double SampleAt(std::span<const double> pulse, double t);

// The fractional index of the pulse's largest value (parabolic refinement around the best sample).
double PeakIndex(std::span<const double> pulse);

// pulse(peak + k ui) for k in [first, last].
std::vector<double> Cursors(std::span<const double> pulse, double peak, double ui_samples, int first, int last);

// Upper-level mean minus lower-level mean around the mean (the eye's swing definition).
double Swing(std::span<const float> wave);

}  // namespace eqbench::plugins::model_based
