// The trial spec and outcome as JSON: what the parent hands a worker and what the worker hands
// back. Doubles are written with 17 significant digits, so they read back bit for bit.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/runner/trial.hpp"

namespace eqbench::runner {

namespace {

using nlohmann::json;

// json::at and get throw json exceptions; the worker protocol reports them as one input error.
template <typename F>
auto Parsing(std::string_view what, F&& parse) {
  try {
    return parse();
  } catch (const json::exception& e) {
    throw InputError(std::string(what), e.what());
  }
}

json WindowJson(const store::WindowRecord& w) {
  json trace = json::array();
  for (const store::TracePoint& p : w.best_so_far) trace.push_back({p.evaluation, p.best_area_mv_ps});
  return {{"unit", w.unit},
          {"offset", w.offset},
          {"raw_area_mv_ps", w.raw_area_mv_ps},
          {"equalized_area_mv_ps", w.equalized_area_mv_ps},
          {"improvement_percent", w.improvement_percent ? json(*w.improvement_percent) : json(nullptr)},
          {"raw_mask_pass", w.raw_mask_pass},
          {"equalized_mask_pass", w.equalized_mask_pass},
          {"params", w.params},
          {"evaluations", w.evaluations},
          {"time_us", w.time_us},
          {"best_so_far", std::move(trace)}};
}

store::WindowRecord WindowFromJson(const json& j) {
  store::WindowRecord w;
  w.unit = j.at("unit").get<int>();
  w.offset = j.at("offset").get<std::int64_t>();
  w.raw_area_mv_ps = j.at("raw_area_mv_ps").get<double>();
  w.equalized_area_mv_ps = j.at("equalized_area_mv_ps").get<double>();
  if (!j.at("improvement_percent").is_null()) w.improvement_percent = j.at("improvement_percent").get<double>();
  w.raw_mask_pass = j.at("raw_mask_pass").get<bool>();
  w.equalized_mask_pass = j.at("equalized_mask_pass").get<bool>();
  w.params = j.at("params").get<std::vector<double>>();
  w.evaluations = j.at("evaluations").get<std::int64_t>();
  w.time_us = j.at("time_us").get<double>();
  for (const json& p : j.at("best_so_far"))
    w.best_so_far.push_back({p.at(0).get<std::int64_t>(), p.at(1).get<double>()});
  return w;
}

// Optional values travel as null when empty.
json OptionalJson(const std::optional<double>& value) { return value ? json(*value) : json(nullptr); }
std::optional<double> OptionalFromJson(const json& value) {
  return value.is_null() ? std::nullopt : std::optional(value.get<double>());
}

json DeploymentJson(const store::DeploymentRecord& d) {
  return {{"unit", d.unit},
          {"offset", d.offset},
          {"sigma_unc", d.sigma_unc},
          {"expected_improvement_percent", OptionalJson(d.expected_improvement_percent)},
          {"draws", d.draws},
          {"scored_draws", d.scored_draws},
          {"cvar05_percent", OptionalJson(d.cvar05_percent)},
          {"cvar10_percent", OptionalJson(d.cvar10_percent)},
          {"worst_percent", OptionalJson(d.worst_percent)},
          {"mean_percent", OptionalJson(d.mean_percent)}};
}

store::DeploymentRecord DeploymentFromJson(const json& j) {
  return {.unit = j.at("unit").get<int>(),
          .offset = j.at("offset").get<std::int64_t>(),
          .sigma_unc = j.at("sigma_unc").get<double>(),
          .expected_improvement_percent = OptionalFromJson(j.at("expected_improvement_percent")),
          .draws = j.at("draws").get<std::int64_t>(),
          .scored_draws = j.at("scored_draws").get<std::int64_t>(),
          .cvar05_percent = OptionalFromJson(j.at("cvar05_percent")),
          .cvar10_percent = OptionalFromJson(j.at("cvar10_percent")),
          .worst_percent = OptionalFromJson(j.at("worst_percent")),
          .mean_percent = OptionalFromJson(j.at("mean_percent"))};
}

}  // namespace

bool TrialSpec::IsValid(std::string* error) const {
  auto fail = [error](std::string message) {
    if (error) *error = std::move(message);
    return false;
  };
  if (equalizer.empty()) return fail("equalizer: empty");
  if (objective != "eye" && objective != "latent")
    return fail(fmt::format("objective: '{}' is not an evaluator of this build (eye, latent)", objective));
  if (objective == "latent" && !latent) return fail("objective 'latent' without a latent model");
  if (latent && latent->model.empty()) return fail("latent.model: empty");
  if (latent && latent->mc_samples < 2) return fail("latent.mc_samples: at least 2");
  if (test_units.empty()) return fail("test_units: empty");
  auto positive = [](int unit) { return unit >= 1; };
  if (!std::all_of(test_units.begin(), test_units.end(), positive) ||
      !std::all_of(train_units.begin(), train_units.end(), positive))
    return fail("units are 1-based");
  if (deployment && !latent) return fail("deployment: needs a latent model (sigma_unc)");
  if (deployment && deployment->draws < 2) return fail("deployment.draws: at least 2");
  if (budget == 0) return fail("budget: must be at least 1 evaluation");
  if (!(observation_noise >= 0.0 && std::isfinite(observation_noise))) return fail("observation_noise: must be >= 0");
  std::string window_error;
  if (!windows.IsValid(&window_error)) return fail("windows: " + window_error);
  if (!segments.record.IsValid(&window_error)) return fail("segments." + window_error);
  if (segments.train_windows_per_unit == 0 || segments.validation_windows_per_unit == 0)
    return fail("segments: at least one training and one validation window per unit");
  return true;
}

json TrialSpec::ToJson() const {
  return {{"equalizer", equalizer},
          {"objective", objective},
          {"train_units", train_units},
          {"test_units", test_units},
          {"windows", {{"length", windows.length}, {"stride", windows.stride}, {"count", windows.count}}},
          {"segments",
           {{"train", segments.record.train},
            {"validation", segments.record.validation},
            {"train_windows_per_unit", segments.train_windows_per_unit},
            {"validation_windows_per_unit", segments.validation_windows_per_unit}}},
          {"budget", budget},
          {"seed", seed},
          {"observation_noise", observation_noise},
          {"latent", latent ? json{{"model", latent->model},
                                   {"reward", latent->reward},
                                   {"distance", latent->distance},
                                   {"mc_samples", latent->mc_samples},
                                   {"lambda_unc", latent->lambda_unc}}
                            : json(nullptr)},
          {"deployment", deployment ? json{{"draws", deployment->draws},
                                           {"noise_v", OptionalJson(deployment->noise_v)},
                                           {"jitter_ps", OptionalJson(deployment->jitter_ps)}}
                                    : json(nullptr)}};
}

TrialSpec TrialSpec::FromJson(const json& j) {
  return Parsing("trial spec", [&] {
    TrialSpec spec;
    spec.equalizer = j.at("equalizer").get<std::string>();
    spec.objective = j.at("objective").get<std::string>();
    spec.train_units = j.at("train_units").get<std::vector<int>>();
    spec.test_units = j.at("test_units").get<std::vector<int>>();
    const json& windows = j.at("windows");
    spec.windows.length = windows.at("length").get<std::size_t>();
    spec.windows.stride = windows.at("stride").get<std::size_t>();
    spec.windows.count = windows.at("count").get<std::size_t>();
    const json& segments = j.at("segments");
    spec.segments.record.train = segments.at("train").get<double>();
    spec.segments.record.validation = segments.at("validation").get<double>();
    spec.segments.train_windows_per_unit = segments.at("train_windows_per_unit").get<std::size_t>();
    spec.segments.validation_windows_per_unit = segments.at("validation_windows_per_unit").get<std::size_t>();
    spec.budget = j.at("budget").get<std::size_t>();
    spec.seed = j.at("seed").get<std::uint64_t>();
    spec.observation_noise = j.value("observation_noise", 0.0);
    if (const json& latent = j.at("latent"); !latent.is_null())
      spec.latent = TrialLatent{.model = latent.at("model").get<std::string>(),
                                .reward = latent.at("reward").get<std::string>(),
                                .distance = latent.at("distance").get<std::string>(),
                                .mc_samples = latent.at("mc_samples").get<std::size_t>(),
                                .lambda_unc = latent.at("lambda_unc").get<double>()};
    if (const json& deployment = j.at("deployment"); !deployment.is_null())
      spec.deployment = TrialDeployment{.draws = deployment.at("draws").get<std::size_t>(),
                                        .noise_v = OptionalFromJson(deployment.at("noise_v")),
                                        .jitter_ps = OptionalFromJson(deployment.at("jitter_ps"))};
    return spec;
  });
}

json TrialOutcome::ToJson() const {
  json window_list = json::array();
  for (const store::WindowRecord& w : windows) window_list.push_back(WindowJson(w));
  json curve_list = json::array();
  json deployment_list = json::array();
  for (const store::DeploymentRecord& d : deployment) deployment_list.push_back(DeploymentJson(d));
  // A diverged loss is NaN or infinite, which JSON cannot hold: such values travel as strings.
  for (const store::CurvePoint& p : curve)
    curve_list.push_back({{"step", p.step},
                          {"metric", p.metric},
                          {"value", std::isfinite(p.value) ? json(p.value) : json(fmt::format("{}", p.value))}});
  return {{"ok", ok},
          {"error", error},
          {"fit_time_s", fit_time_s},
          {"total_time_s", total_time_s},
          {"evaluations", evaluations},
          {"training_windows", training_windows},
          {"windows", std::move(window_list)},
          {"curve", std::move(curve_list)},
          {"deployment", std::move(deployment_list)}};
}

TrialOutcome TrialOutcome::FromJson(const json& j) {
  return Parsing("trial outcome", [&] {
    TrialOutcome outcome;
    outcome.ok = j.at("ok").get<bool>();
    outcome.error = j.at("error").get<std::string>();
    outcome.fit_time_s = j.at("fit_time_s").get<double>();
    outcome.total_time_s = j.at("total_time_s").get<double>();
    outcome.evaluations = j.at("evaluations").get<std::int64_t>();
    outcome.training_windows = j.at("training_windows").get<std::int64_t>();
    for (const json& w : j.at("windows")) outcome.windows.push_back(WindowFromJson(w));
    for (const json& d : j.at("deployment")) outcome.deployment.push_back(DeploymentFromJson(d));
    for (const json& p : j.at("curve")) {
      const json& value = p.at("value");
      outcome.curve.push_back({.step = p.at("step").get<std::int64_t>(),
                               .metric = p.at("metric").get<std::string>(),
                               .value = value.is_string() ? std::stod(value.get<std::string>()) : value.get<double>()});
    }
    return outcome;
  });
}

}  // namespace eqbench::runner
