// The latent proxy's figures (latent_plots.hpp): the principal-plane projection against latents of a
// known geometry, and the data each figure writes (blocks, order, columns, what is skipped), with a
// missing gnuplot (data and scripts only) and, where it is installed, the real one (PNG, SVG, index).
#include "eqbench/plots/latent_plots.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "eqbench/datasets/input_error.hpp"

namespace eqbench::plots {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("eqbench-latent-plots-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string Slurp(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The non-comment lines of a data file, in blocks split at blank lines, each line as numbers.
std::vector<std::vector<std::vector<double>>> Blocks(const fs::path& file) {
  std::vector<std::vector<std::vector<double>>> blocks(1);
  std::istringstream text(Slurp(file));
  std::string line;
  while (std::getline(text, line)) {
    if (!line.empty() && line[0] == '#') continue;
    if (line.empty()) {
      if (!blocks.back().empty()) blocks.emplace_back();
      continue;
    }
    std::istringstream words(line);
    std::vector<double> row;
    std::string word;
    while (words >> word) row.push_back(word == "nan" ? std::numeric_limits<double>::quiet_NaN() : std::stod(word));
    blocks.back().push_back(row);
  }
  if (blocks.back().empty()) blocks.pop_back();
  return blocks;
}

ReportPlotOptions NoGnuplot() {
  ReportPlotOptions options;
  options.gnuplot = "/no/such/gnuplot";
  return options;
}

bool GnuplotInstalled() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

// Four windows at centre +- 3 u1 and centre +- 1 u2 in l = 3 (u1 = (0.8, 0.6, 0), u2 = (0, 0, 1)),
// the first two valid; the anchor at centre + 2 u1 + 0.5 u2.
LatentCloud Diamond() {
  const double c[3] = {1.0, -2.0, 0.5};
  const double u1[3] = {0.8, 0.6, 0.0}, u2[3] = {0.0, 0.0, 1.0};
  const double coords[4][2] = {{3, 0}, {-3, 0}, {0, 1}, {0, -1}};
  LatentCloud cloud{.name = "latent:ib", .dim = 3, .means = {}, .valid = {1, 1, 0, 0}, .anchor = {}};
  for (const auto& [a, b] : coords)
    for (int k = 0; k < 3; ++k) cloud.means.push_back(static_cast<float>(c[k] + a * u1[k] + b * u2[k]));
  for (int k = 0; k < 3; ++k) cloud.anchor.push_back(c[k] + 2.0 * u1[k] + 0.5 * u2[k]);
  return cloud;
}

TEST(LatentPlots, ThePrincipalPlaneOfAKnownCloud) {
  const PcaProjection pca = ProjectOnPrincipalPlane(Diamond());
  const double expected[4][2] = {{3, 0}, {-3, 0}, {0, 1}, {0, -1}};
  ASSERT_EQ(pca.points.size(), 8u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(pca.points[2 * i], expected[i][0], 1e-5) << i;
    EXPECT_NEAR(std::abs(pca.points[2 * i + 1]), std::abs(expected[i][1]), 1e-5) << i;
  }
  // u2's largest loading (its only one) is positive, so the second axis is +u2, not -u2.
  EXPECT_NEAR(pca.points[5], 1.0, 1e-5);
  EXPECT_NEAR(pca.anchor[0], 2.0, 1e-5);
  EXPECT_NEAR(pca.anchor[1], 0.5, 1e-5);
  // Variances 9/2 and 1/2 of the four points: 90% and 10%.
  EXPECT_NEAR(pca.explained[0], 0.9, 1e-6);
  EXPECT_NEAR(pca.explained[1], 0.1, 1e-6);
}

TEST(LatentPlots, AOneDimensionalLatentAndBadSizes) {
  LatentCloud line{.name = "l1", .dim = 1, .means = {1, 2, 4}, .valid = {1, 0, 0}, .anchor = {3}};
  const PcaProjection pca = ProjectOnPrincipalPlane(line);
  EXPECT_NEAR(pca.points[0], 1.0 - 7.0 / 3.0, 1e-6);
  EXPECT_EQ(pca.points[1], 0.0);
  EXPECT_NEAR(pca.anchor[0], 3.0 - 7.0 / 3.0, 1e-6);
  EXPECT_DOUBLE_EQ(pca.explained[0], 1.0);
  line.anchor = {1, 2};
  EXPECT_THROW(ProjectOnPrincipalPlane(line), std::invalid_argument);
  line.anchor = {1};
  line.valid = {1, 0};
  EXPECT_THROW(ProjectOnPrincipalPlane(line), std::invalid_argument);
}

TEST(LatentPlots, TheProjectionDataHoldsValidInvalidAndTheAnchor) {
  const fs::path dir = FreshDir("projection");
  const LatentPlotSource source{.file = "run/results.db", .command = "eqbench encoder table", .heading = "Table III"};
  const ReportPlots plots = WriteLatentProjectionPlots({Diamond()}, source, dir, NoGnuplot());
  EXPECT_TRUE(plots.plots.empty());
  ASSERT_EQ(plots.skipped.size(), 1u);
  EXPECT_EQ(plots.skipped[0].name, "latent_projection_latent_ib");
  EXPECT_NE(plots.skipped[0].reason.find("/no/such/gnuplot"), std::string::npos);
  const auto blocks = Blocks(dir / "latent_projection_latent_ib.dat");
  ASSERT_EQ(blocks.size(), 3u);
  ASSERT_EQ(blocks[0].size(), 2u);  // the valid windows: +-3 u1
  EXPECT_NEAR(blocks[0][0][0], 3.0, 1e-5);
  EXPECT_NEAR(blocks[0][1][0], -3.0, 1e-5);
  ASSERT_EQ(blocks[1].size(), 2u);  // the invalid ones: +-1 u2
  EXPECT_NEAR(blocks[1][0][1], 1.0, 1e-5);
  EXPECT_NEAR(blocks[1][1][1], -1.0, 1e-5);
  ASSERT_EQ(blocks[2].size(), 1u);  // the anchor
  EXPECT_NEAR(blocks[2][0][0], 2.0, 1e-5);
  EXPECT_NEAR(blocks[2][0][1], 0.5, 1e-5);
  const std::string script = Slurp(dir / "latent_projection_latent_ib.gp");
  EXPECT_NE(script.find("Written by `eqbench encoder table` from run/results.db"), std::string::npos);
  EXPECT_NE(script.find("PC1 (90.0% of the variance)"), std::string::npos);
  EXPECT_NE(Slurp(dir / "index.md").find("latent_projection_latent_ib"), std::string::npos);
  fs::remove_all(dir);
}

std::vector<SweepPoint> Sweep() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {
      {.beta = 1.0,
       .latent_dim = 11,
       .mi_zy_lower_bits = 0.1,
       .mi_zd_upper_bits = 1.0,
       .silhouette = 0.1,
       .accuracy = 0.7,
       .fidelity = 0.2},
      {.beta = 0.001,
       .latent_dim = 11,
       .mi_zy_lower_bits = 0.5,
       .mi_zd_upper_bits = 9.0,
       .silhouette = 0.3,
       .accuracy = 0.8,
       .fidelity = 0.4},
      {.beta = 0.01,
       .latent_dim = 11,
       .mi_zy_lower_bits = 0.4,
       .mi_zd_upper_bits = 6.0,
       .silhouette = 0.25,
       .accuracy = 0.78,
       .fidelity = 0.35},
      {.beta = 0.01,
       .latent_dim = 2,
       .mi_zy_lower_bits = 0.2,
       .mi_zd_upper_bits = 2.0,
       .silhouette = nan,
       .accuracy = 0.6,
       .fidelity = 0.1},
      {.beta = 0.01,
       .latent_dim = 20,
       .mi_zy_lower_bits = 0.45,
       .mi_zd_upper_bits = 8.0,
       .silhouette = 0.2,
       .accuracy = 0.79,
       .fidelity = 0.3},
  };
}

TEST(LatentPlots, TheSweepDataIsOrderedByBetaAndByDimension) {
  const fs::path dir = FreshDir("sweep");
  const LatentPlotSource source{.file = "sweep.json", .command = "eqbench encoder sweep", .heading = "sweep"};
  const ReportPlots plots = WriteEncoderSweepPlots(Sweep(), 11, 0.01, source, dir, NoGnuplot());
  ASSERT_EQ(plots.skipped.size(), 2u);
  EXPECT_EQ(plots.skipped[0].name, "information_plane");
  EXPECT_EQ(plots.skipped[1].name, "latent_dimension");

  // beta mi_zd mi_zy silhouette accuracy fidelity, beta ascending, only l = 11.
  const auto plane = Blocks(dir / "information_plane.dat");
  ASSERT_EQ(plane.size(), 1u);
  ASSERT_EQ(plane[0].size(), 3u);
  const double betas[] = {0.001, 0.01, 1.0}, zd[] = {9.0, 6.0, 1.0}, zy[] = {0.5, 0.4, 0.1};
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(plane[0][i][0], betas[i]);
    EXPECT_DOUBLE_EQ(plane[0][i][1], zd[i]);
    EXPECT_DOUBLE_EQ(plane[0][i][2], zy[i]);
  }
  EXPECT_NE(Slurp(dir / "information_plane.gp").find("using 2:3"), std::string::npos);

