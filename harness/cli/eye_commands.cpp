// eqbench eye | equalize | eye-report
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/channel_response.hpp"
#include "eqbench/datasets/dataset.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/waveform_io.hpp"
#include "eqbench/equalizers/equalizer.hpp"
#include "eqbench/equalizers/grid_search.hpp"
#include "eqbench/equalizers/physical_params.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/plots/eye_plot.hpp"
#include "eqbench/plots/si_plots.hpp"
#include "si_plot_commands.hpp"

namespace eqbench::cli {

namespace fs = std::filesystem;

InputError FieldError(const std::string& message, std::span<const FieldFlag> flags, const std::string& where) {
  for (const FieldFlag& f : flags) {
    const std::string prefix = std::string(f.field) + ": ";
    if (message.rfind(prefix, 0) == 0) return InputError(std::string(f.flag), message.substr(prefix.size()));
  }
  return InputError(where, message);
}

void CheckWaveformOutput(const std::string& flag, const std::string& path) {
  try {
    CheckWaveformExtension(path);
  } catch (const InputError& e) {
    throw InputError(flag, e.what());
  }
}

namespace {

nlohmann::json EyeJson(const eye::EyeResult& r) {
  return {{"window_area_mv_ps", r.window_area_mv_ps},
          {"mask_pass", r.mask_pass},
          {"eye_height_mv", r.eye_height_mv},
          {"eye_width_ps", r.eye_width_ps},
          {"vref_mv", r.vref_mv},
          {"center_ps", r.center_ps},
          {"center_mv", r.center_mv},
          {"n_columns", r.n_columns},
          {"run_start", r.run_start},
          {"run_length", r.run_length},
          {"center_column", r.center_column}};
}

void PrintEye(const eye::EyeResult& r) {
  fmt::print(
      "window area  {:.1f} mV.ps\nmask         {}\neye height   {:.1f} mV\neye width    {:.1f} ps\n"
      "vref         {:.1f} mV\ncentre       {:.2f} ps, {:.1f} mV\n",
      r.window_area_mv_ps, r.mask_pass ? "pass" : "fail", r.eye_height_mv, r.eye_width_ps, r.vref_mv, r.center_ps,
      r.center_mv);
}

// Evaluator validation errors become input errors about the file they concern.
template <typename F>
auto AboutFile(const std::string& file, F&& f) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    throw InputError(file, e.what());
  }
}

// A sample spacing and what the user knows it as, for messages.
struct SampleSpacing {
  double dt_ps;
  std::string name;  // "--dt-ps", "the time step of w.csv"
};

// The time base: --dt-ps, or the file's own (a CSV time column); both must agree.
SampleSpacing ResolveDt(const Waveform& wave, const std::string& file, std::optional<double> flag_dt_ps) {
  if (flag_dt_ps && wave.dt_ps && !(std::abs(*flag_dt_ps - *wave.dt_ps) <= 1e-6 * *wave.dt_ps))
    throw InputError(
        "--dt-ps", fmt::format("{} ps contradicts the time column of {} (dt = {} ps)", *flag_dt_ps, file, *wave.dt_ps));
  if (flag_dt_ps) return {*flag_dt_ps, "--dt-ps"};
  if (wave.dt_ps) return {*wave.dt_ps, "the time step of " + file};
  return {kDefaultDtPs, "--dt-ps"};
}

std::vector<double> ParseParams(const std::string& text, int expected, const std::vector<std::string>& names) {
  std::vector<double> params;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size())
      throw InputError("--params", fmt::format("'{}' (value {}) is not a number", item, params.size() + 1));
    if (!(value >= 0.0 && value <= 1.0))
      throw InputError(
          "--params", fmt::format("{} = {} is outside [0, 1]", names[std::min(params.size(), names.size() - 1)], item));
    params.push_back(value);
  }
  if (static_cast<int>(params.size()) != expected)
    throw InputError("--params",
                     fmt::format("expected {} values ({}), got {}", expected, fmt::join(names, ","), params.size()));
  return params;
}

