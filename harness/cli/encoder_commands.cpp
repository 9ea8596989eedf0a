// eqbench encoder evaluate | eqbench encoder table: an encoder's figures on held-out units, and
// the paper's Table III for a run whose objectives are latent proxies (docs/latent.md).
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "encoder_commands.hpp"
#include "encoder_metrics.hpp"
#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/experiments/run_matrix.hpp"
#include "eqbench/experiments/stored_experiment.hpp"
#include "eqbench/latent/latent_model.hpp"
#include "eqbench/plots/latent_plots.hpp"
#include "eqbench/runner/runner.hpp"
#include "eqbench/stats/descriptive.hpp"
#include "eqbench/store/store.hpp"
#include "latent_units.hpp"

namespace eqbench::cli {

namespace {

namespace fs = std::filesystem;

constexpr double kWorstAlpha = 0.1;  // Worst-10%: the lower-tail CVaR
// A proxy whose pooled rank correlation with the true eye is below this is flagged in Table III:
// with rho = 0.3 the proxy explains under a tenth of the eye's rank variance.
constexpr double kTracksTheEye = 0.3;

// The paper's Table III (CTLE + 4-tap DFE) and its text's accuracy and mutual information for
// the IB and standard autoencoders: printed only as the reference beside our figures.
struct PaperRow {
  const char* kind;
  const char* label;
  double mean, worst10, silhouette, recon;
  double accuracy, mi_zy, mi_zd;  // NaN where the paper gives none
};
constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
constexpr PaperRow kPaperTable3[] = {
    {"ib", "IB Variational", 41.5, 38.2, 0.72, 0.0234, 0.942, 0.847, 3.245},
    {"ae", "Standard AE", 39.1, 33.6, 0.58, 0.0189, 0.893, 0.712, 4.567},
    {"ae-cls", "AE + Classification", 40.3, 35.8, 0.65, 0.0212, kNone, kNone, kNone},
    {"cae", "Contractive AE", 39.8, 34.2, 0.61, 0.0198, kNone, kNone, kNone},
};

std::string Cell(double x, int digits) { return std::isfinite(x) ? fmt::format("{:.{}f}", x, digits) : "-"; }

void Evaluate(const std::string& model_file, const std::string& data, const std::string& units,
              EncoderMetricsOptions options, bool json) {
  const Dataset dataset = Dataset::Load(data);
  options.units = ParseUnitList(units, "--units", dataset.unit_count());
  latent::ModelExpectations expected;
  expected.dataset_checksum = dataset.manifest().Checksum();
  const latent::LatentModel model = latent::LatentModel::Load(model_file, expected);
  latent::SetTorchThreads(1);
  const EncoderMetrics m = MeasureEncoder(model, dataset, options);
  if (json) {
    fmt::print("{}\n", m.ToJson().dump(2));
    return;
  }
  fmt::print("{} encoder on units {}: {} windows ({:.1f}% valid)\n", m.kind, units, m.windows,
             100.0 * m.valid_fraction);
  fmt::print("silhouette {}  reconstruction MSE {}  accuracy {}\nI(Z;Y) >= {} bits  I(Z;D_o) <= {} bits\n",
             Cell(m.silhouette, 3), Cell(m.reconstruction_mse, 4), Cell(m.accuracy, 3), Cell(m.mi_zy_lower_bits, 3),
             Cell(m.mi_zd_upper_bits, 3));
  fmt::print(
      "fidelity: Spearman {} over {} (window, parameter) pairs ({:.0f}% of them close the eye), {} within windows\n",
      Cell(m.fidelity_spearman, 3), m.fidelity_pairs, 100.0 * m.fidelity_closed_fraction,
      Cell(m.fidelity_spearman_within, 3));
}

// One row of Table III: a latent objective's encoder figures and the downstream results of the
// trials that optimized it.
struct TableRow {
  std::string objective;
  EncoderMetrics metrics;
  plots::LatentCloud cloud;  // its held-out latents, for the projection figure
  std::size_t trials = 0;
  std::size_t windows = 0;
  double mean = 0.0;
  double worst10 = 0.0;
};

void Table(const std::string& dir, EncoderMetricsOptions options, bool json) {
  const store::Store store = store::Store::Open(runner::StorePath(dir), store::OpenMode::kReadOnly);
  const std::optional<store::RunRecord> run = store.Run();
  if (!run) throw InputError(dir, "holds no run yet");
  const experiments::Experiment experiment = experiments::StoredExperiment(*run, store.Sessions());
  const std::vector<experiments::RunCell> cells = experiments::BuildRunMatrix(experiment);
  std::map<std::string, store::TrialRecord> trials;
  for (store::TrialRecord& t : store.Trials()) trials.emplace(t.run_id, std::move(t));
  if (experiment.splits.size() != 1) throw InputError(dir, "Table III reads runs with one split");
  const experiments::DataSplit& split = experiment.splits.front();
  options.units = split.test_units;
  const Dataset dataset =
      Dataset::Load(experiment.dataset.generated() ? fs::path(dir) / "dataset" : experiment.dataset.path);
  latent::SetTorchThreads(1);

  std::vector<TableRow> rows;
  for (const std::string& objective : experiment.objectives) {
    const experiments::LatentModelRef* ref = experiment.latent.Find(objective);
    if (ref == nullptr) continue;
    const fs::path file = ref->trained_by_run() ? ref->TrainedFile(dir, split.label) : ref->path;
    TableRow row;
    row.objective = objective;
    const latent::LatentModel model = latent::LatentModel::Load(file);
    HeldOutLatents latents;
    row.metrics = MeasureEncoder(model, dataset, options, &latents);
    const std::size_t colon = objective.find(':');
    row.cloud = {.name = colon == std::string::npos ? objective : objective.substr(colon + 1),
                 .dim = model.latent_dim(),
                 .means = std::move(latents.means),
                 .valid = std::move(latents.valid),
                 .anchor = model.header().geometry.anchor};
    std::vector<double> improvements;
    for (const experiments::RunCell& cell : cells) {
      const auto t = trials.find(cell.run_id);
      if (cell.objective != objective || t == trials.end() || t->second.status != store::TrialStatus::kOk) continue;
      ++row.trials;
      for (const store::WindowRecord& w : store.WindowResults(cell.run_id))
        if (w.improvement_percent) improvements.push_back(*w.improvement_percent);
    }
    row.windows = improvements.size();
    row.mean = improvements.empty() ? kNone : stats::Mean(improvements);
    row.worst10 = improvements.empty() ? kNone : stats::LowerTailCvar(improvements, kWorstAlpha);
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError(dir, "the run has no latent objective");

  nlohmann::json out = {{"run", dir}, {"test_units", split.test_units}, {"rows", nlohmann::json::array()}};
  std::string md = fmt::format(
      "# Table III: latent encoders (ours), run {}\n\nHeld-out units {}; downstream: every ok trial of the run's "
      "method(s) optimizing the encoder's proxy, scored by the true eye (Mean and Worst-10% = lower-tail CVaR at 0.1 "
      "of the per-window improvement, %). Fidelity: Spearman rank correlation between the proxy's improvement and "
      "the true eye's over {} random {} parameter vectors on {} windows per unit.\n\n",
      dir, fmt::join(split.test_units, ", "), options.fidelity_vectors, options.fidelity_equalizer,
      options.fidelity_windows_per_unit);
  md +=
      "| encoder | Mean (%) | Worst-10% (%) | Silhouette | Recon. MSE | Accuracy (majority) | I(Z;Y) ≥ bits | "
      "I(Z;D_o) ≤ bits | fidelity ρ (within windows) | trials / windows |\n|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<std::string> untracked, no_better_than_majority;
  for (const TableRow& r : rows) {
    const EncoderMetrics& m = r.metrics;
    const double majority = std::max(m.valid_fraction, 1.0 - m.valid_fraction);
    md += fmt::format("| {} ({}) | {} | {} | {} | {} | {} ({}) | {} | {} | {} ({}) | {} / {} |\n", r.objective, m.kind,
                      Cell(r.mean, 1), Cell(r.worst10, 1), Cell(m.silhouette, 2), Cell(m.reconstruction_mse, 4),
                      Cell(m.accuracy, 3), Cell(majority, 3), Cell(m.mi_zy_lower_bits, 3), Cell(m.mi_zd_upper_bits, 3),
                      Cell(m.fidelity_spearman, 2), Cell(m.fidelity_spearman_within, 2), r.trials, r.windows);
    if (!(m.fidelity_spearman >= kTracksTheEye)) untracked.push_back(r.objective);
    if (!(m.accuracy > majority)) no_better_than_majority.push_back(r.objective);
    nlohmann::json j = m.ToJson();
    j["objective"] = r.objective;
    j["trials"] = r.trials;
    j["scored_windows"] = r.windows;
    j["mean_pct"] = std::isfinite(r.mean) ? nlohmann::json(r.mean) : nlohmann::json(nullptr);
    j["worst10_pct"] = std::isfinite(r.worst10) ? nlohmann::json(r.worst10) : nlohmann::json(nullptr);
    j["majority_accuracy"] = majority;
    j["tracks_the_eye"] = m.fidelity_spearman >= kTracksTheEye;
    out["rows"].push_back(j);
  }
  md += fmt::format(
      "\nHeld-out windows per encoder: {} ({:.1f}% valid); \"majority\" is the accuracy of always answering "
      "the more frequent label. Of the fidelity's {} (window, vector) pairs, {:.0f}% close the eye (area 0, "
      "improvement -100%: "
      "ties for the ranks).\n",
      rows.front().metrics.windows, 100.0 * rows.front().metrics.valid_fraction, rows.front().metrics.fidelity_pairs,
      100.0 * rows.front().metrics.fidelity_closed_fraction);
  if (!untracked.empty())
    md += fmt::format(
        "\n**Fidelity warning:** the proxy of {} does not track the true eye (pooled ρ below {}): its "
        "optimum is not the eye's, and its downstream figures measure that.\n",
        fmt::join(untracked, ", "), kTracksTheEye);
  if (!no_better_than_majority.empty())
    md += fmt::format(
        "\n**Classification warning:** {} classify(ies) the held-out windows no better than the majority "
        "label.\n",
        fmt::join(no_better_than_majority, ", "));
  md +=
      "\n**Reference: the paper's Table III** (CTLE + 4-tap DFE; accuracy and mutual information from its text). "
      "Not our numbers.\n\n| encoder | Mean (%) | Worst-10% (%) | Silhouette | Recon. MSE | Accuracy | I(Z;Y) bits | "
      "I(Z;D_o) bits |\n|---|---|---|---|---|---|---|---|\n";
  for (const PaperRow& p : kPaperTable3)
    md += fmt::format("| {} ({}) | {} | {} | {} | {} | {} | {} | {} |\n", p.label, p.kind, Cell(p.mean, 1),
                      Cell(p.worst10, 1), Cell(p.silhouette, 2), Cell(p.recon, 4), Cell(p.accuracy, 3),
                      Cell(p.mi_zy, 3), Cell(p.mi_zd, 3));
  std::vector<plots::LatentCloud> clouds;
  for (const TableRow& r : rows) clouds.push_back(r.cloud);
  const plots::ReportPlots figures = plots::WriteLatentProjectionPlots(
      clouds,
      {.file = runner::StorePath(dir), .command = "eqbench encoder table", .heading = "Table III latent spaces"},
      fs::path(dir) / "table3-plots");
  md += "\n" + figures.markdown;
  WriteFileAtomically(fs::path(dir) / "table3.md", md);
  WriteFileAtomically(fs::path(dir) / "table3.json", out.dump(2) + "\n");
  if (json) {
    fmt::print("{}\n", out.dump(2));
  } else {
    fmt::print("{}", md);
    fmt::print("\nwrote {} and {}\n", (fs::path(dir) / "table3.md").string(), (fs::path(dir) / "table3.json").string());
  }
}

}  // namespace

void AddMetricsOptions(CLI::App* command, EncoderMetricsOptions& o) {
  command->add_option("--windows-per-unit", o.windows_per_unit, "Raw held-out windows per unit")->default_val(200);
  command->add_option("--equalized-per-window", o.equalized_per_window, "Equalized copies per raw window")
      ->default_val(1);
  command->add_option("--mc-samples", o.mc_samples, "MC-dropout passes M")->default_val(100);
  command->add_option("--seed", o.seed, "Seed of the copies, the dropout masks and the fidelity vectors")
      ->default_val(1);
  command->add_option("--fidelity-windows", o.fidelity_windows_per_unit, "Fidelity windows per unit")->default_val(8);
  command->add_option("--fidelity-vectors", o.fidelity_vectors, "Random parameter vectors per fidelity window")
      ->default_val(16);
  command->add_option("--fidelity-equalizer", o.fidelity_equalizer, "dfe4 or ctle-dfe4")->default_val("ctle-dfe4");
}

void CheckMcSamples(std::size_t passes) {
  if (passes < 2 || passes > latent::kMaxMcDropoutPasses)
    throw InputError("--mc-samples", fmt::format("{} passes is outside [2, {}] (at least 2: a covariance)", passes,
                                                 latent::kMaxMcDropoutPasses));
}

void CheckMetricsOptions(const EncoderMetricsOptions& o) {
  CheckMcSamples(o.mc_samples);
  if (o.windows_per_unit < 1) throw InputError("--windows-per-unit", "at least 1");
  if (o.fidelity_windows_per_unit < 1 || o.fidelity_vectors < 3)
    throw InputError("--fidelity-vectors", "at least 1 window and 3 vectors (a rank correlation)");
  if (o.fidelity_equalizer != "dfe4" && o.fidelity_equalizer != "ctle-dfe4")
    throw InputError("--fidelity-equalizer", fmt::format("'{}' is not dfe4 or ctle-dfe4", o.fidelity_equalizer));
}

void AddEncoderCommands(CLI::App& encoder) {
  auto* evaluate = encoder.add_subcommand("evaluate", "An encoder's figures on held-out units (Table III's columns)");
  auto model = std::make_shared<std::string>();
  auto data = std::make_shared<std::string>();
  auto units = std::make_shared<std::string>("7-8");
  auto options = std::make_shared<EncoderMetricsOptions>();
  auto json = std::make_shared<bool>(false);
  evaluate->add_option("MODEL", *model, "Model file")->required();
  evaluate->add_option("--data", *data, "Dataset folder (the model's)")->required();
  evaluate->add_option("--units", *units, "Held-out units")->default_val("7-8");
  AddMetricsOptions(evaluate, *options);
  evaluate->add_flag("--json", *json, "Print one JSON object");
  evaluate->callback([=] {
    CheckMetricsOptions(*options);
    Evaluate(*model, *data, *units, *options, *json);
  });

  auto* table = encoder.add_subcommand("table",
                                       "Table III of a run with latent objectives: each encoder's figures on "
                                       "the held-out units beside its downstream results (DIR/table3.md)");
  auto dir = std::make_shared<std::string>();
  auto table_options = std::make_shared<EncoderMetricsOptions>();
  auto table_json = std::make_shared<bool>(false);
  table->add_option("DIR", *dir, "Run folder (eqbench run --out)")->required();
  AddMetricsOptions(table, *table_options);
  table->add_flag("--json", *table_json, "Print one JSON object");
  table->callback([=] {
    CheckMetricsOptions(*table_options);
    Table(*dir, *table_options, *table_json);
  });
  AddEncoderSweepCommand(encoder);
}

}  // namespace eqbench::cli
