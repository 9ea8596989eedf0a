#include "deployment_settings.hpp"

#include <cmath>

#include <fmt/format.h>

namespace eqbench::experiments {

namespace {

// More re-draws than this is a typo (each costs two true eyes and an equalization).
constexpr std::int64_t kMaxDraws = 100000;
// Noise and jitter beyond these swamp any DRAM eye (the generator's are millivolts and picoseconds).
constexpr double kMaxNoiseV = 1.0;
constexpr double kMaxJitterPs = 1000.0;

}  // namespace

nlohmann::json DeploymentSettings::ToJson() const {
  nlohmann::json json = {{"draws", draws}, {"perturbation", "gaussian-noise+per-ui-delay/1"}};
  json["noise_v"] = noise_v ? nlohmann::json(*noise_v) : nlohmann::json("unit");
  json["jitter_ps"] = jitter_ps ? nlohmann::json(*jitter_ps) : nlohmann::json("unit");
  return json;
}

namespace internal {

DeploymentSettings ReadDeploymentSettings(const TomlReader& reader, const toml::table& table, const KeyPath& path) {
  reader.RefuseUnknownKeys(table, path,
                           {"draws", "noise_v", "jitter_ps", "threshold_pct", "high_sigma", "moderate_sigma"});
  DeploymentSettings settings;
  settings.draws = reader.IntegerInRange(table, path, "draws", 2, kMaxDraws, settings.draws);
  // A number in [lo, hi] at `key`, or nullopt when absent.
  auto number = [&](std::string_view key, double lo, double hi) -> std::optional<double> {
    const std::optional<double> value = reader.OptionalNumber(table, path, key);
    if (value && !(std::isfinite(*value) && *value >= lo && *value <= hi))
      reader.Fail(*table.get(key), path.Key(key), fmt::format("{} is not a number in [{}, {}]", *value, lo, hi));
    return value;
  };
  settings.noise_v = number("noise_v", 0.0, kMaxNoiseV);
  settings.jitter_ps = number("jitter_ps", 0.0, kMaxJitterPs);
  settings.threshold_pct = number("threshold_pct", -100.0, 1e6).value_or(settings.threshold_pct);
  settings.high_sigma = number("high_sigma", 0.0, 1e6).value_or(settings.high_sigma);
  settings.moderate_sigma = number("moderate_sigma", 0.0, 1e6).value_or(settings.moderate_sigma);
  if (settings.moderate_sigma < settings.high_sigma)
    reader.Fail(TomlReader::NodeOrTable(table, "moderate_sigma"), path.Key("moderate_sigma"),
                fmt::format("{} is below high_sigma ({}): Moderate Confidence is sigma_unc in [high_sigma, "
                            "moderate_sigma)",
                            settings.moderate_sigma, settings.high_sigma));
  return settings;
}

}  // namespace internal

}  // namespace eqbench::experiments
