#include "eqbench/equalizers/window_equalizer.hpp"

namespace eqbench::equalizers {

DfeOptions DfeOptionsFor(const eye::EyeOptions& eye_options) {
  DfeOptions options;
  options.dt_ps = eye_options.dt_ps;
  options.ui_ps = eye_options.ui_ps;
  return options;
}

CtleOptions CtleOptionsFor(const eye::EyeOptions& eye_options) {
  CtleOptions options;
  options.dt_ps = eye_options.dt_ps;
  return options;
}

WindowEqualizer::WindowEqualizer(std::span<const float> window_v, std::string_view equalizer,
                                 const eye::EyeOptions& eye_options)
    : window_(window_v),
      equalizer_(MakeEqualizer(equalizer, DfeOptionsFor(eye_options), CtleOptionsFor(eye_options))),
      equalized_(window_v.size()) {
  CheckWindowLength(equalizer_->name(), window_v.size(), eye_options.dt_ps, eye_options.ui_ps);
  if (auto* dfe = dynamic_cast<Dfe4*>(equalizer_.get())) dfe_timing_ = dfe->MeasureTiming(window_v);
}

std::span<const float> WindowEqualizer::Apply(std::span<const double> params01) {
  if (dfe_timing_) {
    const auto& dfe = static_cast<const Dfe4&>(*equalizer_);
    CheckParams01(dfe.name(), params01, Dfe4::kParamNames);
    dfe.ApplyWithTiming(window_, params01, *dfe_timing_, equalized_);
  } else {
    equalizer_->Apply(window_, params01, equalized_);
  }
  return equalized_;
}

}  // namespace eqbench::equalizers
