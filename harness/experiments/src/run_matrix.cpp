#include "eqbench/experiments/run_matrix.hpp"

#include <algorithm>
#include <charconv>
#include <iterator>
#include <span>

#include <fmt/format.h>

#include "eqbench/datasets/dataset.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/latent/model_file.hpp"

namespace eqbench::experiments {

namespace {

using nlohmann::json;

// Version tags inside the hashed identities: changing what is hashed changes the tag, so old and
// new identities can never collide.
constexpr const char* kSeedIdentityTag = "eqbench-seed/1";
constexpr const char* kRunIdentityTag = "eqbench-run/2";  // 2: segments, shifted units, generator version
constexpr std::size_t kRunIdHexDigits = 16;

std::string Sha256Hex(const std::string& text) {
  return Sha256OfBytes(std::as_bytes(std::span(text.data(), text.size())));
}

json DatasetIdentity(const DatasetSpec& dataset) {
  json identity = json::object();
  if (dataset.generated()) {
    identity["preset"] = dataset.preset;
    identity["seed"] = dataset.seed;
    identity["units"] = dataset.units;
    identity["shifted_units"] = dataset.shifted_units;
    identity["samples_per_unit"] = dataset.samples_per_unit;
    identity["generator_version"] = kGeneratorVersion;  // another model of the same preset is another dataset
    if (!dataset.channel_files.empty()) {               // datasets on the synthetic line keep their run_ids
      identity["channel_sha256"] = dataset.channel_sha256;
      identity["units_per_channel"] = dataset.units_per_channel;
      identity["through"] = dataset.through;
    }
  } else {
    identity["checksum"] = dataset.checksum;  // the content, wherever the folder lies
  }
  return identity;
}

// Everything a trial's stored result depends on: a changed budget, window spec or dataset gives
// new run_ids, so resuming never mixes results of different settings.
std::string RunId(const Experiment& experiment, const RunCell& cell) {
  const DataSplit& split = experiment.splits[cell.split];
  json identity = json::object();
  identity["format"] = kRunIdentityTag;
  identity["dataset"] = DatasetIdentity(experiment.dataset);
  identity["windows"] = {{"length", experiment.windows.length},
                         {"stride", experiment.windows.stride},
                         {"count", experiment.windows.count}};
  identity["segments"] = experiment.segments.ToJson();
  identity["budget"] = experiment.budget;
  identity["objective"] = cell.objective;
  identity["scoring"] = cell.scoring;
  identity["plugin"] = cell.row.plugin;
  identity["row"] = cell.row.label;
  identity["options"] = cell.row.options;
  identity["equalizer"] = cell.equalizer;
  identity["train_units"] = split.train_units;
  identity["test_units"] = split.test_units;
  // Not in the seed: a noisy split's fit is its clean twin's, only the test windows differ.
  if (split.observation_noise > 0.0) identity["observation_noise"] = split.observation_noise;
  identity["repetition"] = cell.repetition;
  identity["seed"] = cell.seed;
  // Quick and full runs of one file never share a stored trial, even where their values agree.
  if (!experiment.profile.empty()) identity["profile"] = experiment.profile;
  // A cell with a latent model: the model file and what makes its statistics a value (the state of
  // an eye-objective cell depends on the model and M only). Cells without one keep their run_ids.
  if (const LatentModelRef* model = experiment.latent.ModelOfCell(cell.objective)) {
    const LatentSettings& latent = experiment.latent;
    json settings = {{"mc_samples", latent.mc_samples}};
    if (model->trained_by_run()) {
      settings["train"] = experiment.encoder_training.For(*model).ToJson();  // the split's units are in the identity
      settings["train"]["kind"] = model->train_kind;
      settings["train"]["training_version"] = latent::kTrainingVersion;  // new training code, new trials
    } else {
      settings["model_sha256"] = model->file_sha256;
    }
    if (IsLatentObjective(cell.objective)) {
      settings["reward"] = latent.reward;
      settings["distance"] = latent.DistanceOf(*model);
      settings["lambda_unc"] = latent.lambda_unc;
    }
    identity["latent"] = settings;
    // Deployment rows are stored with the trial: cells scored for deployment get new run_ids.
    if (experiment.deployment) identity["deployment"] = experiment.deployment->ToJson();
  }
  return Sha256Hex(CanonicalJson(identity)).substr(0, kRunIdHexDigits);
}

// A plain-text table: columns padded to their widest entry, numbers right-aligned.
struct Column {
  std::string header;
  bool right_aligned = false;
};

std::string FormatTable(const std::vector<Column>& columns, const std::vector<std::vector<std::string>>& lines) {
  std::vector<std::size_t> widths;
  for (const Column& column : columns) widths.push_back(column.header.size());
  for (const auto& line : lines) {
    for (std::size_t c = 0; c < line.size(); ++c) widths[c] = std::max(widths[c], line[c].size());
  }
  auto format_line = [&](const std::vector<std::string>& cells) {
    std::string text;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (c > 0) text += "  ";
      text += columns[c].right_aligned ? fmt::format("{:>{}}", cells[c], widths[c])
                                       : fmt::format("{:<{}}", cells[c], widths[c]);
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    return text + "\n";
  };
  std::vector<std::string> headers;
  for (const Column& column : columns) headers.push_back(column.header);
  std::string table = format_line(headers);
  for (const auto& line : lines) table += format_line(line);
  return table;
}

std::string DescribeDataset(const DatasetSpec& dataset) {
  const std::string where =
      dataset.generated() ? fmt::format("generated {} seed {}", dataset.preset, dataset.seed)
                          : fmt::format("{} (checksum {})", dataset.path.string(), dataset.checksum.substr(0, 12));
  return fmt::format("{}, {} units x {} samples", where, dataset.units, dataset.samples_per_unit);
}

}  // namespace

std::string CanonicalJson(const json& value) {
  // nlohmann::json keeps object keys in a std::map (sorted); dump() writes no whitespace and
  // numbers in their shortest round-trip form.
  return value.dump();
}

std::uint64_t CellSeed(std::uint64_t master_seed, const MethodRow& row, std::string_view equalizer,
                       const DataSplit& split, std::uint64_t repetition) {
  const json identity = json::array({kSeedIdentityTag, master_seed, row.label, row.options, equalizer,
                                     split.train_units, split.test_units, repetition});
  const std::string digest = Sha256Hex(CanonicalJson(identity));
  // The first 64 bits of the digest, big-endian, with the top bit cleared.
  return std::stoull(digest.substr(0, 16), nullptr, 16) & 0x7fff'ffff'ffff'ffffULL;
}

std::vector<RunCell> BuildRunMatrix(const Experiment& experiment) {
  const std::vector<MethodRow> rows = experiment.Rows();
  std::vector<RunCell> cells;
  for (std::size_t s = 0; s < experiment.splits.size(); ++s) {
    for (const std::string& objective : experiment.objectives) {
      for (const std::string& equalizer : experiment.equalizers) {
        for (const MethodRow& row : rows) {
          if (!row.RunsOn(objective)) continue;
          for (std::uint64_t repetition : experiment.repetitions) {
            RunCell cell;
            cell.index = cells.size();
            cell.row = row;
            cell.equalizer = equalizer;
            cell.split = s;
            cell.objective = objective;
            cell.scoring = experiment.scoring;
            cell.repetition = repetition;
            cell.plugin_missing = experiment.IsMissing(row.plugin);
            cell.seed = CellSeed(experiment.master_seed, row, equalizer, experiment.splits[s], repetition);
            cell.run_id = RunId(experiment, cell);
            cells.push_back(std::move(cell));
          }
        }
      }
    }
  }
  return cells;
}

ShardSpec ShardSpec::Parse(std::string_view text) {
  const std::size_t slash = text.find('/');
  auto whole_number = [](std::string_view part, int* value) {
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), *value);
    return !part.empty() && ec == std::errc() && end == part.data() + part.size() && part.front() != '-';
  };
  ShardSpec shard;
  if (slash == std::string_view::npos || !whole_number(text.substr(0, slash), &shard.index) ||
      !whole_number(text.substr(slash + 1), &shard.count))
    throw InputError("--shard", fmt::format("'{}' is not k/n (two whole numbers with 1 <= k <= n, e.g. 2/4)", text));
  std::string error;
  if (!shard.IsValid(&error)) throw InputError("--shard", error);
  return shard;
}

