#include "eqbench/latent/input_features.hpp"

#include <algorithm>

namespace eqbench::latent {

eye::EyeOptions EnvelopeEyeOptions(double dt_ps, double ui_ps) {
  eye::EyeOptions options;
  options.dt_ps = dt_ps;
  options.ui_ps = ui_ps;
  return options;
}

InputFeatures::InputFeatures(InputTransform input, std::size_t input_length, double dt_ps, double ui_ps)
    : input_(input), input_length_(input_length), eye_options_(EnvelopeEyeOptions(dt_ps, ui_ps)), width_(input_length) {
  if (input_ == InputTransform::kEnvelopes)
    width_ = 2 * static_cast<std::size_t>(eye::EyeAnalyzer(eye_options_).n_columns());
}

std::vector<float> InputFeatures::Compute(std::span<const float> windows) const {
  const std::size_t count = WindowCount(windows, input_length_);
  std::vector<float> out(count * width_);
  if (input_ != InputTransform::kEnvelopes) {
    std::copy(windows.begin(), windows.end(), out.begin());
    if (input_ == InputTransform::kSorted)
      for (std::size_t i = 0; i < count; ++i) std::sort(out.begin() + i * width_, out.begin() + (i + 1) * width_);
    return out;
  }
  eye::EyeAnalyzer analyzer(eye_options_);  // one per call: the model may be shared by threads
  const std::size_t n = width_ / 2;
  for (std::size_t i = 0; i < count; ++i) {
    const eye::EyeResult r = analyzer.Analyze(windows.subspan(i * input_length_, input_length_));
    const auto centre = static_cast<float>(r.center_mv * 1e-3);
    const std::size_t first = (static_cast<std::size_t>(r.center_column) + n - n / 2) % n;
    float* upper = out.data() + i * width_;
    float* lower = upper + n;
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t column = (first + k) % n;
      upper[k] = analyzer.upper()[column] - centre;
      lower[k] = centre - analyzer.lower()[column];
    }
  }
  return out;
}

}  // namespace eqbench::latent
