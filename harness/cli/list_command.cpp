// eqbench list: the optimizer plugins eqbench finds (with their options) and the evaluators.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "eqbench/plugin_host/plugin_host.hpp"
#include "eqbench/sdk/fields.hpp"

namespace eqbench::cli {

namespace {

struct EvaluatorInfo {
  const char* name;
  const char* summary;
};

// The objectives an experiment can optimize against.
constexpr EvaluatorInfo kEvaluators[] = {
    {"eye",
     "the true eye diagram: window area of the equalized window in mV.ps (maximized); every answer is scored by it"},
    {"latent",
     "the Information-Bottleneck latent proxy (docs/latent.md): -SW2(latent, anchor) - 0.1 sigma_unc, or the "
     "improvement of the distance to the anchor; needs a model ([evaluators.latent] model)"},
};

nlohmann::json ValueJson(const sdk::OptionValue& value) {
  return std::visit([](const auto& x) { return nlohmann::json(x); }, value);
}

// A bound as the option's type: 2 for an int, 2.0 for a double, null when absent.
nlohmann::json BoundJson(const sdk::OptionSpec& spec, const std::optional<double>& bound) {
  if (!bound) return nullptr;
  if (spec.type == sdk::OptionType::kInt) return static_cast<std::int64_t>(*bound);
  return *bound;
}

// "paper", "ours", or null when the plugin does not say.
nlohmann::json OriginJson(sdk::OptionOrigin origin) {
  if (origin == sdk::OptionOrigin::kUnstated) return nullptr;
  return sdk::OriginName(origin);
}

nlohmann::json OptionJson(const sdk::OptionSpec& spec) {
  return {{"name", spec.name},
          {"type", sdk::TypeName(spec.type)},
          {"required", spec.required},
          {"default", spec.required ? nlohmann::json(nullptr) : ValueJson(spec.default_value)},
          {"min", BoundJson(spec, spec.min)},
          {"max", BoundJson(spec, spec.max)},
          {"choices", spec.choices},
          {"doc", sdk::SplitOrigin(spec.doc).doc},
          {"origin", OriginJson(sdk::SplitOrigin(spec.doc).origin)}};
}

// What values an option takes: "[2, 64]", ">= 0", "one of "A", "B"", "any".
std::string AllowedText(const sdk::OptionSpec& spec) {
  if (spec.min && spec.max) return fmt::format("[{}, {}]", sdk::NumberText(*spec.min), sdk::NumberText(*spec.max));
  if (spec.min) return ">= " + sdk::NumberText(*spec.min);
  if (spec.max) return "<= " + sdk::NumberText(*spec.max);
  if (!spec.choices.empty()) return "one of " + sdk::ChoicesText(spec.choices);
  if (spec.type == sdk::OptionType::kFile) return "a readable file";
  return spec.type == sdk::OptionType::kBool ? "true, false" : "any";
}

// The default column: the value, or "required" when the experiment must give one.
std::string DefaultText(const sdk::OptionSpec& spec) {
  return spec.required ? "required" : sdk::OptionValueText(spec.default_value);
}

void PrintOptions(const sdk::OptionsSchema& options) {
  std::size_t name_width = 0;
  std::size_t default_width = 0;
  std::size_t allowed_width = 0;
  for (const sdk::OptionSpec& spec : options) {
    name_width = std::max(name_width, spec.name.size());
    default_width = std::max(default_width, DefaultText(spec).size());
    allowed_width = std::max(allowed_width, AllowedText(spec).size());
  }
  for (const sdk::OptionSpec& spec : options) {
    const sdk::DocAndOrigin doc = sdk::SplitOrigin(spec.doc);
    // The default's origin ("paper", "ours"; "-" unstated) in a column of its own, as --json has it.
    const std::string origin =
        doc.origin == sdk::OptionOrigin::kUnstated ? "-" : std::string(sdk::OriginName(doc.origin));
    fmt::print("    {:<{}}  {:<6}  {:<{}}  {:<{}}  {:<5}  {}\n", spec.name, name_width, sdk::TypeName(spec.type),
               DefaultText(spec), default_width, AllowedText(spec), allowed_width, origin, doc.doc);
  }
}

void List(bool json, bool strict) {
  const plugin_host::PluginHost host(plugin_host::PluginHost::DefaultFolders());
  const plugin_host::PluginScan scan = host.LoadEach();
  // A bad file does not hide the good plugins: one warning line each, or with --strict an error.
  for (const plugin_host::PluginProblem& problem : scan.problems)
    fmt::print(stderr, "eqbench{}: {}: {}\n", strict ? ": error" : " list: warning", problem.file.string(),
               problem.reason);
  if (strict && !scan.problems.empty()) throw ExitStatus{2};
  std::vector<std::string> folders;
  for (const auto& folder : host.folders()) folders.push_back(folder.string());
  if (json) {
    nlohmann::json out = {{"plugins", nlohmann::json::array()},
                          {"evaluators", nlohmann::json::array()},
                          {"plugin_folders", folders},
                          {"problems", nlohmann::json::array()}};
    for (const plugin_host::PluginInfo* plugin : scan.plugins) {
      nlohmann::json options = nlohmann::json::array();
      for (const sdk::OptionSpec& spec : plugin->options) options.push_back(OptionJson(spec));
      out["plugins"].push_back({{"name", plugin->name},
                                {"version", plugin->version},
                                {"summary", plugin->summary},
                                {"kind", sdk::MethodKindName(plugin->kind)},
                                {"options", options},
                                {"file", plugin->file.string()}});
    }
    for (const plugin_host::PluginProblem& problem : scan.problems)
      out["problems"].push_back({{"file", problem.file.string()}, {"reason", problem.reason}});
    for (const EvaluatorInfo& evaluator : kEvaluators)
      out["evaluators"].push_back({{"name", evaluator.name}, {"summary", evaluator.summary}});
    fmt::print("{}\n", out.dump(2));
    return;
  }
  fmt::print("plugins ({} in {}{}):\n", scan.plugins.size(),
             folders.empty() ? "no plugin folder" : fmt::format("{}", fmt::join(folders, ", ")),
             scan.problems.empty() ? "" : fmt::format("; {} file(s) refused, see above", scan.problems.size()));
  for (const plugin_host::PluginInfo* plugin : scan.plugins) {
    fmt::print("  {} {} ({}): {}\n", plugin->name, plugin->version, sdk::MethodKindName(plugin->kind), plugin->summary);
    PrintOptions(plugin->options);
  }
  fmt::print("evaluators:\n");
  for (const EvaluatorInfo& evaluator : kEvaluators) fmt::print("  {}: {}\n", evaluator.name, evaluator.summary);
}

}  // namespace

void AddListCommand(CLI::App& app) {
  auto* list = app.add_subcommand("list", "The optimizer plugins (with their options) and the evaluators");
  auto json = std::make_shared<bool>(false);
  auto strict = std::make_shared<bool>(false);
  list->add_flag("--json", *json, "Print one JSON object");
  list->add_flag("--strict", *strict,
                 "A file on the plugin path that cannot be used is an error (exit 2), not a warning");
  list->callback([=] { List(*json, *strict); });
}

}  // namespace eqbench::cli
