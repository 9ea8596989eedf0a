#include "pulse_response.hpp"

#include <Eigen/Dense>
#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>
#include <stdexcept>
#include <string>

namespace eqbench::plugins::model_based {

namespace {

std::vector<double> FirstDifferences(std::span<const float> x) {
  std::vector<double> d(x.size(), 0.0);
  for (std::size_t n = 1; n < x.size(); ++n) d[n] = static_cast<double>(x[n]) - x[n - 1];
  return d;
}

void CheckPair(std::span<const float> input, std::span<const float> output) {
  if (input.size() != output.size())
    throw std::invalid_argument("model-based: input window of " + std::to_string(input.size()) +
                                " samples, output of " + std::to_string(output.size()));
}

}  // namespace

std::ptrdiff_t EstimateDelay(std::span<const float> input, std::span<const float> output, std::size_t max_delay) {
  CheckPair(input, output);
  if (input.size() < 2 * max_delay + 2)
    throw std::invalid_argument("model-based: a window of " + std::to_string(input.size()) +
                                " samples is too short to search a delay of up to " + std::to_string(max_delay));
  // Edges correlate sharply where levels do not; the FFT makes all lags one product.
  const std::vector<double> dx = FirstDifferences(input);
  const std::vector<double> dy = FirstDifferences(output);
  std::size_t size = 1;
  while (size < 2 * input.size()) size *= 2;
  std::vector<double> a(size, 0.0), b(size, 0.0);
  std::copy(dx.begin(), dx.end(), a.begin());
  std::copy(dy.begin(), dy.end(), b.begin());
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> fa, fb;
  fft.fwd(fa, a);
  fft.fwd(fb, b);
  for (std::size_t k = 0; k < fa.size(); ++k) fa[k] = std::conj(fa[k]) * fb[k];
  std::vector<double> correlation;
  fft.inv(correlation, fa);  // correlation[lag] = sum_n dx[n] dy[n + lag]
  std::size_t best = 0;
  for (std::size_t lag = 1; lag <= max_delay; ++lag)
    if (correlation[lag] > correlation[best]) best = lag;
  return static_cast<std::ptrdiff_t>(best);
}

ImpulseEstimate EstimateImpulse(std::span<const float> input, std::span<const float> output,
                                const EstimateOptions& options) {
  const std::ptrdiff_t delay = EstimateDelay(input, output, options.max_delay_samples);
  ImpulseEstimate estimate;
  estimate.first_lag = std::max<std::ptrdiff_t>(0, delay - static_cast<std::ptrdiff_t>(options.lags_before));
  const std::size_t taps = static_cast<std::size_t>(delay - estimate.first_lag) + options.lags_after;
  const std::size_t last_lag = static_cast<std::size_t>(estimate.first_lag) + taps - 1;
  if (input.size() <= last_lag + taps)
    throw std::invalid_argument("model-based: the window is too short for an impulse response of " +
                                std::to_string(taps) + " taps");

  // Means removed, so the offset is the output mean minus the response to the input mean.
  const double x_mean = std::accumulate(input.begin(), input.end(), 0.0) / static_cast<double>(input.size());
  const double y_mean = std::accumulate(output.begin(), output.end(), 0.0) / static_cast<double>(output.size());
  const Eigen::Map<const Eigen::VectorXf> x_raw(input.data(), static_cast<Eigen::Index>(input.size()));
  const Eigen::Map<const Eigen::VectorXf> y_raw(output.data(), static_cast<Eigen::Index>(output.size()));
  const Eigen::VectorXd x = x_raw.cast<double>().array() - x_mean;
  const Eigen::VectorXd y = y_raw.cast<double>().array() - y_mean;

  // Rows n = last_lag .. N-1; column i of the design holds x[s_i + r], s_i = last_lag - first_lag - i.
  // The normal matrix is built without the design (taps^2 instead of rows * taps^2 work): its first
  // row directly, then down each diagonal, where moving one lag earlier adds one product at the
  // front and drops one at the back.
  using Index = Eigen::Index;
  const Index rows = static_cast<Index>(input.size() - last_lag);
  const Index s0 = static_cast<Index>(last_lag) - estimate.first_lag;
  const Index n_taps = static_cast<Index>(taps);
  auto column = [&](Index i) { return x.segment(s0 - i, rows); };
  Eigen::MatrixXd normal(n_taps, n_taps);
  for (Index j = 0; j < n_taps; ++j) normal(0, j) = column(0).dot(column(j));
  for (Index i = 0; i + 1 < n_taps; ++i) {
    for (Index j = i; j + 1 < n_taps; ++j) {
      const Index si = s0 - i, sj = s0 - j;
      normal(i + 1, j + 1) = normal(i, j) + x[si - 1] * x[sj - 1] - x[si + rows - 1] * x[sj + rows - 1];
    }
  }
  normal.triangularView<Eigen::StrictlyLower>() = normal.transpose().triangularView<Eigen::StrictlyLower>();
  const auto target = y.tail(rows);
  Eigen::VectorXd cross(n_taps);
  for (Index i = 0; i < n_taps; ++i) cross[i] = column(i).dot(target);
  const double power = normal.diagonal().mean();
  normal.diagonal().array() += options.ridge * power;
  const Eigen::VectorXd h = normal.ldlt().solve(cross);
  estimate.h.assign(h.data(), h.data() + h.size());
  estimate.offset_v = y_mean - x_mean * h.sum();
  return estimate;
}

std::vector<double> PulseResponse(const ImpulseEstimate& impulse, double amplitude_v, double ui_samples,
                                  std::size_t tail_samples) {
  // The symbol's samples: full weight while it lasts, the fraction of the last one it covers.
  std::vector<double> symbol;
  for (double left = ui_samples; left > 0.0; left -= 1.0) symbol.push_back(amplitude_v * std::min(1.0, left));
  std::vector<double> pulse(impulse.h.size() + symbol.size() + tail_samples, 0.0);
  for (std::size_t i = 0; i < impulse.h.size(); ++i)
    for (std::size_t m = 0; m < symbol.size(); ++m) pulse[i + m] += impulse.h[i] * symbol[m];
  return pulse;
}

double SampleAt(std::span<const double> pulse, double t) {
  if (!(t >= 0.0) || t > static_cast<double>(pulse.size() - 1)) return 0.0;
  const std::size_t i = static_cast<std::size_t>(t);
  if (i + 1 >= pulse.size()) return pulse[i];
  const double f = t - static_cast<double>(i);
  return (1.0 - f) * pulse[i] + f * pulse[i + 1];
}

double PeakIndex(std::span<const double> pulse) {
  const std::size_t best = static_cast<std::size_t>(std::max_element(pulse.begin(), pulse.end()) - pulse.begin());
  if (best == 0 || best + 1 >= pulse.size()) return static_cast<double>(best);
  // Vertex of the parabola through the best sample and its neighbours: continuous in the pulse, so
  // a cost built on the cursors stays smooth enough for a gradient method.
  const double left = pulse[best - 1], mid = pulse[best], right = pulse[best + 1];
  const double curvature = left - 2.0 * mid + right;
  const double shift = curvature < 0.0 ? 0.5 * (left - right) / curvature : 0.0;
  return static_cast<double>(best) + std::clamp(shift, -0.5, 0.5);
}

std::vector<double> Cursors(std::span<const double> pulse, double peak, double ui_samples, int first, int last) {
  std::vector<double> cursors;
  for (int k = first; k <= last; ++k) cursors.push_back(SampleAt(pulse, peak + k * ui_samples));
  return cursors;
}

double Swing(std::span<const float> wave) {
  if (wave.empty()) return 0.0;
  const double mean = std::accumulate(wave.begin(), wave.end(), 0.0) / static_cast<double>(wave.size());
  double upper = 0.0, lower = 0.0;
  std::size_t n_upper = 0, n_lower = 0;
  for (float v : wave) {
    if (v >= mean) {
      upper += v;
      ++n_upper;
    } else {
      lower += v;
      ++n_lower;
    }
  }
  if (n_upper == 0 || n_lower == 0) return 0.0;
  return upper / static_cast<double>(n_upper) - lower / static_cast<double>(n_lower);
}

}  // namespace eqbench::plugins::model_based
