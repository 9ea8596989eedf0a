// Parameter and buffer checks shared by the equalizers, CTLE+DFE-4, and the factory.
#include "eqbench/equalizers/equalizer.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <stdexcept>

namespace eqbench::equalizers {

namespace {

constexpr std::string_view kDfe4Name = "dfe4";
constexpr std::string_view kCtleDfe4Name = "ctle-dfe4";

constexpr std::array<std::string_view, 8> kCtleDfe4ParamNames = {
    Ctle::kParamNames[0], Ctle::kParamNames[1], Ctle::kParamNames[2], Ctle::kParamNames[3],
    Dfe4::kParamNames[0], Dfe4::kParamNames[1], Dfe4::kParamNames[2], Dfe4::kParamNames[3]};

Dfe4 CheckedDfe(const CtleOptions& ctle, const DfeOptions& dfe) {
  if (ctle.dt_ps != dfe.dt_ps)
    throw std::invalid_argument(fmt::format("{}: the CTLE's dt_ps = {} differs from the DFE's dt_ps = {}",
                                            kCtleDfe4Name, ctle.dt_ps, dfe.dt_ps));
  return Dfe4(dfe);
}

bool SameBits(std::span<const float> a, std::span<const float> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size_bytes()) == 0;
}

}  // namespace

void CheckParams01(std::string_view equalizer, std::span<const double> params01,
                   std::span<const std::string_view> names) {
  if (params01.size() != names.size())
    throw std::invalid_argument(fmt::format("{}: expected {} parameters ({}), got {}", equalizer, names.size(),
                                            fmt::join(names, ", "), params01.size()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (!(params01[i] >= 0.0 && params01[i] <= 1.0))
      throw std::invalid_argument(
          fmt::format("{}: parameter {} (index {}) = {} is outside [0, 1]", equalizer, names[i], i, params01[i]));
  }
}

void CheckBuffers(std::string_view equalizer, std::span<const float> in, std::span<const float> out) {
  if (out.size() != in.size())
    throw std::invalid_argument(
        fmt::format("{}: the output has {} samples, the input {}", equalizer, out.size(), in.size()));
  const std::less<const float*> before;
  const bool overlap = before(out.data(), in.data() + in.size()) && before(in.data(), out.data() + out.size());
  if (overlap) throw std::invalid_argument(fmt::format("{}: the output buffer overlaps the input", equalizer));
}

void CheckWindowLength(std::string_view equalizer, std::size_t n, double dt_ps, double ui_ps) {
  const double span_ps = n < 2 ? 0.0 : static_cast<double>(n - 1) * dt_ps;
  if (span_ps < 2.0 * ui_ps)
    throw std::invalid_argument(fmt::format("{}: the window of {} samples spans {} ps, shorter than two UIs ({} ps)",
                                            equalizer, n, span_ps, 2.0 * ui_ps));
}

CtleDfe4::CtleDfe4(const CtleOptions& ctle, const DfeOptions& dfe) : ctle_(ctle), dfe_(CheckedDfe(ctle, dfe)) {}

std::vector<std::string> CtleDfe4::param_names() const {
  return {kCtleDfe4ParamNames.begin(), kCtleDfe4ParamNames.end()};
}

void CtleDfe4::Apply(std::span<const float> in, std::span<const double> params01, std::span<float> out) {
  CheckParams01(name(), params01, kCtleDfe4ParamNames);
  CheckBuffers(name(), in, out);
  CheckWindowLength(name(), in.size(), dfe_.options().dt_ps, dfe_.options().ui_ps);
  const std::span<const double> ctle_params01 = params01.first<4>();
  const bool same_ctle = std::equal(ctle_params01.begin(), ctle_params01.end(), ctle_params01_.begin());
  if (!(same_ctle && SameBits(in, ctle_in_))) {
    ctle_in_.clear();  // nothing is kept if the CTLE or the timing measurement throws
    ctle_out_.resize(in.size());
    ctle_.Apply(in, Ctle::MapParams(ctle_params01), ctle_out_);
    ctle_out_timing_ = dfe_.MeasureTiming(ctle_out_);
    // The window is copied only once its CTLE parameters come again: a search that changes them
    // every call never pays for the copy, a run of calls with the same ones recomputes once more.
    if (same_ctle) ctle_in_.assign(in.begin(), in.end());
    std::copy(ctle_params01.begin(), ctle_params01.end(), ctle_params01_.begin());
  }
  dfe_.ApplyWithTiming(ctle_out_, params01.last<4>(), ctle_out_timing_, out);
}

std::unique_ptr<Equalizer> MakeEqualizer(std::string_view name, const DfeOptions& dfe, const CtleOptions& ctle) {
  if (name == kDfe4Name) return std::make_unique<Dfe4>(dfe);
  if (name == kCtleDfe4Name) return std::make_unique<CtleDfe4>(ctle, dfe);
  throw std::invalid_argument(
      fmt::format("unknown equalizer '{}' (known: {})", name, fmt::join(EqualizerNames(), ", ")));
}

std::vector<std::string> EqualizerNames() { return {std::string(kDfe4Name), std::string(kCtleDfe4Name)}; }

}  // namespace eqbench::equalizers