std::unique_ptr<equalizers::Equalizer> MakeEqualizerFromFlags(const std::string& eq, const std::string& dfe_mode,
                                                              const SampleSpacing& dt, double ui_ps) {
  equalizers::DfeOptions dfe{.dt_ps = dt.dt_ps, .ui_ps = ui_ps};
  if (dfe_mode == "paper") {
    dfe.mode = equalizers::DfeMode::kPaper;
  } else if (dfe_mode != "physical") {
    throw InputError("--dfe-mode", fmt::format("unknown mode '{}' (known: physical, paper)", dfe_mode));
  }
  const std::vector<std::string> known = equalizers::EqualizerNames();
  if (std::find(known.begin(), known.end(), eq) == known.end())
    throw InputError("--eq", fmt::format("unknown equalizer '{}' (known: {})", eq, fmt::join(known, ", ")));
  try {
    return equalizers::MakeEqualizer(eq, dfe, equalizers::CtleOptions{.dt_ps = dt.dt_ps});
  } catch (const std::invalid_argument& e) {  // a known equalizer refuses the time base
    throw InputError(fmt::format("--eq {}", eq), fmt::format("cannot equalize at {} = {} ps with a UI of {} ps: {}",
                                                             dt.name, dt.dt_ps, ui_ps, e.what()));
  }
}

struct EyeFlags {
  std::optional<double> dt_ps;
  double ui_ps = kDdr5UiPs;
  double resolution_ps = 1.0;
  std::optional<double> vref_mv;

  eye::EyeOptions Options(const SampleSpacing& dt) const {
    eye::EyeOptions o = EyeTiming(dt.dt_ps, ui_ps);
    o.resolution_ps = resolution_ps;
    if (vref_mv) o.vref_v = *vref_mv * 1e-3;
    const eye::EyeOptionNames names{.dt_ps = dt.name,
                                    .ui_ps = "--ui-ps",
                                    .resolution_ps = "--resolution-ps",
                                    .vref = "--vref-mv",
                                    .mask_width_ps = "the mask width",
                                    .mask_half_height_v = "the mask's half height"};
    std::string error;
    if (!o.IsValid(&error, names)) throw InputError("", error);
    return o;
  }
};

// The waveform files the eye commands read, for their --help.
const std::string kWaveformFilesHelp = fmt::format(
    "Waveform files: .npy (1-D float32 or float64, volts) or CSV (.csv, .txt): one value per line, or two\n"
    "columns time,value separated by ',', ';' or spaces. An optional header line names the columns and their\n"
    "units, as a suffix after '_', ' ' or '/', in brackets, or as the whole name: time_ns,v_mV or\n"
    "t[ps];value[V]. Time units: s, ms, us, ns, ps, fs; voltage units: V, mV (any case). A column without a\n"
    "unit holds volts or seconds, but a time column without a unit is read as seconds only when its step is\n"
    "a sample spacing eqbench handles ({} ps to {} ps); otherwise name the unit (time_ps). Samples within\n"
    "+-{} V, at most {} of them; times uniformly spaced (within 1%). docs/datasets.md has the details.",
    kMinDtPs, kMaxDtPs, kMaxAbsSignalV, kMaxWaveformSamples);

void AddEyeFlags(CLI::App* cmd, EyeFlags& flags) {
  cmd->add_option(
      "--dt-ps", flags.dt_ps,
      fmt::format("Sample spacing in ps, {} to {} (default: the file's time column, else 10)", kMinDtPs, kMaxDtPs));
  cmd->add_option("--ui-ps", flags.ui_ps, fmt::format("Unit interval in ps, {} to {}", kMinUiPs, kMaxUiPs))
      ->default_val(kDdr5UiPs);
  cmd->add_option(
         "--resolution-ps", flags.resolution_ps,
         fmt::format("Interpolation grid in ps, at least {} ps and UI/{} (docs/physics.md 4.6), at most the UI",
                     kMinEyeResolutionPs, eye::kMaxEyeColumns))
      ->default_val(1.0);
  cmd->add_option("--vref-mv", flags.vref_mv, "Decision threshold in mV (default: from the window)");
  cmd->footer(kWaveformFilesHelp);
}