  // latent_dim silhouette accuracy fidelity mi_zy mi_zd, l ascending, only beta = 0.01.
  const auto dims = Blocks(dir / "latent_dimension.dat");
  ASSERT_EQ(dims[0].size(), 3u);
  EXPECT_EQ(dims[0][0][0], 2.0);
  EXPECT_TRUE(std::isnan(dims[0][0][1]));  // an undefined silhouette stays undefined
  EXPECT_EQ(dims[0][1][0], 11.0);
  EXPECT_DOUBLE_EQ(dims[0][1][2], 0.78);
  EXPECT_EQ(dims[0][2][0], 20.0);
  EXPECT_DOUBLE_EQ(dims[0][2][3], 0.3);
  fs::remove_all(dir);
}

TEST(LatentPlots, TooFewPointsAndDuplicatesAndBadOptions) {
  const fs::path dir = FreshDir("sweep-few");
  const LatentPlotSource source{.file = "sweep.json", .command = "eqbench encoder sweep", .heading = "sweep"};
  const ReportPlots plots = WriteEncoderSweepPlots(Sweep(), 4, 1.0, source, dir, NoGnuplot());
  ASSERT_EQ(plots.skipped.size(), 2u);
  EXPECT_EQ(plots.skipped[0].reason, "0 ib encoder(s) at l = 4: a plane needs two betas");
  EXPECT_EQ(plots.skipped[1].reason, "1 ib encoder(s) at beta = 1: a curve needs two dimensions");
  EXPECT_FALSE(fs::exists(dir / "information_plane.dat"));
  std::vector<SweepPoint> twice = Sweep();
  twice.push_back(twice.front());
  EXPECT_THROW(WriteEncoderSweepPlots(twice, 11, 0.01, source, dir, NoGnuplot()), std::invalid_argument);
  ReportPlotOptions bad = NoGnuplot();
  bad.gnuplot_timeout_s = 0.0;
  EXPECT_THROW(WriteEncoderSweepPlots(Sweep(), 11, 0.01, source, dir, bad), InputError);
  fs::remove_all(dir);
}

