// eqbench encoder train | eqbench latent: training the latent proxy's encoder and asking it about
// one waveform (docs/latent.md).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "encoder_commands.hpp"
#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/dataset.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/waveform_io.hpp"
#include "eqbench/latent/geometry.hpp"
#include "eqbench/latent/latent_model.hpp"
#include "latent_units.hpp"
#include "progress.hpp"

namespace eqbench::cli {

namespace fs = std::filesystem;

namespace {

// The predicted validity above which `eqbench latent` calls a waveform valid.
constexpr double kValidThreshold = 0.5;

struct TrainArguments {
  std::string data;
  std::string out;
  std::string units = "1-6";
  std::string kind = "ib";
  std::string input{latent::InputTransformName(latent::EncoderConfig{}.input)};
  latent::WindowSetOptions windows;
  latent::EncoderConfig config;
  bool no_spectral_norm = false;
};

fs::path MetricsPath(const fs::path& model) { return fs::path(model.string() + ".metrics.csv"); }

std::string MetricsCsv(const std::vector<latent::EpochMetrics>& epochs) {
  std::string csv = fmt::format("{}\n", fmt::join(latent::EpochMetrics::CsvColumns(), ","));
  for (const latent::EpochMetrics& m : epochs) {
    std::vector<std::string> cells;
    for (double v : m.CsvValues()) cells.push_back(std::isfinite(v) ? fmt::format("{:.9g}", v) : "nan");
    csv += fmt::format("{}\n", fmt::join(cells, ","));
  }
  return csv;
}

void Train(TrainArguments args) {
  const Dataset dataset = Dataset::Load(args.data);
  args.windows.units = ParseUnitList(args.units, "--units", dataset.unit_count());
  args.config.input_length = args.windows.length;
  args.config.hidden2 = std::max<std::size_t>(1, args.config.hidden1 / 2);
  args.config.spectral_norm = !args.no_spectral_norm;
  const std::optional<latent::EncoderKind> kind = latent::KindFromName(args.kind);
  if (!kind)
    throw InputError("--kind", fmt::format("'{}' is not one of {}", args.kind, fmt::join(latent::KindNames(), ", ")));
  args.config.kind = *kind;
  const std::optional<latent::InputTransform> input = latent::InputTransformFromName(args.input);
  if (!input)
    throw InputError("--input",
                     fmt::format("'{}' is not one of {}", args.input, fmt::join(latent::InputTransformNames(), ", ")));
  args.config.input = *input;
  args.windows.seed = args.config.seed;
  // The fields the flags of `encoder train` set.
  constexpr FieldFlag kFlags[] = {{"latent_dim", "--latent-dim"},
                                  {"beta", "--beta"},
                                  {"dropout", "--dropout"},
                                  {"learning_rate", "--lr"},
                                  {"batch_size", "--batch"},
                                  {"epochs", "--epochs"},
                                  {"threads", "--threads"},
                                  {"hidden1", "--hidden"},
                                  {"input_length", "--length"},
                                  {"units", "--units"},
                                  {"windows_per_unit", "--windows-per-unit"},
                                  {"length", "--length"},
                                  {"equalized_per_window", "--equalized-per-window"},
                                  {"validation_fraction", "--validation-fraction"}};
  std::string error;
  if (!args.config.IsValid(&error)) throw FieldError(error, kFlags, "encoder train");
  if (!args.windows.IsValid(&error)) throw FieldError(error, kFlags, "encoder train");
  if (fs::is_directory(args.out)) throw InputError("--out", fmt::format("{} is a folder, not a model file", args.out));

  const fs::path metrics_file = MetricsPath(args.out);
  std::vector<latent::EpochMetrics> epochs;
  std::unique_ptr<Progress> bar;
  latent::TrainingCallbacks callbacks;
  callbacks.batch_done = [&](int epoch, std::size_t batch, std::size_t batches) {
    if (!bar) bar = std::make_unique<Progress>(fmt::format("epoch {}/{}", epoch, args.config.epochs), batches);
    bar->Update(batch);
  };
  callbacks.epoch_done = [&](const latent::EpochMetrics& m) {
    if (bar) bar->Finish();
    bar.reset();
    epochs.push_back(m);
    WriteFileAtomically(metrics_file, MetricsCsv(epochs));  // a crash keeps the epochs done
    if (m.diverged) return;
    fmt::print("epoch {}/{}: loss {:.4f} (bce {:.4f}, kl {:.3f}, rec {:.4f}{}), validation accuracy {}, {:.1f} s\n",
               m.epoch, args.config.epochs, m.loss, m.bce, m.kl, m.reconstruction,
               args.config.kind == latent::EncoderKind::kCae ? fmt::format(", contractive {:.4f}", m.contractive) : "",
               std::isfinite(m.validation_accuracy) ? fmt::format("{:.3f}", m.validation_accuracy) : "-", m.seconds);
    std::fflush(stdout);
  };
  std::size_t valid_training_windows = 0;
  const auto windows_ready = [&](const latent::TrainingWindows& windows) {
    valid_training_windows = static_cast<std::size_t>(
        std::lround(windows.train.valid_fraction() * static_cast<double>(windows.train.count())));
    fmt::print("{} training windows ({:.1f}% valid), {} validation windows ({:.1f}% valid), units {}\n",
               windows.train.count(), 100.0 * windows.train.valid_fraction(), windows.validation.count(),
               100.0 * windows.validation.valid_fraction(), fmt::join(args.windows.units, ","));
    std::fflush(stdout);
  };
  const latent::TrainingOutcome outcome =
      latent::TrainOnDataset(dataset, args.windows, args.config, callbacks, windows_ready);
  outcome.model.Save(args.out);
  const latent::ModelHeader& header = outcome.model.header();
  fmt::print("wrote {} ({} encoder, l = {}, {} epochs; anchor from {} valid training windows) and {}\n", args.out,
             args.kind, args.config.latent_dim, header.epochs_completed, valid_training_windows, metrics_file.string());
  if (outcome.diverged) {
    fmt::print(stderr, "eqbench: error: training stopped in epoch {}: the loss is not finite; {} holds {}\n",
               *header.diverged_at_epoch, args.out,
               header.epochs_completed > 0 ? fmt::format("epoch {}'s weights", header.epochs_completed)
                                           : std::string("the initial weights"));
    throw ExitStatus{1};
  }
}

void AskLatent(const std::string& file, const std::string& model_file, std::size_t mc_samples, std::uint64_t seed,
               bool json) {
  const latent::LatentModel model = latent::LatentModel::Load(model_file);
  const Waveform wave = ReadWaveform(file);
  if (wave.samples_v.size() != model.input_length())
    throw InputError(
        file, fmt::format("{} samples, the model takes windows of {}", wave.samples_v.size(), model.input_length()));
  if (wave.dt_ps && std::abs(*wave.dt_ps - model.header().dataset.dt_ps) > 1e-6 * model.header().dataset.dt_ps)
    throw InputError(file, fmt::format("sampled every {} ps, the model's windows every {} ps", *wave.dt_ps,
                                       model.header().dataset.dt_ps));
  latent::SetTorchThreads(1);
  const latent::McStats stats = latent::McDropout(model, mc_samples, seed).Encode(wave.samples_v, true);
  const latent::AnchorDistance distance(model.header().geometry);
  const float validity = model.PredictValidity(model.Encode(wave.samples_v)).front();
  nlohmann::json distances = nlohmann::json::object();
  for (const std::string& name : latent::DistanceNames())
    distances[name] = distance(*latent::DistanceFromName(name), stats.mean, stats.samples);
  if (json) {
    const nlohmann::json out = {{"file", file},
                                {"model", model_file},
                                {"kind", latent::KindName(model.config().kind)},
                                {"mc_samples", mc_samples},
                                {"latent_mean", stats.mean},
                                {"latent_spread", stats.spread},
                                {"sigma_unc", stats.sigma_unc.front()},
                                {"distance_to_anchor", distances},
                                {"predicted_validity", validity},
                                {"valid", validity >= kValidThreshold}};
    fmt::print("{}\n", out.dump(2));
    return;
  }
  fmt::print("latent mean     [{:.4f}]\nlatent spread   [{:.4f}]\nsigma_unc       {:.5f}  ({} MC-dropout passes)\n",
             fmt::join(stats.mean, ", "), fmt::join(stats.spread, ", "), stats.sigma_unc.front(), mc_samples);
  fmt::print("distance to the anchor:");
  for (const auto& [name, value] : distances.items()) fmt::print(" {} {:.5f}", name, value.get<double>());
  fmt::print("\npredicted validity {:.3f}: {}\n", validity, validity >= kValidThreshold ? "valid" : "invalid");
}

}  // namespace

void AddLatentCommands(CLI::App& app) {
  CLI::App* encoder = app.add_subcommand("encoder", "Train the latent proxy's encoder");
  encoder->require_subcommand(1);
  auto* train = encoder->add_subcommand("train", "Train an encoder on a dataset's units and write the model file");
  auto args = std::make_shared<TrainArguments>();
  latent::EncoderConfig& c = args->config;
  latent::WindowSetOptions& w = args->windows;
  train->add_option("--data", args->data, "Dataset folder")->required();
  train->add_option("--out", args->out, "Model file to write (its metrics go to MODEL.metrics.csv)")->required();
  train->add_option("--units", args->units, "Training units, e.g. 1-6 or 1,2,5")->default_val("1-6");
  train->add_option("--windows-per-unit", w.windows_per_unit, "Raw windows per unit, evenly spaced")->default_val(500);
  train
      ->add_option("--equalized-per-window", w.equalized_per_window,
                   "Copies of each raw window equalized with random parameters (dfe4, ctle-dfe4 in turn)")
      ->default_val(1);
  train->add_option("--validation-fraction", w.validation_fraction, "Tail of each record held out for validation")
      ->default_val(0.1);
  train->add_option("--length", w.length, "Window length in samples")->default_val(kWindowSamples);
  train->add_option("--epochs", c.epochs, "Training epochs (the paper: 200)")->default_val(c.epochs);
  train->add_option("--latent-dim", c.latent_dim, "Latent dimension l")->default_val(11);
  train->add_option("--beta", c.beta, "Weight of the KL term (ib)")->default_val(0.01);
  train->add_option("--kind", args->kind, "Encoder kind: ib, ae, ae-cls, cae")->default_val("ib");
  train
      ->add_option("--input", args->input,
                   "What the encoder sees: raw (the samples, as the paper), sorted "
                   "(the amplitude quantiles) or envelopes (the eye's column bounds)")
      ->default_val(args->input);
  train->add_option("--lambda-area", c.lambda_area, "Weight of the eye-area regression head (0: none)")
      ->default_val(c.lambda_area);
  train->add_option("--seed", c.seed, "Seed of the weights, batches, dropout, copies and projections")->default_val(1);
  train->add_option("--lr", c.learning_rate, "Adam learning rate")->default_val(1e-3);
  train->add_option("--batch", c.batch_size, "Batch size")->default_val(256);
  train->add_option("--dropout", c.dropout, "Dropout on the encoder's hidden layers")->default_val(0.1);
  train->add_option("--hidden", c.hidden1, "Width of the first hidden layer (the second is half of it)")
      ->default_val(512);
  train->add_flag("--no-spectral-norm", args->no_spectral_norm, "Train without spectral normalization");
  train->add_option("--threads", c.threads, "LibTorch threads (results depend on it)")->default_val(1);
  train->callback([args] { Train(*args); });
  AddEncoderCommands(*encoder);

  auto* ask = app.add_subcommand("latent",
                                 "The latent proxy's view of one waveform: mean, spread, sigma_unc, "
                                 "distance to the anchor, predicted validity");
  auto file = std::make_shared<std::string>();
  auto model = std::make_shared<std::string>();
  auto samples = std::make_shared<std::size_t>(100);
  auto seed = std::make_shared<std::uint64_t>(1);
  auto json = std::make_shared<bool>(false);
  ask->add_option("FILE", *file, "Waveform (.npy or .csv) of the model's window length")->required();
  ask->add_option("--model", *model, "Model file (eqbench encoder train)")->required();
  ask->add_option("--mc-samples", *samples, "MC-dropout passes M")->default_val(100);
  ask->add_option("--seed", *seed, "Seed of the dropout masks")->default_val(1);
  ask->add_flag("--json", *json, "Print one JSON object");
  ask->callback([=] {
    CheckMcSamples(*samples);
    AskLatent(*file, *model, *samples, *seed, *json);
  });
}

}  // namespace eqbench::cli
