#include "eqbench/experiments/report_column_kinds.hpp"

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "eqbench/experiments/experiment.hpp"
#include "eqbench/sdk/metrics.hpp"

namespace eqbench::experiments {
namespace {

// kind, header, decimals, metric, definition. docs/reports.md lists them in this order (a test
// holds it to this table); the report computes them (harness/report/src/columns.cpp).
constexpr std::array kKinds = std::to_array<ReportColumnKind>({
    {"mean", "Mean (%)", 2, {}, "mean window-area improvement over every scored window"},
    {"worst10", "Worst-10% (%)", 2, {}, "lower-tail CVaR at α = 0.1 of the per-window improvements"},
    {"worst5", "Worst-5% (%)", 2, {}, "lower-tail CVaR at α = 0.05"},
    {"worst1",
     "Worst-1% (%)",
     2,
     {},
     "lower-tail CVaR at α = 0.01 (with fewer than 100 windows it is the worst window)"},
    {"std", "Std (%)", 2, {}, "sample SD of the per-window improvements"},
    {"sharpe", "Sharpe", 2, {}, "mean over sample SD of the per-window improvements"},
    {"time_us", "Time (µs)", 2, {}, "mean optimization time per window"},
    {"train_mean", "Train units (%)", 2, {}, "mean improvement of the windows of units the trial's split fits on"},
    {"heldout_mean", "Held-out (%)", 2, {}, "mean improvement of the windows of the other units"},
    {"gap", "Gap (pp)", 2, {}, "train-units mean minus held-out mean"},
    {"epochs_to_95", "Epochs to 95%", 1, sdk::metrics::kValidationMeanImprovement,
     "per trial, the first epoch whose validation mean improvement (the plugin's validation windows, objective units) "
     "reaches 95% of the way from the untrained answer to the best epoch; mean over trials"},
    {"reward_variance", "Reward var.", 3, sdk::metrics::kMeanReward,
     "per trial, the sample variance over epochs of the epoch's mean training reward (standardized by the Fit's "
     "calibration, so comparable across objectives); mean over trials"},
    {"convergence_rate", "Conv. rate", 2, {}, "Epochs to 95% over that of the reference row (above 1: slower)"},
    {"kl_q_p", "KL(Q‖P)", 3, sdk::metrics::kKlPosteriorPrior,
     "the policy's KL divergence to the PAC-Bayes prior at the last epoch"},
    {"return_kl", "Return KL", 3, sdk::metrics::kReturnKl,
     "at the last epoch, KL(empirical ‖ predicted) of the rewards of the epoch's episodes against the critic's return "
     "distribution at the same states and actions, pooled histograms (dr-ib-a2c, docs/learning_plugins.md)"},
    {"fgsm_improvement", "FGSM (obj.)", 3, sdk::metrics::kFgsmImprovement,
     "validation mean improvement (objective units) of the fitted policy when each state is moved by ε = 0.01 "
     "(standardized units) along the sign of the gradient that lowers the critic's risk value"},
    {"fgsm_clean_improvement", "Clean (obj.)", 3, sdk::metrics::kFgsmCleanImprovement,
     "the same validation windows without the perturbation"},
    {"lipschitz_bound", "Lipschitz", 3, sdk::metrics::kPolicyLipschitzBound,
     "product of the policy layers' spectral norms at the last epoch"},
    {"certified_radius", "Cert. radius", 4, sdk::metrics::kCertifiedRadius,
     "state perturbation (L2, standardized units) within which the answer provably moves by at most 0.01 per "
     "parameter, 0.01 / Lipschitz bound; only with spectral normalization"},
});

}  // namespace

std::span<const ReportColumnKind> ReportColumnKindTable() { return kKinds; }

const std::vector<std::string>& ReportColumnKinds() {
  static const std::vector<std::string> kinds = [] {
    std::vector<std::string> names;
    for (const ReportColumnKind& k : kKinds) names.emplace_back(k.kind);
    return names;
  }();
  return kinds;
}

const ReportColumnKind* FindReportColumnKind(std::string_view kind) {
  const auto found =
      std::find_if(kKinds.begin(), kKinds.end(), [&](const ReportColumnKind& k) { return k.kind == kind; });
  return found == kKinds.end() ? nullptr : &*found;
}

}  // namespace eqbench::experiments