bool ShardSpec::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error != nullptr) *error = why;
    return false;
  };
  if (count < 1) return fail(fmt::format("{}: n must be at least 1", ToString()));
  if (index < 1 || index > count) return fail(fmt::format("{}: k must be between 1 and n = {}", ToString(), count));
  return true;
}

std::string ShardSpec::ToString() const { return fmt::format("{}/{}", index, count); }

std::vector<RunCell> CellsOfShard(const std::vector<RunCell>& cells, const ShardSpec& shard) {
  std::vector<RunCell> taken;
  std::copy_if(cells.begin(), cells.end(), std::back_inserter(taken),
               [&](const RunCell& cell) { return shard.Takes(cell.index); });
  return taken;
}

std::string RenderRunMatrix(const Experiment& experiment, const std::vector<RunCell>& cells, const ShardSpec& shard) {
  const bool show_split = experiment.splits.size() > 1;
  const bool show_objective = experiment.objectives.size() > 1;
  std::vector<Column> columns = {{"cell", true}, {"run_id"}, {"method"}, {"variant"}, {"equalizer"}};
  if (show_split) columns.push_back({"split"});
  if (show_objective) columns.push_back({"objective"});
  columns.insert(columns.end(), {{"rep", true}, {"seed", true}, {"shard", true}, {"status"}});

  std::vector<std::vector<std::string>> lines;
  std::size_t runs = 0;
  for (const RunCell& cell : cells) {
    std::vector<std::string> line = {std::to_string(cell.index), cell.run_id, cell.row.method_label,
                                     cell.row.variant_label.empty() ? "-" : cell.row.variant_label, cell.equalizer};
    if (show_split) line.push_back(experiment.splits[cell.split].label);
    if (show_objective) line.push_back(cell.objective);
    line.push_back(std::to_string(cell.repetition));
    line.push_back(std::to_string(cell.seed));
    line.push_back(std::to_string(shard.ShardOf(cell.index)));
    std::string status = "run";
    if (cell.plugin_missing) {
      status = fmt::format("missing plugin '{}'", cell.row.plugin);
    } else if (!shard.Takes(cell.index)) {
      status = "other shard";
    } else {
      ++runs;
    }
    line.push_back(status);
    lines.push_back(std::move(line));
  }

  std::string text = fmt::format("experiment '{}' ({}){}\n", experiment.name, experiment.file.string(),
                                 experiment.profile.empty() ? "" : ", profile " + experiment.profile);
  text += fmt::format("dataset: {}\n", DescribeDataset(experiment.dataset));
  text += fmt::format("windows per unit: {} of {} samples at stride {}; budget: {} evaluations per window\n",
                      experiment.windows.count == 0 ? std::string("all") : std::to_string(experiment.windows.count),
                      experiment.windows.length, experiment.windows.stride, experiment.budget);
  text += fmt::format("cells: {}; shard {} runs {}\n", cells.size(), shard.ToString(), runs);
  for (const MissingPlugin& missing : experiment.missing)
    text += fmt::format("missing plugin: '{}' (method '{}', line {}): its cells are not run\n", missing.plugin,
                        missing.method_label, missing.line);
  return text + "\n" + FormatTable(columns, lines);
}

}  // namespace eqbench::experiments
