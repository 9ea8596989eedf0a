// eqbench encoder table and sweep on the tiny dataset (tiny networks, one epoch). Table III of a tiny
// run: one row per latent objective with its downstream figures from the store, the warnings
// agreeing with the figures, the paper's values as reference, and each projection figure's data
// holding the held-out windows and the anchor. The sweep: each (beta, l) trained once, sweep.json
// holds every encoder's figures, the figures' data files hold exactly those figures in beta and l
// order, a second invocation reuses the models, and bad arguments are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "runner/tiny_dataset.hpp"

namespace eqbench::cli {
namespace {

namespace fs = std::filesystem;
using eqbench::testing::CliResult;
using eqbench::testing::Slurp;
using runner::testing::FreshTempDir;
using runner::testing::TinyDataset;
using runner::testing::TinyExperimentFile;

// The rows of a data file (comments and blank lines skipped), each as numbers.
std::vector<std::vector<double>> Rows(const fs::path& file) {
  std::vector<std::vector<double>> rows;
  std::istringstream text(Slurp(file));
  std::string line, word;
  while (std::getline(text, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    rows.emplace_back();
    while (words >> word)
      rows.back().push_back(word == "nan" ? std::numeric_limits<double>::quiet_NaN() : std::stod(word));
  }
  return rows;
}

double Value(const nlohmann::json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

void ExpectSame(double file, const nlohmann::json& json, const std::string& what) {
  if (json.is_null()) {
    EXPECT_TRUE(std::isnan(file)) << what;
  } else {
    EXPECT_DOUBLE_EQ(file, json.get<double>()) << what;
  }
}

class EncoderCommandsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { dir_ = new fs::path(FreshTempDir("eqbench-encoder-sweep")); }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static CliResult Cli(const std::string& args) {
    return eqbench::testing::RunCommand(fmt::format("exec {} {}", EQBENCH_CLI, args), *dir_);
  }
  // Tiny encoders trained on unit 1: hidden 16, one epoch, few windows and passes; `more` adds
  // --test-units and what the test varies.
  static std::string Sweep(const fs::path& out, const std::string& more) {
    return fmt::format(
        "encoder sweep --data {} --out {} --units 1 --hidden 16 --epochs 1 --train-windows-per-unit 16 "
        "--train-seed 4 --windows-per-unit 6 --mc-samples 4 --fidelity-windows 2 --fidelity-vectors 4 {}",
        TinyDataset().dir().string(), out.string(), more);
  }
  static fs::path* dir_;
};

fs::path* EncoderCommandsTest::dir_ = nullptr;

TEST_F(EncoderCommandsTest, EveryEncoderOnceAndTheFiguresDataAreItsFigures) {
  const fs::path out = *dir_ / "sweep";
  const CliResult run = Cli(Sweep(out, "--test-units 2 --betas 1,0.01 --latent-dims 3,2 --latent-dim 3 --beta 0.01"));
  ASSERT_EQ(run.status, 0) << run.err;
  const nlohmann::json sweep = nlohmann::json::parse(Slurp(out / "sweep.json"));
  // (1, 3), (0.01, 3) for the plane; (0.01, 2) for the dimensions ((0.01, 3) is shared).
  const nlohmann::json& encoders = sweep["encoders"];
  ASSERT_EQ(encoders.size(), 3u);
  EXPECT_EQ(encoders[0]["beta"], 1.0);
  EXPECT_EQ(encoders[0]["latent_dim"], 3);
  EXPECT_EQ(encoders[1]["beta"], 0.01);
  EXPECT_EQ(encoders[1]["latent_dim"], 3);
  EXPECT_EQ(encoders[2]["latent_dim"], 2);
  for (const nlohmann::json& e : encoders) {
    EXPECT_TRUE(fs::exists(e["model"].get<std::string>()));
    EXPECT_FALSE(e["reused"].get<bool>());
    EXPECT_GT(e["windows"].get<int>(), 0);
    EXPECT_EQ(e["fidelity_pairs"].get<int>(), 2 * 4);  // 2 windows of unit 2, 4 vectors each
    const double closed = e["fidelity_closed_fraction"].get<double>();
    EXPECT_TRUE(closed >= 0.0 && closed <= 1.0) << closed;
  }

  // information_plane.dat: beta ascending, the l = 3 encoders' bounds.
  const auto plane = Rows(out / "plots" / "information_plane.dat");
  ASSERT_EQ(plane.size(), 2u);
  EXPECT_DOUBLE_EQ(plane[0][0], 0.01);
  EXPECT_DOUBLE_EQ(plane[1][0], 1.0);
  for (int i = 0; i < 2; ++i) {
    const nlohmann::json& e = encoders[1 - i];
    ExpectSame(plane[i][1], e["mi_zd_upper_bits"], "I(Z;D_o)");
    ExpectSame(plane[i][2], e["mi_zy_lower_bits"], "I(Z;Y)");
    ExpectSame(plane[i][3], e["silhouette"], "silhouette");
    ExpectSame(plane[i][4], e["accuracy"], "accuracy");
    ExpectSame(plane[i][5], e["fidelity_spearman"], "fidelity");
  }
  // latent_dimension.dat: l ascending, the beta = 0.01 encoders.
  const auto dims = Rows(out / "plots" / "latent_dimension.dat");
  ASSERT_EQ(dims.size(), 2u);
  EXPECT_EQ(dims[0][0], 2.0);
  EXPECT_EQ(dims[1][0], 3.0);
  ExpectSame(dims[0][1], encoders[2]["silhouette"], "silhouette");
  ExpectSame(dims[0][2], encoders[2]["accuracy"], "accuracy");
  ExpectSame(dims[1][3], encoders[1]["fidelity_spearman"], "fidelity");
  EXPECT_NE(Slurp(out / "sweep.md").find("| 0.01 | 2 |"), std::string::npos);
  EXPECT_NE(Slurp(out / "plots" / "index.md").find("information_plane"), std::string::npos);

  // Again: the same settings reuse every model and give the same figures.
  const CliResult again = Cli(Sweep(out, "--test-units 2 --betas 1,0.01 --latent-dims 3,2 --latent-dim 3 --beta 0.01"));
  ASSERT_EQ(again.status, 0) << again.err;
  const nlohmann::json second = nlohmann::json::parse(Slurp(out / "sweep.json"));
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(second["encoders"][i]["reused"].get<bool>()) << i;
    EXPECT_EQ(Value(second["encoders"][i]["accuracy"]), Value(encoders[i]["accuracy"])) << i;
  }
}

TEST_F(EncoderCommandsTest, TableThreeOfATinyRun) {
  const fs::path experiment = TinyExperimentFile("tiny_table3")
                                  .TopLevel("require_plugins = true")
                                  .Seed(3)
                                  .Budget(8)
                                  .Windows(2)
                                  .Objectives({"latent:ib", "latent:ae"})
                                  .Table(R"([evaluators.latent]
train = { ib = "ib", ae = "ae" }
mc_samples = 4
[encoder_training]
windows_per_unit = 16
validation_fraction = 0.0
epochs = 1
hidden = 16
latent_dim = 3
seed = 4
)")
                                  .Method("random", "Random")
                                  .Write(*dir_ / "tiny-table3.toml");
  const fs::path out = *dir_ / "tiny-table3";
  const CliResult run = Cli(fmt::format("run {} --out {}", experiment.string(), out.string()));
  ASSERT_EQ(run.status, 0) << run.out << run.err;
  const CliResult table =
      Cli(fmt::format("encoder table {} --windows-per-unit 6 --mc-samples 4 --fidelity-windows 2 "
                      "--fidelity-vectors 4",
                      out.string()));
  ASSERT_EQ(table.status, 0) << table.err;
  const nlohmann::json json = nlohmann::json::parse(Slurp(out / "table3.json"));
  const std::string md = Slurp(out / "table3.md");
  ASSERT_EQ(json["rows"].size(), 2u);
  for (const nlohmann::json& row : json["rows"]) {
    const std::string objective = row["objective"];
    EXPECT_EQ(row["trials"], 1) << objective;
    EXPECT_EQ(row["scored_windows"], 2) << objective;  // count = 2 windows of unit 2
    EXPECT_NE(md.find("| " + objective + " ("), std::string::npos) << objective;
    // The warnings name exactly the encoders whose figures call for them.
    const std::size_t at = md.find("**Fidelity warning:**");
    const std::string warning = at == std::string::npos ? "" : md.substr(at, md.find('\n', at) - at);
    EXPECT_EQ(warning.find(objective) != std::string::npos, !row["tracks_the_eye"].get<bool>()) << objective;
    EXPECT_DOUBLE_EQ(row["majority_accuracy"].get<double>(),
                     std::max(row["valid_fraction"].get<double>(), 1.0 - row["valid_fraction"].get<double>()));

    // The projection's data: every held-out window once (valid, then invalid), then the anchor.
    const std::string name = objective.substr(objective.find(':') + 1);
    const fs::path data = out / "table3-plots" / ("latent_projection_" + name + ".dat");
    ASSERT_TRUE(fs::exists(data)) << data;
    const std::string text = Slurp(data);
    std::vector<std::vector<std::vector<double>>> blocks(1);
    std::istringstream lines(text);
    std::string line;
    while (std::getline(lines, line)) {
      if (!line.empty() && line[0] == '#') continue;
      if (line.empty()) {
        if (!blocks.back().empty()) blocks.emplace_back();
        continue;
      }
      std::istringstream words(line);
      blocks.back().emplace_back(std::istream_iterator<double>(words), std::istream_iterator<double>());
    }
    const std::size_t windows = row["windows"].get<std::size_t>();
    const std::size_t valid = static_cast<std::size_t>(std::lround(row["valid_fraction"].get<double>() * windows));
    ASSERT_FALSE(blocks.empty());
    EXPECT_EQ(blocks.back().size(), 1u) << "the anchor";
    std::size_t points = 0;
    for (std::size_t b = 0; b + 1 < blocks.size(); ++b) points += blocks[b].size();
    EXPECT_EQ(points, windows) << objective;
    EXPECT_NE(text.find(fmt::format("block 0: {} valid windows", valid)), std::string::npos) << text.substr(0, 300);
  }
  EXPECT_NE(md.find("**Reference: the paper's Table III**"), std::string::npos);
  EXPECT_NE(md.find("| IB Variational (ib) | 41.5 | 38.2 | 0.72 | 0.0234 |"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "table3-plots" / "index.md"));
}

TEST_F(EncoderCommandsTest, BadArgumentsAreRefused) {
  const fs::path out = *dir_ / "bad";
  CliResult r = Cli(Sweep(out, "--test-units 2 --betas -1 --latent-dims 2"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--betas: -1 is not a beta >= 0"), std::string::npos) << r.err;
  r = Cli(Sweep(out, "--test-units 1"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--test-units: unit 1 is also a training unit"), std::string::npos) << r.err;
  r = Cli(Sweep(out, "--test-units 2 --latent-dims 0"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--latent-dims"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "sweep.json"));
}

}  // namespace
}  // namespace eqbench::cli
