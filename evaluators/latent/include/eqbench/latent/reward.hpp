// What an optimizer maximizes when the latent proxy is its objective (docs/latent.md, "The latent
// objective"): a function of the equalized window's distance to the anchor and its sigma_unc.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace eqbench::latent {

enum class Reward {
  kDistanceUncertainty,  // "sw2-unc", the paper's R = -D(mu_z(d_e), c) - lambda_unc sigma_unc(d_e)
  kImprovement,          // "improvement", the baselines': (D(raw) - D(d_e)) / D(raw)
};

std::string_view RewardName(Reward reward);
std::optional<Reward> RewardFromName(std::string_view name);
std::vector<std::string> RewardNames();

// The value of an equalized window at distance `distance` with uncertainty `sigma_unc`, the raw
// window being at `raw_distance`. A raw window within 1e-9 of the anchor divides by 1e-9.
double RewardValue(Reward reward, double distance, double sigma_unc, double raw_distance, double lambda_unc);

}  // namespace eqbench::latent
