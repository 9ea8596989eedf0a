// Parameter vectors in physical units (physical_params.hpp).
#include "eqbench/equalizers/physical_params.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace eqbench::equalizers {

namespace {

void AppendTaps(std::vector<PhysicalParam>& rows, Dfe4& dfe, std::span<const float> dfe_input,
                std::span<const double> taps01) {
  const DecisionTiming timing = dfe.MeasureTiming(dfe_input);
  const std::array<double, 4> weights_v = dfe.TapWeights(taps01, timing.swing_v);
  for (std::size_t i = 0; i < weights_v.size(); ++i)
    rows.push_back(
        {std::string(Dfe4::kParamNames[i]), taps01[i], 1e3 * weights_v[i], "mV",
         fmt::format("tap {}: fed back {} UI after each decision (minus after a 1, plus after a 0)", i + 1, i + 1)});
}

}  // namespace

double CtleHighFrequencyGainDb(std::span<const double> ctle_params01) {
  const CtleParams ctle = Ctle::MapParams(ctle_params01);
  const double peaking = 1.0 - ctle.peaking_weight + ctle.peaking_weight * ctle.pole_hz / ctle.zero_hz;
  return 20.0 * std::log10(ctle.dc_gain * peaking);
}

std::vector<PhysicalParam> PhysicalParams(std::string_view equalizer, std::span<const float> window,
                                          std::span<const double> params01, const DfeOptions& dfe_options,
                                          const CtleOptions& ctle_options) {
  std::vector<PhysicalParam> rows;
  Dfe4 dfe(dfe_options);
  if (equalizer == "dfe4") {
    CheckParams01(equalizer, params01, Dfe4::kParamNames);
    CheckWindowLength(equalizer, window.size(), dfe_options.dt_ps, dfe_options.ui_ps);
    AppendTaps(rows, dfe, window, params01);
    return rows;
  }
  if (equalizer != "ctle-dfe4")
    throw std::invalid_argument(
        fmt::format("unknown equalizer '{}' (known: {})", equalizer, fmt::join(EqualizerNames(), ", ")));
  if (params01.size() != 8)
    throw std::invalid_argument(fmt::format("{}: expected 8 parameters, got {}", equalizer, params01.size()));
  CheckWindowLength(equalizer, window.size(), dfe_options.dt_ps, dfe_options.ui_ps);
  const std::span<const double> ctle01 = params01.first<4>();
  const CtleParams ctle = Ctle::MapParams(ctle01);  // checks the four values
  CheckParams01(equalizer, params01.last<4>(), Dfe4::kParamNames);
  rows.push_back({"G_dc", ctle01[0], 20.0 * std::log10(ctle.dc_gain), "dB", "DC gain"});
  rows.push_back({"f_z", ctle01[1], 1e-9 * ctle.zero_hz, "GHz", "zero"});
  rows.push_back({"f_p", ctle01[2], 1e-9 * ctle.pole_hz, "GHz", "pole"});
  rows.push_back({"G_p", ctle01[3], ctle.peaking_weight, "",
                  fmt::format("peaking weight: high-frequency gain {:+.2f} dB", CtleHighFrequencyGainDb(ctle01))});
  std::vector<float> ctle_out(window.size());
  Ctle(ctle_options).Apply(window, ctle, ctle_out);
  AppendTaps(rows, dfe, ctle_out, params01.last<4>());
  return rows;
}

}  // namespace eqbench::equalizers