void Eye(const std::string& file, const EyeFlags& flags, bool json, const std::string& png) {
  std::string png_extension = fs::path(png).extension().string();
  std::transform(png_extension.begin(), png_extension.end(), png_extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (!png.empty() && png_extension != ".png") throw InputError("--png", fmt::format("{} does not end in .png", png));
  const Waveform wave = ReadWaveform(file);
  const eye::EyeOptions options = flags.Options(ResolveDt(wave, file, flags.dt_ps));
  const eye::EyeResult r = AboutFile(file, [&] { return eye::AnalyzeEye(wave.samples_v, options); });
  if (!png.empty()) {
    const plots::EyePanel panel{fs::path(file).filename().string(), wave.samples_v};
    plots::WriteEyePng(png, std::span(&panel, 1), options);
  }
  if (json) {
    fmt::print("{}\n", EyeJson(r).dump(2));
  } else {
    PrintEye(r);
  }
}

nlohmann::json ComparisonJson(const eye::EyeResult& raw, const eye::EyeResult& equalized) {
  const std::optional<double> improvement = eye::ImprovementPercent(raw.window_area_mv_ps, equalized.window_area_mv_ps);
  return {{"raw", EyeJson(raw)},
          {"equalized", EyeJson(equalized)},
          {"raw_area_mv_ps", raw.window_area_mv_ps},
          {"equalized_area_mv_ps", equalized.window_area_mv_ps},
          {"improvement_percent", improvement ? nlohmann::json(*improvement) : nlohmann::json(nullptr)},
          {"excluded_below_floor", !improvement.has_value()},
          {"raw_area_floor_mv_ps", eye::kMinRawAreaMvPs}};
}

void PrintComparison(const nlohmann::json& c) {
  fmt::print("raw area        {:.1f} mV.ps ({})\nequalized area  {:.1f} mV.ps ({})\n",
             c["raw_area_mv_ps"].get<double>(), c["raw"]["mask_pass"].get<bool>() ? "mask pass" : "mask fail",
             c["equalized_area_mv_ps"].get<double>(),
             c["equalized"]["mask_pass"].get<bool>() ? "mask pass" : "mask fail");
  if (c["improvement_percent"].is_null()) {
    fmt::print("improvement     excluded (raw area below the {:.0f} mV.ps floor)\n",
               c["raw_area_floor_mv_ps"].get<double>());
  } else {
    fmt::print("improvement     {:+.1f} %\n", c["improvement_percent"].get<double>());
  }
}

struct EqualizeFlags {
  std::string eq = "dfe4";
  std::string params;
  std::string dfe_mode = "physical";
};

void Equalize(const std::string& file, const EyeFlags& eye_flags, const EqualizeFlags& flags, const std::string& out,
              bool json) {
  CheckWaveformOutput("--out", out);
  const Waveform wave = ReadWaveform(file);
  const SampleSpacing dt = ResolveDt(wave, file, eye_flags.dt_ps);
  const eye::EyeOptions options = eye_flags.Options(dt);
  auto equalizer = MakeEqualizerFromFlags(flags.eq, flags.dfe_mode, dt, options.ui_ps);
  const std::vector<double> params = ParseParams(flags.params, equalizer->num_params(), equalizer->param_names());
  std::vector<float> equalized(wave.samples_v.size());
  eye::EyeAnalyzer analyzer(options);
  const auto [raw, eq] = AboutFile(file, [&] {
    equalizer->Apply(wave.samples_v, params, equalized);
    const eye::EyeResult raw_eye = analyzer.Analyze(wave.samples_v);
    return std::pair(raw_eye, analyzer.Analyze(equalized));
  });
  WriteWaveform(out, equalized, options.dt_ps);
  nlohmann::json c = ComparisonJson(raw, eq);
  c["equalizer"] = flags.eq;
  c["params"] = params;
  c["out"] = out;
  if (json) {
    fmt::print("{}\n", c.dump(2));
  } else {
    PrintComparison(c);
    fmt::print("wrote {}\n", out);
  }
}

struct ReportFlags {
  std::string data;
  int unit = 1;
  std::size_t offset = 0;
  std::string eq = "dfe4";
  int levels = 5;
  std::string out;
  std::string channel;  // the Touchstone file of a dataset generated on one
};

// The parameters as an SI engineer reads them, for the eye picture's title: taps in mV, the CTLE's
// gains in dB.
std::string PhysicalSummary(const std::string& equalizer, std::span<const double> params,
                            const std::vector<equalizers::PhysicalParam>& rows) {
  std::vector<std::string> taps;
  const bool with_ctle = params.size() == 8;
  for (const equalizers::PhysicalParam& row : rows)
    if (row.unit == "mV") taps.push_back(fmt::format("{:+.{}f}", row.value, with_ctle ? 0 : 1));
  if (!with_ctle) return fmt::format("{}: taps {} mV", equalizer, fmt::join(taps, ", "));
  return fmt::format("{}: CTLE {:+.1f} dB DC, {:+.1f} dB HF; taps {} mV", equalizer, rows[0].value,
                     equalizers::CtleHighFrequencyGainDb(params.first(4)), fmt::join(taps, " "));
}

void PrintPhysicalParams(const std::vector<equalizers::PhysicalParam>& rows) {
  fmt::print("parameters      {:<5} {:>10} {:>10}\n", "name", "normalized", "physical");
  for (const equalizers::PhysicalParam& row : rows)
    fmt::print("                {:<5} {:>10.3f} {:>7.2f} {:<3}  {}\n", row.name, row.normalized, row.value, row.unit,
               row.meaning);
}

nlohmann::json PhysicalParamsJson(const std::vector<equalizers::PhysicalParam>& rows) {
  nlohmann::json json = nlohmann::json::array();
  for (const equalizers::PhysicalParam& row : rows)
    json.push_back({{"name", row.name},
                    {"normalized", row.normalized},
                    {"value", row.value},
                    {"unit", row.unit},
                    {"meaning", row.meaning}});
  return json;
}

// The eye report's signal-integrity figures: the unit's channel (skipped, saying why, when a
// Touchstone dataset comes without --channel) and the bathtubs of the raw and equalized window.
plots::SiPlots EyeReportSiPlots(const Dataset& dataset, const ReportFlags& flags, const eye::EyeOptions& options,
                                std::span<const float> raw, std::span<const float> equalized) {
  const std::optional<fs::path> channel = ChannelFlag(flags.channel);
  plots::SiPlots plots{
      .source = dataset.dir(),
      .command = "eqbench eye-report",
      .heading = fmt::format("Eye report of unit {}, window at sample {}", flags.unit, flags.offset),
      .channels = {},
      .skipped = {},
      .bathtub = plots::BathtubPlot{.title = fmt::format("unit {}, window at sample {}", flags.unit, flags.offset),
                                    .curves = {{"raw", {raw.begin(), raw.end()}},
                                               {flags.eq + " (grid best)", {equalized.begin(), equalized.end()}}},
                                    .options = options}};
  try {
    plots.channels.push_back(plots::UnitChannelPlotOf(dataset, flags.unit, channel));
  } catch (const InputError& error) {
    if (channel) throw;  // the file given is not the unit's
    plots.skipped.push_back({fmt::format("channel_unit{}", flags.unit), error.what()});
  }
  return plots;
}

// The eye of one raw window and of the same window equalized with the best coarse-grid point.
void EyeReport(const ReportFlags& flags) {
  const Dataset dataset = Dataset::Load(flags.data);
  const std::span<const float> window = dataset.Window(flags.unit, flags.offset);
  const eye::EyeOptions options = EyeTiming(dataset.manifest().dt_ps, dataset.manifest().ui_ps);
  auto equalizer = MakeEqualizerFromFlags(flags.eq, "physical", {options.dt_ps, "the dataset's dt_ps"}, options.ui_ps);
  eye::EyeAnalyzer analyzer(options);
  if (flags.levels < 2 || std::pow(flags.levels, equalizer->num_params()) > 1e6)
    throw InputError("--levels", fmt::format("{} levels per parameter is outside 2..{}", flags.levels,
                                             static_cast<int>(std::pow(1e6, 1.0 / equalizer->num_params()))));
  const equalizers::GridSearchResult best = equalizers::CoarseGridSearch(*equalizer, window, flags.levels, analyzer);
  std::vector<float> equalized(window.size());
  equalizer->Apply(window, best.params, equalized);
  const eye::EyeResult raw = analyzer.Analyze(window);
  const eye::EyeResult eq = analyzer.Analyze(equalized);
  const std::vector<equalizers::PhysicalParam> physical = equalizers::PhysicalParams(
      flags.eq, window, best.params, equalizers::DfeOptions{.dt_ps = options.dt_ps, .ui_ps = options.ui_ps},
      equalizers::CtleOptions{.dt_ps = options.dt_ps});
  const plots::SiPlots si_plots = EyeReportSiPlots(dataset, flags, options, window, equalized);

  std::error_code ec;
  fs::create_directories(flags.out, ec);
  if (ec) throw InputError(flags.out, "cannot create folder: " + ec.message());
  nlohmann::json report = ComparisonJson(raw, eq);
  report["dataset"] = flags.data;
  report["dataset_checksum"] = dataset.manifest().Checksum();
  report["unit"] = flags.unit;
  report["offset"] = flags.offset;
  report["equalizer"] = flags.eq;
  report["params"] = best.params;
  report["param_names"] = equalizer->param_names();
  report["params_physical"] = PhysicalParamsJson(physical);
  // The DFE taps that would cancel the channel's own post-cursors (h_i / 2, docs/physics.md §5.1),
  // beside the ones the grid found: before any CTLE, so for the DFE alone.
  std::vector<double> zero_forcing_mv;
  if (!si_plots.channels.empty() && flags.eq == "dfe4") {
    const plots::UnitChannelPlot& unit = si_plots.channels.front();
    const PulseResponse pulse = SimulatePulseResponse(unit.channel, unit.swing_v, unit.ui_ps);
    for (int i = 1; i <= 4; ++i) zero_forcing_mv.push_back(0.5e3 * pulse.Cursor(i));
    report["zero_forcing_taps_mv"] = zero_forcing_mv;
  }
  report["search"] = {{"method", "coarse grid"}, {"levels", flags.levels}, {"evaluations", best.evaluations}};
  const fs::path json_path = fs::path(flags.out) / "eye_report.json";
  const fs::path png_path = fs::path(flags.out) / "eye_report.png";
  WriteFileAtomically(json_path, report.dump(2) + "\n");
  const plots::EyePanel panels[] = {{fmt::format("raw: unit {}, offset {}", flags.unit, flags.offset), window},
                                    {PhysicalSummary(flags.eq, best.params, physical), equalized}};
  plots::WriteEyePng(png_path, panels, options);
  PrintComparison(report);
  PrintPhysicalParams(physical);
  if (!zero_forcing_mv.empty())
    fmt::print("zero-forcing    {:.2f} mV: the taps that cancel the unit's pulse cursors h1..h4 (h_i / 2)\n",
               fmt::join(zero_forcing_mv, ", "));
  fmt::print("wrote {} and {}\n", json_path.string(), png_path.string());
  WriteAndListSiPlots(si_plots, flags.out, stdout);
}

}  // namespace

