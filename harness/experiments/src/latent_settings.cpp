#include "latent_settings.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "eqbench/datasets/dataset.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/latent/encoder_config.hpp"
#include "eqbench/latent/geometry.hpp"
#include "eqbench/latent/model_file.hpp"
#include "eqbench/latent/reward.hpp"

namespace eqbench::experiments {

namespace internal {

namespace {

// More MC-dropout passes than this is a typo (each costs a pass of the encoder's small layers).
constexpr std::int64_t kMaxMcSamples = 100000;

// Where a latent objective's model is set, for the message of an objective without one.
std::string ModelKeyOf(std::string_view objective) {
  return objective == kLatent ? "model = \"FILE\"" : fmt::format("models.{} = \"FILE\"", ModelNameOf(objective));
}

// A model file: readable and whole, trained on windows of the experiment's length, on this
// dataset (a generated dataset is checked when the run has generated it), and on no test unit.
LatentModelRef ReadModelFile(const TomlReader& reader, const toml::node& node, const KeyPath& path,
                             std::string objective, const Experiment& experiment, const std::filesystem::path& file) {
  const std::string text = reader.StringElement(node, path);
  if (text.empty()) reader.Fail(node, path, "must not be empty");
  LatentModelRef ref;
  ref.objective = std::move(objective);
  ref.path = file.parent_path() / text;
  latent::ModelExpectations expected;
  expected.input_length = experiment.windows.length;
  if (!experiment.dataset.generated()) expected.dataset_checksum = experiment.dataset.checksum;
  try {
    const latent::ModelHeader header = latent::ReadModelHeader(ref.path, expected, /*verify_payload=*/true);
    ref.train_units = header.dataset.train_units;
    ref.file_sha256 = Sha256OfFile(ref.path);
  } catch (const InputError& error) {
    reader.Fail(node, path, error.what());
  }
  for (const DataSplit& split : experiment.splits)
    for (int unit : split.test_units)
      if (std::find(ref.train_units.begin(), ref.train_units.end(), unit) != ref.train_units.end())
        reader.Fail(node, path,
                    fmt::format("the model was trained on unit {}, a test unit of split '{}': the proxy would have "
                                "seen the windows it is scored on",
                                unit, split.label));
  return ref;
}

// A model of `train`: a kind, or a table { kind = "...", input = "...", lambda_area = x }
// overriding [encoder_training].
LatentModelRef ReadTrainedModel(const TomlReader& reader, const toml::node& node, const KeyPath& at,
                                std::string objective) {
  LatentModelRef ref;
  ref.objective = std::move(objective);
  if (const toml::table* own = node.as_table()) {
    reader.RefuseUnknownKeys(*own, at, {"kind", "input", "lambda_area"});
    const std::optional<std::string> kind = reader.OptionalString(*own, at, "kind");
    if (!kind) reader.Fail(node, at.Key("kind"), "missing: the encoder kind");
    ref.train_kind = *kind;
    if (own->get("input") != nullptr)
      ref.train_input = reader.Choice(*own, at, "input", "", latent::InputTransformNames());
    if (const std::optional<double> lambda = reader.OptionalNumber(*own, at, "lambda_area")) {
      if (!(std::isfinite(*lambda) && *lambda >= 0.0 && *lambda < 1e6))
        reader.Fail(*own->get("lambda_area"), at.Key("lambda_area"), "must be in [0, 1e+06)");
      ref.train_lambda_area = *lambda;
    }
  } else {
    ref.train_kind = reader.StringElement(node, at);
  }
  if (!latent::KindFromName(ref.train_kind))
    reader.Fail(node, at,
                fmt::format("'{}' is not an encoder kind ({})", ref.train_kind, fmt::join(latent::KindNames(), ", ")));
  return ref;
}

}  // namespace

bool IsModelName(std::string_view name) {
  if (name.empty()) return false;
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

std::string LatentObjectiveOf(std::string_view model_name) { return fmt::format("{}{}", kLatentPrefix, model_name); }

std::string_view ModelNameOf(std::string_view objective) {
  return objective.starts_with(kLatentPrefix) ? objective.substr(kLatentPrefix.size()) : std::string_view();
}

LatentSettings ReadLatentSettings(const TomlReader& reader, const toml::table& evaluators,
                                  const KeyPath& evaluators_path, const Experiment& experiment,
                                  const std::filesystem::path& file) {
  const KeyPath path = evaluators_path.Key("latent");
  const toml::table* table = reader.OptionalTable(evaluators, evaluators_path, "latent");
  const toml::node& objective_node = TomlReader::NodeOrTable(evaluators, "objective");
  LatentSettings latent;
  if (table == nullptr) {
    for (const std::string& objective : experiment.objectives)
      if (IsLatentObjective(objective))
        reader.Fail(objective_node, evaluators_path.Key("objective"),
                    fmt::format("'{}' needs its model: [evaluators.latent] {}", objective, ModelKeyOf(objective)));
    return latent;
  }
  reader.RefuseUnknownKeys(
      *table, path,
      {"model", "models", "train", "distances", "state", "reward", "distance", "mc_samples", "lambda_unc"});
  if (const toml::node* model = table->get("model"))
    latent.models.push_back(ReadModelFile(reader, *model, path.Key("model"), std::string(kLatent), experiment, file));
  if (const toml::table* models = reader.OptionalTable(*table, path, "models")) {
    for (auto&& [name, node] : *models) {
      const KeyPath at = path.Key("models").Key(name.str());
      if (!IsModelName(name.str())) reader.Fail(node, at, "a model name is letters, digits, '_' and '-'");
      latent.models.push_back(ReadModelFile(reader, node, at, LatentObjectiveOf(name.str()), experiment, file));
    }
  }
  if (const toml::table* trained = reader.OptionalTable(*table, path, "train")) {
    for (auto&& [name, node] : *trained) {
      const KeyPath at = path.Key("train").Key(name.str());
      if (!IsModelName(name.str())) reader.Fail(node, at, "a model name is letters, digits, '_' and '-'");
      const std::string objective = LatentObjectiveOf(name.str());
      if (latent.Find(objective) != nullptr) reader.Fail(node, at, fmt::format("'{}' is also in models", name.str()));
      latent.models.push_back(ReadTrainedModel(reader, node, at, objective));
    }
  }
  latent.reward = reader.Choice(*table, path, "reward", latent.reward, latent::RewardNames());
  latent.distance = reader.Choice(*table, path, "distance", latent.distance, latent::DistanceNames());
  if (const toml::table* distances = reader.OptionalTable(*table, path, "distances")) {
    for (auto&& [name, node] : *distances) {
      const KeyPath at = path.Key("distances").Key(name.str());
      LatentModelRef* model = nullptr;
      for (LatentModelRef& m : latent.models)
        if (m.objective == LatentObjectiveOf(name.str())) model = &m;
      if (model == nullptr) reader.Fail(node, at, "no model of models or train has this name");
      model->distance = reader.StringElement(node, at);
      const std::vector<std::string> known = latent::DistanceNames();
      if (std::find(known.begin(), known.end(), model->distance) == known.end())
        reader.Fail(node, at, fmt::format("'{}' is not one of {}", model->distance, fmt::join(known, ", ")));
    }
  }
  latent.mc_samples = reader.IntegerInRange(*table, path, "mc_samples", 2, kMaxMcSamples, latent.mc_samples);
  if (const std::optional<double> lambda = reader.OptionalNumber(*table, path, "lambda_unc")) {
    if (!(std::isfinite(*lambda) && *lambda >= 0.0))
      reader.Fail(*table->get("lambda_unc"), path.Key("lambda_unc"), "must be a finite number >= 0");
    latent.lambda_unc = *lambda;
  }
  latent.state = latent.Find(kLatent) != nullptr ? std::string(kLatent) : "";
  if (const std::optional<std::string> state = reader.OptionalString(*table, path, "state")) {
    if (!state->empty() && latent.Find(*state) == nullptr)
      reader.Fail(*table->get("state"), path.Key("state"),
                  fmt::format("'{}' is not one of the models ('latent' for `model`, 'latent:<name>' for models.<name>)",
                              *state));
    latent.state = *state;
  }
  for (const std::string& objective : experiment.objectives)
    if (IsLatentObjective(objective) && latent.Find(objective) == nullptr)
      reader.Fail(objective_node, evaluators_path.Key("objective"),
                  fmt::format("'{}' has no model in [evaluators.latent] ({})", objective, ModelKeyOf(objective)));
  return latent;
}

}  // namespace internal

bool IsLatentObjective(std::string_view objective) {
  return objective == internal::kLatent || objective.starts_with(internal::kLatentPrefix);
}

const LatentModelRef* LatentSettings::Find(std::string_view objective) const {
  for (const LatentModelRef& model : models)
    if (model.objective == objective) return &model;
  return nullptr;
}

const LatentModelRef* LatentSettings::ModelOfCell(std::string_view objective) const {
  return IsLatentObjective(objective) ? Find(objective) : state.empty() ? nullptr : Find(state);
}

std::filesystem::path LatentModelRef::TrainedFile(const std::filesystem::path& run_dir,
                                                  const std::string& split) const {
  return run_dir / "models" / fmt::format("{}-{}.model", internal::ModelNameOf(objective), split);
}

}  // namespace eqbench::experiments
