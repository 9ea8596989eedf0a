// The records' checks: what the store refuses to write.
#include <fmt/format.h>

#include <cmath>

#include "encoding.hpp"
#include "eqbench/store/store.hpp"

namespace eqbench::store {

namespace {

bool Fails(std::string* error, std::string message) {
  if (error) *error = std::move(message);
  return false;
}

bool IsDuration(double seconds) { return std::isfinite(seconds) && seconds >= 0.0; }

}  // namespace

Timestamp Now() { return std::chrono::floor<std::chrono::milliseconds>(std::chrono::system_clock::now()); }

bool TrialRecord::IsValid(std::string* error) const {
  const std::pair<std::string_view, const std::string*> required[] = {
      {"run_id", &run_id},         {"method_label", &method_label}, {"plugin", &plugin},
      {"equalizer", &equalizer},   {"evaluator", &evaluator},       {"scoring_evaluator", &scoring_evaluator},
      {"data_split", &data_split},
  };
  for (const auto& [name, value] : required)
    if (value->empty()) return Fails(error, fmt::format("{} is empty", name));
  if (!detail::CanonicalJsonObject(options_json))
    return Fails(error, fmt::format("options_json is not a JSON object: '{}'", options_json));
  if (repetition < 0) return Fails(error, fmt::format("repetition {} is negative", repetition));
  if (!IsDuration(fit_time_s)) return Fails(error, fmt::format("fit_time_s {} is not a duration", fit_time_s));
  if (!IsDuration(total_time_s)) return Fails(error, fmt::format("total_time_s {} is not a duration", total_time_s));
  if (evaluations < 0) return Fails(error, fmt::format("evaluations {} is negative", evaluations));
  if (training_windows < 0) return Fails(error, fmt::format("training_windows {} is negative", training_windows));
  if (status == TrialStatus::kFailed && this->error.empty()) return Fails(error, "a failed trial needs an error");
  if (status != TrialStatus::kIncomplete && !finished_at)
    return Fails(error, fmt::format("a trial with status {} needs finished_at", ToString(status)));
  if (finished_at && *finished_at < started_at) return Fails(error, "finished_at is before started_at");
  return true;
}

bool WindowRecord::IsValid(std::string* error) const {
  if (unit < 1) return Fails(error, fmt::format("unit {} is not a 1-based unit", unit));
  if (offset < 0) return Fails(error, fmt::format("offset {} is negative", offset));
  if (!std::isfinite(raw_area_mv_ps) || !std::isfinite(equalized_area_mv_ps))
    return Fails(error, "an area is not finite");
  if (improvement_percent && !std::isfinite(*improvement_percent))
    return Fails(error, "improvement_percent is not finite (leave it empty below the floor)");
  for (std::size_t i = 0; i < params.size(); ++i)
    if (!std::isfinite(params[i])) return Fails(error, fmt::format("params[{}] is not finite", i));
  if (evaluations < 0) return Fails(error, fmt::format("evaluations {} is negative", evaluations));
  if (!std::isfinite(time_us) || time_us < 0.0)
    return Fails(error, fmt::format("time_us {} is not a duration", time_us));
  for (std::size_t i = 0; i < best_so_far.size(); ++i) {
    const TracePoint& p = best_so_far[i];
    if (p.evaluation < 1 || p.evaluation > evaluations || (i > 0 && p.evaluation <= best_so_far[i - 1].evaluation))
      return Fails(error, fmt::format("best_so_far[{}]: evaluation {} is not in {}..{} after the previous one", i,
                                      p.evaluation, i > 0 ? best_so_far[i - 1].evaluation + 1 : 1, evaluations));
    if (!std::isfinite(p.best_area_mv_ps) || (i > 0 && !(p.best_area_mv_ps > best_so_far[i - 1].best_area_mv_ps)))
      return Fails(error, fmt::format("best_so_far[{}]: area {} is not finite and above the previous one", i,
                                      p.best_area_mv_ps));
  }
  return true;
}

bool DeploymentRecord::IsValid(std::string* error) const {
  if (unit < 1) return Fails(error, fmt::format("unit {} is not a 1-based unit", unit));
  if (offset < 0) return Fails(error, fmt::format("offset {} is negative", offset));
  if (!(std::isfinite(sigma_unc) && sigma_unc >= 0.0))
    return Fails(error, fmt::format("sigma_unc {} is not a finite number >= 0", sigma_unc));
  if (draws < 0 || scored_draws < 0 || scored_draws > draws)
    return Fails(error, fmt::format("scored_draws {} of draws {}: not 0 <= scored <= draws", scored_draws, draws));
  const std::pair<std::string_view, const std::optional<double>*> values[] = {
      {"expected_improvement_percent", &expected_improvement_percent},
      {"cvar05_percent", &cvar05_percent},
      {"cvar10_percent", &cvar10_percent},
      {"worst_percent", &worst_percent},
      {"mean_percent", &mean_percent}};
  for (const auto& [name, value] : values)
    if (*value && !std::isfinite(**value)) return Fails(error, fmt::format("{} is not finite (leave it empty)", name));
  // The draw statistics exist exactly when some draw was scored.
  const bool summarized = cvar05_percent && cvar10_percent && worst_percent && mean_percent;
  const bool none = !cvar05_percent && !cvar10_percent && !worst_percent && !mean_percent;
  if (scored_draws > 0 ? !summarized : !none)
    return Fails(error, fmt::format("the draw statistics must all be set when draws were scored ({}), all empty "
                                    "otherwise",
                                    scored_draws));
  return true;
}

bool CurvePoint::IsValid(std::string* error) const {
  if (metric.empty()) return Fails(error, "metric is empty");
  return true;
}

}  // namespace eqbench::store
