// eqbench encoder sweep: ib encoders trained over beta (at one latent dimension) and over the latent
// dimension (at one beta), each measured on held-out units as Table III measures its encoders, with
// the information plane and the latent-dimension figure (docs/latent.md, "Sweeps over beta and l").
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "encoder_commands.hpp"
#include "encoder_metrics.hpp"
#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/latent/latent_model.hpp"
#include "eqbench/plots/latent_plots.hpp"
#include "latent_units.hpp"

namespace eqbench::cli {

namespace {

namespace fs = std::filesystem;

struct SweepArguments {
  std::string data;
  std::string out;
  std::string units = "1-6";
  std::string test_units = "7-8";
  std::string input{latent::InputTransformName(latent::EncoderConfig{}.input)};
  std::vector<double> betas = {0.001, 0.01, 0.1, 1.0};           // the information plane, at latent_dim
  std::vector<std::size_t> latent_dims = {2, 4, 8, 11, 16, 20};  // the dimension figure, at beta
  latent::WindowSetOptions windows;
  latent::EncoderConfig config;  // beta and latent_dim: the fixed value of the other sweep
  EncoderMetricsOptions metrics;
};

// Seconds of this process's CPU time (training and measuring run on one thread).
double CpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string Cell(double x, int digits) { return std::isfinite(x) ? fmt::format("{:.{}f}", x, digits) : "-"; }
nlohmann::json Number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

struct SweepResult {
  plots::SweepPoint point;
  EncoderMetrics metrics;
  std::string model;
  bool reused = false;
  bool diverged = false;
  double train_cpu_s = 0.0, train_wall_s = 0.0, measure_cpu_s = 0.0, measure_wall_s = 0.0;
};

// Trains the encoder of (beta, l) into OUT/models, or reuses the file a sweep with the same settings
// left there, and measures it on the held-out units.
SweepResult TrainAndMeasure(const SweepArguments& args, const Dataset& dataset, double beta, std::size_t latent_dim) {
  latent::EncoderConfig config = args.config;
  config.beta = beta;
  config.latent_dim = latent_dim;
  SweepResult result;
  const fs::path file = fs::path(args.out) / "models" / fmt::format("ib-beta{}-l{}.model", beta, latent_dim);
  result.model = file.string();
  if (fs::exists(file)) {
    try {
      result.reused = latent::TrainedWith(latent::ReadModelHeader(file), dataset, args.windows, config);
    } catch (const InputError&) {
      result.reused = false;  // a damaged file is trained again
    }
  }
  const double cpu0 = CpuSeconds();
  const auto wall0 = std::chrono::steady_clock::now();
  if (!result.reused) {
    fs::create_directories(file.parent_path());
    latent::TrainOnDataset(dataset, args.windows, config).model.Save(file);
  }
  result.train_cpu_s = CpuSeconds() - cpu0;
  result.train_wall_s = SecondsSince(wall0);
  const latent::LatentModel model = latent::LatentModel::Load(file);
  result.diverged = model.header().diverged_at_epoch.has_value();
  const double cpu1 = CpuSeconds();
  const auto wall1 = std::chrono::steady_clock::now();
  result.metrics = MeasureEncoder(model, dataset, args.metrics);
  result.measure_cpu_s = CpuSeconds() - cpu1;
  result.measure_wall_s = SecondsSince(wall1);
  const EncoderMetrics& m = result.metrics;
  result.point = {.beta = beta,
                  .latent_dim = latent_dim,
                  .mi_zy_lower_bits = m.mi_zy_lower_bits,
                  .mi_zd_upper_bits = m.mi_zd_upper_bits,
                  .silhouette = m.silhouette,
                  .accuracy = m.accuracy,
                  .fidelity = m.fidelity_spearman};
  return result;
}

void Sweep(SweepArguments args) {
  const Dataset dataset = Dataset::Load(args.data);
  args.windows.units = ParseUnitList(args.units, "--units", dataset.unit_count());
  args.metrics.units = ParseUnitList(args.test_units, "--test-units", dataset.unit_count());
  for (int unit : args.metrics.units)
    if (std::find(args.windows.units.begin(), args.windows.units.end(), unit) != args.windows.units.end())
      throw InputError("--test-units", fmt::format("unit {} is also a training unit", unit));
  const std::optional<latent::InputTransform> input = latent::InputTransformFromName(args.input);
  if (!input)
    throw InputError("--input",
                     fmt::format("'{}' is not one of {}", args.input, fmt::join(latent::InputTransformNames(), ", ")));
  args.config.input = *input;
  args.config.input_length = args.windows.length;
  args.config.hidden2 = std::max<std::size_t>(1, args.config.hidden1 / 2);
  args.windows.seed = args.config.seed;
  if (args.betas.empty() && args.latent_dims.empty()) throw InputError("--betas", "nothing to sweep");
  for (double beta : args.betas)
    if (!(beta >= 0.0) || !std::isfinite(beta)) throw InputError("--betas", fmt::format("{} is not a beta >= 0", beta));
  std::string error;
  for (std::size_t l : args.latent_dims) {
    latent::EncoderConfig probe = args.config;
    probe.latent_dim = l;
    if (!probe.IsValid(&error)) throw InputError("--latent-dims", error);
  }
  // The fields the flags of `encoder sweep` set.
  constexpr FieldFlag kFlags[] = {{"latent_dim", "--latent-dim"},
                                  {"beta", "--beta"},
                                  {"epochs", "--epochs"},
                                  {"hidden1", "--hidden"},
                                  {"units", "--units"},
                                  {"windows_per_unit", "--train-windows-per-unit"},
                                  {"equalized_per_window", "--train-equalized-per-window"}};
  if (!args.config.IsValid(&error)) throw FieldError(error, kFlags, "encoder sweep");
  if (!args.windows.IsValid(&error)) throw FieldError(error, kFlags, "encoder sweep");
  CheckMetricsOptions(args.metrics);
  latent::SetTorchThreads(args.config.threads);

  // Each (beta, l) once: the two sweeps meet at (config.beta, config.latent_dim).
  std::vector<std::pair<double, std::size_t>> settings;
  std::set<std::pair<double, std::size_t>> seen;
  for (double beta : args.betas)
    if (seen.emplace(beta, args.config.latent_dim).second) settings.emplace_back(beta, args.config.latent_dim);
  for (std::size_t l : args.latent_dims)
    if (seen.emplace(args.config.beta, l).second) settings.emplace_back(args.config.beta, l);

  std::vector<SweepResult> results;
  for (const auto& [beta, l] : settings) {
    fmt::print("ib encoder beta = {}, l = {} ({}/{}) ... ", beta, l, results.size() + 1, settings.size());
    std::fflush(stdout);
    results.push_back(TrainAndMeasure(args, dataset, beta, l));
    const SweepResult& r = results.back();
    fmt::print("{}, silhouette {}, accuracy {}, I(Z;Y) >= {}, I(Z;D_o) <= {} bits, fidelity {}\n",
               r.reused ? "reused" : fmt::format("trained in {:.0f} s CPU", r.train_cpu_s),
               Cell(r.metrics.silhouette, 3), Cell(r.metrics.accuracy, 3), Cell(r.metrics.mi_zy_lower_bits, 3),
               Cell(r.metrics.mi_zd_upper_bits, 3), Cell(r.metrics.fidelity_spearman, 2));
    std::fflush(stdout);
  }

  const fs::path out(args.out);
  nlohmann::json json = {{"data", args.data},
                         {"training_units", args.windows.units},
                         {"test_units", args.metrics.units},
                         {"windows_per_unit", args.windows.windows_per_unit},
                         {"equalized_per_window", args.windows.equalized_per_window},
                         {"epochs", args.config.epochs},
                         {"input", args.input},
                         {"lambda_area", args.config.lambda_area},
                         {"seed", args.config.seed},
                         {"plane_latent_dim", args.config.latent_dim},
                         {"dimension_beta", args.config.beta},
                         {"encoders", nlohmann::json::array()}};
  std::string md = fmt::format(
      "# ib encoders over beta and the latent dimension\n\nDataset `{}`; trained on units {} ({} raw windows per unit "
      "plus {} equalized copy each, {} epochs, input {}, seed {}); measured on the held-out units {} as Table III "
      "measures its encoders (docs/latent.md, \"Encoder metrics\"). The information plane holds the encoders at l = "
      "{}, "
      "the dimension figure those at beta = {}.\n\n| beta | l | silhouette | accuracy | I(Z;Y) ≥ bits | I(Z;D_o) ≤ "
      "bits "
      "| fidelity ρ | training CPU s | measuring CPU s | note |\n|---|---|---|---|---|---|---|---|---|---|\n",
      args.data, fmt::join(args.windows.units, ", "), args.windows.windows_per_unit, args.windows.equalized_per_window,
      args.config.epochs, args.input, args.config.seed, fmt::join(args.metrics.units, ", "), args.config.latent_dim,
      args.config.beta);
  std::vector<plots::SweepPoint> points;
  double cpu_total = 0.0;
  for (const SweepResult& r : results) {
    const EncoderMetrics& m = r.metrics;
    cpu_total += r.train_cpu_s + r.measure_cpu_s;
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {:.0f} | {} |\n", r.point.beta, r.point.latent_dim,
                      Cell(m.silhouette, 3), Cell(m.accuracy, 3), Cell(m.mi_zy_lower_bits, 3),
                      Cell(m.mi_zd_upper_bits, 3), Cell(m.fidelity_spearman, 2),
                      r.reused ? std::string("reused") : fmt::format("{:.0f}", r.train_cpu_s), r.measure_cpu_s,
                      r.diverged ? "diverged" : "");
    nlohmann::json j = m.ToJson();
    j["beta"] = r.point.beta;
    j["latent_dim"] = r.point.latent_dim;
    j["model"] = r.model;
    j["reused"] = r.reused;
    j["diverged"] = r.diverged;
    j["train_cpu_s"] = r.reused ? nlohmann::json(nullptr) : Number(r.train_cpu_s);
    j["train_wall_s"] = r.reused ? nlohmann::json(nullptr) : Number(r.train_wall_s);
    j["measure_cpu_s"] = r.measure_cpu_s;
    j["measure_wall_s"] = r.measure_wall_s;
    json["encoders"].push_back(j);
    points.push_back(r.point);
  }
  md += fmt::format("\nCPU time of this invocation's training and measuring: {:.0f} s.\n", cpu_total);
  json["cpu_s"] = cpu_total;
  const plots::ReportPlots figures = plots::WriteEncoderSweepPlots(
      points, args.config.latent_dim, args.config.beta,
      {.file = out / "sweep.json", .command = "eqbench encoder sweep", .heading = "ib encoder sweep"}, out / "plots");
  md += "\n" + figures.markdown;
  WriteFileAtomically(out / "sweep.json", json.dump(2) + "\n");
  WriteFileAtomically(out / "sweep.md", md);
  fmt::print("wrote {}, {} and {} ({} figure(s) drawn, {} skipped)\n", (out / "sweep.md").string(),
             (out / "sweep.json").string(), figures.index.string(), figures.plots.size(), figures.skipped.size());
}

}  // namespace