TEST(LatentPlots, GnuplotDrawsEveryFigure) {
  if (!GnuplotInstalled()) GTEST_SKIP() << "gnuplot is not installed (scripts/setup.sh installs gnuplot-nox)";
  const fs::path dir = FreshDir("drawn");
  const LatentPlotSource source{.file = "sweep.json", .command = "eqbench encoder sweep", .heading = "sweep"};
  const ReportPlots sweep = WriteEncoderSweepPlots(Sweep(), 11, 0.01, source, dir / "sweep");
  const ReportPlots projection = WriteLatentProjectionPlots({Diamond()}, source, dir / "projection");
  EXPECT_TRUE(sweep.skipped.empty()) << sweep.skipped.front().reason;
  EXPECT_TRUE(projection.skipped.empty()) << projection.skipped.front().reason;
  ASSERT_EQ(sweep.plots.size() + projection.plots.size(), 3u);
  for (const ReportPlots* plots : {&sweep, &projection})
    for (const PlotFile& plot : plots->plots) {
      EXPECT_GT(fs::file_size(plot.png), 1000u) << plot.name;
      EXPECT_NE(Slurp(plot.svg).find("</svg>"), std::string::npos) << plot.name;
      EXPECT_NE(Slurp(plots->index).find(plot.name + ".png"), std::string::npos) << plot.name;
    }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace eqbench::plots
