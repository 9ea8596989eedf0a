// eqbench data generate | import | info | window
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "eqbench/datasets/dataset.hpp"
#include "eqbench/datasets/import.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/labels.hpp"
#include "eqbench/datasets/waveform_io.hpp"
#include "eqbench/eye/eye_labeler.hpp"
#include "progress.hpp"
#include "si_plot_commands.hpp"

namespace eqbench::cli {

namespace {

void Generate(const GeneratorConfig& config, const std::string& out) {
  Progress progress(fmt::format("generating {} units", config.total_units()),
                    static_cast<std::size_t>(config.total_units()));
  const DatasetManifest manifest = WriteSyntheticDataset(out, config, [&](int done, int) { progress.Update(done); });
  progress.Finish();
  fmt::print("wrote {} ({} units, checksum {})\n", out, manifest.units.size(), manifest.Checksum());
}

void Import(const ImportConfig& config, const std::string& out) {
  Progress progress(fmt::format("importing {} captures", config.captures.size()), config.captures.size());
  const DatasetManifest manifest = ImportCaptures(out, config, [&](int done, int) { progress.Update(done); });
  progress.Finish();
  fmt::print("wrote {} ({} units, dt {} ps, checksum {})\n", out, manifest.units.size(), manifest.dt_ps,
             manifest.Checksum());
}

// The unit's insertion loss at 3.2 GHz: the synthetic lines' or the Touchstone through's; null for
// a capture (no channel is known).
nlohmann::json LossAt3p2GHz(const UnitInfo& u) {
  if (u.channel.loss_db) return *u.channel.loss_db;
  if (u.channel_source == "synthetic" && u.params) return u.params->LineLossDb(kLossReportHz);
  return nullptr;
}

// `plots`: also draw every unit's channel there (si_plot_commands.hpp).
void Info(const std::string& dir, const WindowSpec& spec, bool json, const std::string& plots,
          const std::optional<std::filesystem::path>& channel) {
  const Dataset dataset = Dataset::Load(dir);
  if (!plots.empty()) WriteDatasetChannelPlots(dataset, plots, channel, json ? stderr : stdout);
  const DatasetManifest& m = dataset.manifest();
  const WindowLabeler labeler = eye::MakeEyeLabeler(EyeTiming(m.dt_ps, m.ui_ps));
  nlohmann::json units = nlohmann::json::array();
  std::size_t total_windows = 0;
  for (const UnitInfo& u : m.units) total_windows += spec.Offsets(u.samples).size();
  Progress progress("labelling windows", total_windows);
  std::size_t labelled = 0;
  for (const UnitInfo& u : m.units) {
    const UnitLabels labels = LabelUnit(dataset, u.unit, spec, labeler,
                                        [&](std::size_t done, std::size_t) { progress.Update(labelled + done); });
    labelled += labels.offsets.size();
    const auto valid = static_cast<std::size_t>(labels.PassRate() * static_cast<double>(labels.valid.size()) + 0.5);
    const auto flip_rate = [&](std::size_t apart) {
      const std::optional<double> rate = labels.FlipRate(apart);
      return rate ? nlohmann::json(*rate) : nlohmann::json(nullptr);
    };
    units.push_back(
        {{"unit", u.unit},
         {"corner", u.corner},
         {"channel_source", u.channel_source},
         {"samples", u.samples},
         {"windows", labels.offsets.size()},
         {"valid", valid},
         {"invalid", labels.offsets.size() - valid},
         {"pass_rate", labels.PassRate()},
         {"median_raw_area_mv_ps", labels.MedianRawArea()},
         // Windows sharing 80 % of their samples, windows sharing none, and chance.
         {"label_flip_rate_overlapping", flip_rate(spec.length / 5)},
         {"label_flip_rate_adjacent", flip_rate(spec.length)},
         {"label_flip_rate_chance", labels.ChanceFlipRate()},
         {"through", u.channel.through.empty() ? nlohmann::json(nullptr) : nlohmann::json(u.channel.through)},
         {"line_loss_db_at_3p2ghz", LossAt3p2GHz(u)}});
  }
  progress.Finish();
  if (json) {
    const nlohmann::json out = {{"dir", dir},
                                {"source", m.source},
                                {"preset", m.imported() ? nlohmann::json(nullptr) : nlohmann::json(m.preset)},
                                {"seed", m.imported() ? nlohmann::json(nullptr) : nlohmann::json(m.seed)},
                                {"checksum", m.Checksum()},
                                {"dt_ps", m.dt_ps},
                                {"ui_ps", m.ui_ps},
                                {"window", {{"length", spec.length}, {"stride", spec.stride}, {"count", spec.count}}},
                                {"units", units}};
    fmt::print("{}\n", out.dump(2));
    return;
  }
  const std::string origin =
      m.imported() ? std::string("imported captures") : fmt::format("preset {}, seed {}", m.preset, m.seed);
  fmt::print("{}: {}, dt {} ps, UI {} ps, checksum {}\n", dir, origin, m.dt_ps, m.ui_ps, m.Checksum().substr(0, 16));
  fmt::print("windows of {} samples every {} samples\n", spec.length, spec.stride);
  fmt::print("{:>4}  {:<8}  {:<30}  {:>8}  {:>7}  {:>9}  {:>17}  {:>14}  {:>23}\n", "unit", "corner", "channel",
             "samples", "windows", "pass rate", "median area mV.ps", "loss@3.2GHz dB", "label flips 80%/0%/chance");
  const auto percent = [](const nlohmann::json& value) {
    return value.is_null() ? std::string("-") : fmt::format("{:.0f}%", 100.0 * value.get<double>());
  };
  for (const auto& u : units) {
    const std::string loss = u["line_loss_db_at_3p2ghz"].is_null()
                                 ? std::string("-")
                                 : fmt::format("{:.2f}", u["line_loss_db_at_3p2ghz"].get<double>());
    const std::string flips = fmt::format("{}/{}/{}", percent(u["label_flip_rate_overlapping"]),
                                          percent(u["label_flip_rate_adjacent"]), percent(u["label_flip_rate_chance"]));
    fmt::print("{:>4}  {:<8}  {:<30}  {:>8}  {:>7}  {:>8.1f}%  {:>17.0f}  {:>14}  {:>23}\n", u["unit"].get<int>(),
               u["corner"].get<std::string>(), u["channel_source"].get<std::string>(), u["samples"].get<std::size_t>(),
               u["windows"].get<std::size_t>(), 100.0 * u["pass_rate"].get<double>(),
               u["median_raw_area_mv_ps"].get<double>(), loss, flips);
  }
  fmt::print(
      "label flips: the fraction of window pairs whose mask verdicts differ, for windows sharing 80 % of "
      "their samples, windows next to each other (sharing none) and two independent windows (2p(1 - p))\n");
}

void ExtractWindow(const std::string& dir, int unit, std::size_t offset, std::size_t length, const std::string& out) {
  CheckWaveformOutput("--out", out);
  const Dataset dataset = Dataset::Load(dir);
  WriteWaveform(out, dataset.Window(unit, offset, length), dataset.manifest().dt_ps);
  fmt::print("wrote {} ({} samples of unit {} from offset {})\n", out, length, unit, offset);
}

}  // namespace

void AddDataCommands(CLI::App& app) {
  CLI::App* data = app.add_subcommand("data", "Generate, import and inspect datasets");
  data->require_subcommand(1);

  auto* generate = data->add_subcommand("generate", "Generate a synthetic dataset (or one built on a real channel)");
  auto config = std::make_shared<GeneratorConfig>();
  auto out = std::make_shared<std::string>();
  auto channels = std::make_shared<std::vector<std::string>>();
  auto through = std::make_shared<std::string>("auto");
  generate->add_option("--out", *out, "Dataset folder to create (must not exist or be empty)")->required();
  generate->add_option("--preset", config->preset, "Generator preset")->default_val("ddr5-6400");
  CLI::Option* units_flag =
      generate->add_option("--units", config->units, "Units drawn from the nominal population (units 1..N)")
          ->default_val(8);
  generate
      ->add_option("--shifted-units", config->shifted_units,
                   "Units from the shifted corner appended after them (N+1..N+K; units 1..N do not change)")
      ->default_val(0);
  generate->add_option("--samples-per-unit", config->samples_per_unit, "Samples per record (10 ps each)")
      ->default_val(310000)
      ->check(CLI::Range(config->MinSamplesPerUnit(), kMaxWaveformSamples));
  generate->add_option("--seed", config->seed, "Master seed")->default_val(1);
  generate->add_option("--channel", *channels,
                       "Touchstone .s2p/.s4p file replacing the synthetic line; repeat it for a dataset over several "
                       "channels (units in the order of the files)");
  CLI::Option* per_channel_flag =
      generate
          ->add_option("--units-per-channel", config->units_per_channel,
                       "Units on each --channel file, with their own transmitter, noise and pattern draws")
          ->default_val(1);
  generate
      ->add_option("--through", *through,
                   "Through path of the channel files: auto (Sdd21 of a 4-port, S21 of a 2-port), single-ended, "
                   "differential")
      ->default_val("auto");
  generate->callback([config, out, channels, through, units_flag, per_channel_flag] {
    config->through = ParseThroughChoice(*through, "--through");
    if (!channels->empty()) {
      const int files = static_cast<int>(channels->size());
      // One file and --units N: N units on it (as before --units-per-channel existed).
      if (files == 1 && units_flag->count() > 0 && per_channel_flag->count() == 0)
        config->units_per_channel = config->units;
      if (units_flag->count() > 0 && config->units != files * config->units_per_channel)
        throw InputError("--units", fmt::format("{} units do not match {} --channel files x {} --units-per-channel",
                                                config->units, files, config->units_per_channel));
      config->channel_files.assign(channels->begin(), channels->end());
      config->units = files * config->units_per_channel;
    }
    config->mask_margin_probe = eye::MakeMaskMarginProbe(EyeTiming(config->dt_ps, config->ui_ps));
    Generate(*config, *out);
  });

  auto* import =
      data->add_subcommand("import", "Import captures (npy or CSV, one file or folder per unit) as a dataset");
  auto import_config = std::make_shared<ImportConfig>();
  auto import_out = std::make_shared<std::string>();
  auto import_dt = std::make_shared<double>(0.0);
  auto captures = std::make_shared<std::vector<std::string>>();
  import
      ->add_option("CAPTURE", *captures,
                   "Per unit: a d_o file (.npy, .csv, .txt), or a folder holding d_o.<ext> and optionally d_i.<ext>")
      ->required();
  import->add_option("--out", *import_out, "Dataset folder to create (must not exist or be empty)")->required();
  CLI::Option* dt_flag = import->add_option(
      "--dt-ps", *import_dt, "Sample spacing of files without a time column, ps (a time column must agree)");
  import->add_option("--ui-ps", import_config->ui_ps, "Unit interval of the captured link, ps")->default_val(kDdr5UiPs);
  import->callback([import_config, import_out, import_dt, dt_flag, captures] {
    if (dt_flag->count() > 0) import_config->dt_ps = *import_dt;
  import_config->captures.assign(captures->begin(), captures->end());
  Import(*import_config, *import_out);
});

auto* info = data->add_subcommand("info", "Units, lengths, label balance and median raw eye area per unit");
auto dir = std::make_shared<std::string>();
auto spec = std::make_shared<WindowSpec>();
auto json = std::make_shared<bool>(false);
info->add_option("DIR", *dir, "Dataset folder")->required();
info->add_option("--stride", spec->stride, "Window stride in samples")->default_val(1000);
info->add_option("--count", spec->count, "Windows per unit (0: all that fit)")->default_val(0);
info->add_flag("--json", *json, "Print one JSON object");
auto plots = std::make_shared<std::string>();
auto info_channel = std::make_shared<std::string>();
info->add_option("--plots", *plots, "Also draw each unit's pulse response and insertion loss into this folder");
info->add_option("--channel", *info_channel, "The Touchstone file the dataset was generated on (for --plots)");
info->callback([dir, spec, json, plots, info_channel] {
  std::string error;
  if (!spec->IsValid(&error)) throw InputError("--stride", error);
  if (!info_channel->empty() && plots->empty()) throw InputError("--channel", "only with --plots");
  Info(*dir, *spec, *json, *plots, ChannelFlag(*info_channel));
});

auto* window = data->add_subcommand("window", "Write one window of a unit's d_o as .npy or CSV");
auto unit = std::make_shared<int>(1);
auto offset = std::make_shared<std::size_t>(0);
auto length = std::make_shared<std::size_t>(kWindowSamples);
auto window_out = std::make_shared<std::string>();
window->add_option("DIR", *dir, "Dataset folder")->required();
window->add_option("--unit", *unit, "Unit (1-based)")->required();
window->add_option("--offset", *offset, "First sample of the window")->required();
window->add_option("--length", *length, "Window length in samples")->default_val(kWindowSamples);
window->add_option("--out", *window_out, "Output: .npy, or .csv/.txt (a CSV with the header time_ps,v_V)")->required();
window->callback([dir, unit, offset, length, window_out] {
  ExtractWindow(*dir, *unit, *offset, *length, *window_out);
});
}  // namespace eqbench::cli

}  // namespace eqbench::cli