void AddEncoderSweepCommand(CLI::App& encoder) {
  auto* sweep = encoder.add_subcommand(
      "sweep",
      "Train ib encoders over beta and over the latent dimension, measure each on held-out units, and draw "
      "the information plane and the figure against l (OUT/sweep.md, OUT/plots)");
  auto args = std::make_shared<SweepArguments>();
  latent::EncoderConfig& c = args->config;
  latent::WindowSetOptions& w = args->windows;
  sweep->add_option("--data", args->data, "Dataset folder")->required();
  sweep->add_option("--out", args->out, "Folder for the models, sweep.md, sweep.json and plots/")->required();
  sweep->add_option("--units", args->units, "Training units")->default_val("1-6");
  sweep->add_option("--test-units", args->test_units, "Held-out units the encoders are measured on")
      ->default_val("7-8");
  sweep->add_option("--betas", args->betas, "The information plane's betas, at --latent-dim")
      ->delimiter(',')
      ->default_str("0.001,0.01,0.1,1");
  sweep->add_option("--latent-dims", args->latent_dims, "The latent dimensions, at --beta")
      ->delimiter(',')
      ->default_str("2,4,8,11,16,20");
  sweep->add_option("--beta", c.beta, "beta of the latent-dimension sweep")->default_val(0.01);
  sweep->add_option("--latent-dim", c.latent_dim, "l of the beta sweep")->default_val(11);
  sweep->add_option("--train-windows-per-unit", w.windows_per_unit, "Raw training windows per unit")->default_val(150);
  sweep->add_option("--train-equalized-per-window", w.equalized_per_window, "Equalized training copies per raw window")
      ->default_val(1);
  sweep->add_option("--epochs", c.epochs, "Training epochs")->default_val(8);
  sweep->add_option("--input", args->input, "raw, sorted or envelopes (docs/latent.md, \"Input\")")
      ->default_val(args->input);
  sweep->add_option("--lambda-area", c.lambda_area, "Weight of the eye-area head (0: none)")
      ->default_val(c.lambda_area);
  sweep->add_option("--hidden", c.hidden1, "Width of the first hidden layer (the second is half of it)")
      ->default_val(512);
  sweep->add_option("--train-seed", c.seed, "Seed of the weights, batches, dropout, copies and projections")
      ->default_val(1);
  AddMetricsOptions(sweep, args->metrics);
  sweep->callback([args] { Sweep(*args); });
}

}  // namespace eqbench::cli
