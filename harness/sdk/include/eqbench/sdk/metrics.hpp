// The names of the training curves (Progress::Record's `metric`) that eqbench's plugins record and
// its report columns, figures and tests read: a plugin that records a curve under one of these names
// gets the report's column and the figure's title for it. Names only, no type crosses the plugin
// boundary here, so the ABI version (abi.hpp) does not depend on this header.
#pragma once

#include <string_view>

namespace eqbench::sdk::metrics {

// Recorded by the harness, not a plugin, for every trial scored with the eye objective: after `step`
// objective evaluations of a window, the best improvement (%) over the raw window the objective had
// returned, averaged over the trial's windows. A window whose optimizer stopped early keeps its last
// value; windows whose raw area is below the floor (no percentage) are left out. Costs one pass over
// each window's trace and `budget` points per trial in the store's curve table.
inline constexpr std::string_view kBestSoFarImprovement = "best_so_far_improvement_pct";

// Every epoch of rl_common's training loop (step = the epoch; step 0 is the untrained answer):
// the validation windows' mean and lower-tail CVaR gain over the centre parameters, and the
// training time so far in seconds.
inline constexpr std::string_view kValidationMeanImprovement = "validation_mean_improvement";
inline constexpr std::string_view kValidationCvarImprovement = "validation_cvar_improvement";
inline constexpr std::string_view kElapsedSeconds = "elapsed_s";

// Every epoch, from the learners (docs/learning_plugins.md).
inline constexpr std::string_view kActorLoss = "actor_loss";
inline constexpr std::string_view kCriticLoss = "critic_loss";
inline constexpr std::string_view kMeanReward = "mean_reward";      // standardized by the Fit's calibration
inline constexpr std::string_view kExplorationEpsilon = "epsilon";  // qlearning's ε-greedy rate
inline constexpr std::string_view kReturnKl = "return_kl";          // KL(empirical ‖ predicted return distribution)
inline constexpr std::string_view kKlPosteriorPrior = "kl_q_p";     // KL(Q‖P) of the policy to its PAC-Bayes prior
inline constexpr std::string_view kPolicyLipschitzBound = "policy_lipschitz_bound";

// Once after Fit (step = the last epoch): the validation mean gain without and with the FGSM state
// step, and the certified radius (spectral normalization only).
inline constexpr std::string_view kFgsmCleanImprovement = "fgsm_clean_improvement";
inline constexpr std::string_view kFgsmImprovement = "fgsm_improvement";
inline constexpr std::string_view kCertifiedRadius = "certified_radius";

// Once after Fit, one curve per quantile level i = 1..N: "<prefix><i>", the critic's predicted and
// the empirical return quantiles of one training state (the report's return distribution figure).
inline constexpr std::string_view kReturnQuantilePrefix = "return_quantile_";
inline constexpr std::string_view kEmpiricalReturnQuantilePrefix = "empirical_return_quantile_";

}  // namespace eqbench::sdk::metrics
