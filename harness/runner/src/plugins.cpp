#include "eqbench/runner/plugins.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "eqbench/datasets/input_error.hpp"

namespace eqbench::runner {

sdk::OptionValues OptionValuesFromJson(const nlohmann::json& options) {
  sdk::OptionValues values;
  for (const auto& [key, value] : options.items()) {
    if (value.is_boolean()) {
      values.emplace(key, value.get<bool>());
    } else if (value.is_number_integer()) {
      values.emplace(key, value.get<std::int64_t>());
    } else if (value.is_number()) {
      values.emplace(key, value.get<double>());
    } else if (value.is_string()) {
      values.emplace(key, value.get<std::string>());
    } else {
      throw InputError("option '" + key + "'",
                       "must be an integer, a number, a boolean or a string, not " + std::string(value.type_name()));
    }
  }
  return values;
}

std::function<std::optional<experiments::InstalledPlugin>(std::string_view)> PluginLookup(
    const plugin_host::PluginHost& host) {
  return [&host](std::string_view name) -> std::optional<experiments::InstalledPlugin> {
    const std::vector<std::string> names = host.names();
    if (std::find(names.begin(), names.end(), name) == names.end()) return std::nullopt;
    const plugin_host::PluginInfo& plugin = host.Load(name);
    std::vector<std::string> file_options;
    for (const sdk::OptionSpec& spec : plugin.options)
      if (spec.type == sdk::OptionType::kFile) file_options.push_back(spec.name);
    return experiments::InstalledPlugin{
        .check_options = [&plugin](const nlohmann::json& options) -> std::optional<experiments::OptionsProblem> {
          std::string problem;
          sdk::OptionValues values;
          try {
            values = OptionValuesFromJson(options);
          } catch (const InputError& e) {
            return experiments::OptionsProblem{.option = {}, .problem = e.what()};
          }
          if (sdk::ValidateOptions(plugin.options, values, &problem)) return std::nullopt;
          // The SDK's message quotes the option it is about: point the experiment's error at it.
          std::string option;
          for (const auto& [key, value] : values)
            if (problem.find("'" + key + "'") != std::string::npos) option = key;
          return experiments::OptionsProblem{.option = option, .problem = problem};
        },
        .file_options = std::move(file_options)};
  };
}

void HostedOptimizerAdapter::Fit(sdk::TrainingSet& training, sdk::Progress& progress) {
  std::string error;
  if (!hosted_.Fit(training, progress, &error)) throw std::runtime_error(error);
}

}  // namespace eqbench::runner
