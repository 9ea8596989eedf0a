// A parameter vector in the units a signal-integrity engineer reads: DFE taps in mV (the feedback
// each past decision subtracts, docs/physics.md §3.1), the CTLE's gains in dB and its zero and pole
// in GHz (§3.3), each beside its normalized value.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "eqbench/equalizers/equalizer.hpp"

namespace eqbench::equalizers {

struct PhysicalParam {
  std::string name;         // "t1", "G_dc", ...
  double normalized = 0.0;  // in [0, 1]
  double value = 0.0;       // in `unit`
  std::string unit;         // "mV", "dB", "GHz", "" (G_p, a weight)
  std::string meaning;      // "tap 1 (1 UI after the cursor)", "DC gain", ...
};

// The physical values of `params01` for `equalizer` ("dfe4" or "ctle-dfe4") on `window`: the taps
// scale with the swing of the DFE's input (the window, or the CTLE's output of it), so they are
// measured on that input as Apply measures it. Tap i is w_i = (2 t_i - 1) f_i swing (DfeTapWeights);
// a positive tap subtracts w_i after a 1 decision i UIs earlier. For ctle-dfe4 the CTLE's rows
// come first: G_dc and the high-frequency gain G_dc P in dB, f_z and f_p in GHz, G_p. Throws what
// the equalizer's Apply throws for the same arguments.
// The CTLE's high-frequency gain G_dc P in dB (§3.3: at most +6 dB) for its four normalized
// parameters (checked as Ctle::MapParams does).
double CtleHighFrequencyGainDb(std::span<const double> ctle_params01);

std::vector<PhysicalParam> PhysicalParams(std::string_view equalizer, std::span<const float> window,
                                          std::span<const double> params01, const DfeOptions& dfe = {},
                                          const CtleOptions& ctle = {});

}  // namespace eqbench::equalizers
