#include "eqbench/latent/encoder_config.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace eqbench::latent {

namespace {
constexpr EncoderKind kKinds[] = {EncoderKind::kIb, EncoderKind::kAe, EncoderKind::kAeCls, EncoderKind::kCae};
constexpr InputTransform kInputs[] = {InputTransform::kRaw, InputTransform::kSorted, InputTransform::kEnvelopes};

// The value of `all` whose name is `name`, and every name in order.
template <typename Enum, std::size_t N>
std::optional<Enum> FromName(const Enum (&all)[N], std::string_view (*name_of)(Enum), std::string_view name) {
  for (Enum value : all)
    if (name_of(value) == name) return value;
  return std::nullopt;
}
template <typename Enum, std::size_t N>
std::vector<std::string> NamesOf(const Enum (&all)[N], std::string_view (*name_of)(Enum)) {
  std::vector<std::string> names;
  for (Enum value : all) names.emplace_back(name_of(value));
  return names;
}
}  // namespace

std::string_view InputTransformName(InputTransform input) {
  switch (input) {
    case InputTransform::kRaw: return "raw";
    case InputTransform::kSorted: return "sorted";
    case InputTransform::kEnvelopes: return "envelopes";
  }
  return "?";
}

std::optional<InputTransform> InputTransformFromName(std::string_view name) {
  return FromName(kInputs, InputTransformName, name);
}

std::vector<std::string> InputTransformNames() { return NamesOf(kInputs, InputTransformName); }

std::string_view KindName(EncoderKind kind) {
  switch (kind) {
    case EncoderKind::kIb: return "ib";
    case EncoderKind::kAe: return "ae";
    case EncoderKind::kAeCls: return "ae-cls";
    case EncoderKind::kCae: return "cae";
  }
  return "?";
}

std::optional<EncoderKind> KindFromName(std::string_view name) { return FromName(kKinds, KindName, name); }

std::vector<std::string> KindNames() { return NamesOf(kKinds, KindName); }

bool EncoderConfig::IsValid(std::string* error) const {
  auto fail = [error](std::string message) {
    if (error) *error = std::move(message);
    return false;
  };
  auto finite_at_least = [](double x, double lo) { return std::isfinite(x) && x >= lo; };
  if (input_length < 2) return fail(fmt::format("input_length: {} samples, at least 2", input_length));
  if (latent_dim < 1 || latent_dim > 1024) return fail(fmt::format("latent_dim: {} is not in [1, 1024]", latent_dim));
  if (hidden1 < 1) return fail("hidden1: 0, at least 1");
  if (hidden2 < 1 || classifier_hidden < 1) return fail("hidden widths must be at least 1");
  if (!finite_at_least(beta, 0.0)) return fail(fmt::format("beta: {} is not a finite number >= 0", beta));
  if (!finite_at_least(lambda_rec, 0.0))
    return fail(fmt::format("lambda_rec: {} is not a finite number >= 0", lambda_rec));
  if (!finite_at_least(lambda_contractive, 0.0))
    return fail(fmt::format("lambda_contractive: {} is not a finite number >= 0", lambda_contractive));
  if (!finite_at_least(lambda_area, 0.0))
    return fail(fmt::format("lambda_area: {} is not a finite number >= 0", lambda_area));
  if (!(dropout >= 0.0 && dropout < 1.0)) return fail(fmt::format("dropout: {} is not in [0, 1)", dropout));
  if (spectral_norm_every < 1)
    return fail(fmt::format("spectral_norm_every: {} steps, at least 1", spectral_norm_every));
  if (!(std::isfinite(learning_rate) && learning_rate > 0.0))
    return fail(fmt::format("learning_rate: {} is not a positive number", learning_rate));
  if (batch_size < 1) return fail("batch_size: at least 1");
  if (epochs < 1) return fail(fmt::format("epochs: {}, at least 1", epochs));
  if (projections < 1) return fail("projections: at least 1");
  if (mmd_reference < 2) return fail("mmd_reference: at least 2 latents");
  if (threads < 1) return fail(fmt::format("threads: {}, at least 1", threads));
  return true;
}

std::size_t WindowCount(std::span<const float> windows, std::size_t input_length) {
  if (windows.empty() || windows.size() % input_length != 0)
    throw std::invalid_argument(
        fmt::format("the latent model takes windows of {} samples, got {} samples", input_length, windows.size()));
  for (std::size_t i = 0; i < windows.size(); ++i)
    if (!std::isfinite(windows[i]))
      throw std::invalid_argument(
          fmt::format("window {}, sample {} is not finite", i / input_length, i % input_length));
  return windows.size() / input_length;
}

}  // namespace eqbench::latent
