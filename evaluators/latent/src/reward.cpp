#include "eqbench/latent/reward.hpp"

#include <algorithm>

namespace eqbench::latent {

namespace {
constexpr Reward kRewards[] = {Reward::kDistanceUncertainty, Reward::kImprovement};
// D(raw) below this counts as "the raw window is at the anchor": the improvement's denominator.
constexpr double kMinRawDistance = 1e-9;
}  // namespace

std::string_view RewardName(Reward reward) {
  return reward == Reward::kDistanceUncertainty ? "sw2-unc" : "improvement";
}

std::optional<Reward> RewardFromName(std::string_view name) {
  for (Reward reward : kRewards)
    if (RewardName(reward) == name) return reward;
  return std::nullopt;
}

std::vector<std::string> RewardNames() {
  std::vector<std::string> names;
  for (Reward reward : kRewards) names.emplace_back(RewardName(reward));
  return names;
}

double RewardValue(Reward reward, double distance, double sigma_unc, double raw_distance, double lambda_unc) {
  if (reward == Reward::kDistanceUncertainty) return -distance - lambda_unc * sigma_unc;
  return (raw_distance - distance) / std::max(raw_distance, kMinRawDistance);
}

}  // namespace eqbench::latent