void AddEyeCommands(CLI::App& app) {
  auto* eye_cmd = app.add_subcommand("eye", "The true eye of a waveform (.npy or .csv)");
  auto file = std::make_shared<std::string>();
  auto eye_flags = std::make_shared<EyeFlags>();
  auto json = std::make_shared<bool>(false);
  auto png = std::make_shared<std::string>();
  eye_cmd->add_option("FILE", *file, "Waveform: .npy or CSV (below)")->required();
  AddEyeFlags(eye_cmd, *eye_flags);
  eye_cmd->add_flag("--json", *json, "Print one JSON object");
  eye_cmd->add_option("--png", *png, "Also draw the eye into this PNG");
  eye_cmd->callback([=] { Eye(*file, *eye_flags, *json, *png); });

  auto* equalize = app.add_subcommand("equalize", "Equalize a waveform and compare its eye with the raw one");
  auto eq_flags = std::make_shared<EqualizeFlags>();
  auto out = std::make_shared<std::string>();
  equalize->add_option("FILE", *file, "Waveform: .npy or CSV (below)")->required();
  equalize->add_option("--eq", eq_flags->eq, "Equalizer: dfe4 or ctle-dfe4")->required();
  equalize->add_option("--params", eq_flags->params, "Normalized parameters p1,...,pd in [0,1]")->required();
  equalize->add_option("--out", *out, "Equalized waveform: .npy, or .csv/.txt (a CSV with the header time_ps,v_V)")
      ->required();
  equalize->add_option("--dfe-mode", eq_flags->dfe_mode, "physical (symbol-spaced) or paper (literal formula)")
      ->default_val("physical");
  AddEyeFlags(equalize, *eye_flags);
  equalize->add_flag("--json", *json, "Print one JSON object");
  equalize->callback([=] { Equalize(*file, *eye_flags, *eq_flags, *out, *json); });

  auto* report = app.add_subcommand("eye-report", "Eye of a dataset window, raw and equalized at the best grid point");
  auto flags = std::make_shared<ReportFlags>();
  report->add_option("DATA", flags->data, "Dataset folder")->required();
  report->add_option("--unit", flags->unit, "Unit (1-based)")->default_val(1);
  report->add_option("--offset", flags->offset, "First sample of the window")->default_val(0);
  report->add_option("--eq", flags->eq, "Equalizer: dfe4 or ctle-dfe4")->default_val("dfe4");
  report->add_option("--levels", flags->levels, "Grid levels per parameter")->default_val(5);
  report
      ->add_option(
          "--out", flags->out,
          "Folder for eye_report.json, eye_report.png and the signal-integrity figures (bathtub, channel_unitN)")
      ->required();
  report->add_option("--channel", flags->channel,
                     "The Touchstone file the dataset was generated on (its channel figure)");
  report->callback([=] { EyeReport(*flags); });
}

}  // namespace eqbench::cli
