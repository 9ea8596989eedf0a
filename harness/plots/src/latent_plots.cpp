// The latent proxy's figures (latent_plots.hpp): the principal-plane projection of held-out latents,
// the information plane over beta and the figures against the latent dimension.
// Data files:
//   latent_projection_NAME.dat  three blocks of "pc1 pc2": valid windows, invalid windows, the anchor;
//   information_plane.dat       beta mi_zd_upper_bits mi_zy_lower_bits silhouette accuracy fidelity;
//   latent_dimension.dat        latent_dim silhouette accuracy fidelity mi_zy_lower_bits mi_zd_upper_bits.
#include "eqbench/plots/latent_plots.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "eqbench/datasets/input_error.hpp"
#include "report_figures.hpp"

namespace eqbench::plots {

namespace {

constexpr int kProjectionSizePx = 640;
constexpr const char* kValidColour = "#009E73";    // Okabe-Ito green
constexpr const char* kInvalidColour = "#D55E00";  // Okabe-Ito vermillion
constexpr const char* kLineColour = "#0072B2";     // Okabe-Ito blue
constexpr PanelGrid kDimensionPanels{.rows = 4,
                                     .columns = 1,
                                     .panel_width_px = 560,
                                     .panel_height_px = 170,
                                     .left_px = 80,
                                     .right_px = 40,
                                     .bottom_px = 55,
                                     .top_px = 60,
                                     .gap_x_px = 0,
                                     .gap_y_px = 60};

// A file-stem part: letters, digits, '-' and '_' kept, anything else '_'.
std::string StemOf(const std::string& name) {
  std::string stem = name;
  for (char& c : stem)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return stem;
}

StoredRun StoredRunOf(const LatentPlotSource& source) {
  StoredRun stored;
  stored.experiment_name = source.heading;
  stored.store_path = source.file;
  stored.written_by = source.command;
  return stored;
}

void CheckOptions(const ReportPlotOptions& options) {
  std::string invalid;
  if (!options.IsValid(&invalid)) throw InputError("latent plots", invalid);
}

FigureOrSkip ProjectionFigure(const LatentCloud& cloud, const StoredRun& stored) {
  const std::string name = "latent_projection_" + StemOf(cloud.name);
  if (cloud.valid.empty()) return {std::nullopt, {name, "no held-out window"}};
  const PcaProjection pca = ProjectOnPrincipalPlane(cloud);
  const std::size_t n = cloud.valid.size();
  std::size_t valid_count = 0;
  std::string blocks[2];
  for (std::size_t i = 0; i < n; ++i) {
    const bool valid = cloud.valid[i] != 0;
    valid_count += valid ? 1 : 0;
    blocks[valid ? 0 : 1] += fmt::format("{} {}\n", NumberText(pca.points[2 * i]), NumberText(pca.points[2 * i + 1]));
  }
  const std::string data = fmt::format(
      "# Latent means (dropout off) of {} held-out windows of encoder {} (l = {}) on their first two principal "
      "components: PC1 {:.1f}%, PC2 {:.1f}% of the variance.\n# block 0: {} valid windows; block 1: {} invalid "
      "windows; "
      "block 2: the anchor.\n# pc1 pc2\n{}\n\n{}\n\n{} {}\n",
      n, cloud.name, cloud.dim, 100.0 * pca.explained[0], 100.0 * pca.explained[1], valid_count, n - valid_count,
      blocks[0], blocks[1], NumberText(pca.anchor[0]), NumberText(pca.anchor[1]));

  std::string clauses;
  const auto add = [&](int block, const std::string& style, const std::string& title) {
    if (!clauses.empty()) clauses += ", \\\n       ";
    clauses += fmt::format("\"{}.dat\" index {} using 1:2 {} title {}", name, block, style, GnuplotQuote(title));
  };
  // The invalid windows first: they are the majority, and the valid ones are drawn over them.
  if (valid_count < n)
    add(1, fmt::format("with points pt 7 ps 0.6 lc rgb \"{}\"", kInvalidColour),
        fmt::format("invalid ({})", n - valid_count));
  if (valid_count > 0)
    add(0, fmt::format("with points pt 7 ps 0.6 lc rgb \"{}\"", kValidColour), fmt::format("valid ({})", valid_count));
  add(2, "with points pt 3 ps 3 lw 2 lc rgb \"black\"", "anchor");
  const std::string body = fmt::format(
      "  set title {}\n  set xlabel {}\n  set ylabel {}\n  set key outside bottom center horizontal\n"
      "  set grid lc rgb \"#E6E6E6\"\n  plot {}",
      GnuplotQuote(fmt::format("Held-out latent means of {} (PCA), coloured by the true eye's label", cloud.name)),
      GnuplotQuote(fmt::format("PC1 ({:.1f}% of the variance)", 100.0 * pca.explained[0])),
      GnuplotQuote(fmt::format("PC2 ({:.1f}% of the variance)", 100.0 * pca.explained[1])), clauses);
  Figure figure{.name = name,
                .title = fmt::format("Latent space of {} (PCA)", cloud.name),
                .caption = fmt::format(
                    "The deterministic latent means (dropout off, l = {}) of {} held-out windows ({} valid, {} invalid "
                    "by the true eye's mask verdict) projected on their first two principal components (PCA, not "
                    "t-SNE: linear, so distances along the axes are latent distances); PC1 and PC2 hold {:.1f}% and "
                    "{:.1f}% of the variance. The cross is the anchor (the geometric median of the valid training "
                    "latents) in the same projection.",
                    cloud.dim, n, valid_count, n - valid_count, 100.0 * pca.explained[0], 100.0 * pca.explained[1]),
                .script = {},
                .data = {{name + ".dat", data}}};
  return WithScript(std::move(figure), stored, kProjectionSizePx + 80, kProjectionSizePx, body);
}

// The points of one figure, sorted by `key`; a second point with the same key is a caller's mistake.
std::vector<SweepPoint> Select(const std::vector<SweepPoint>& points,
                               const std::function<bool(const SweepPoint&)>& keep,
                               const std::function<double(const SweepPoint&)>& key) {
  std::vector<SweepPoint> chosen;
  std::copy_if(points.begin(), points.end(), std::back_inserter(chosen), keep);
  std::sort(chosen.begin(), chosen.end(), [&](const SweepPoint& a, const SweepPoint& b) { return key(a) < key(b); });
  for (std::size_t i = 1; i < chosen.size(); ++i)
    if (key(chosen[i]) == key(chosen[i - 1]))
      throw std::invalid_argument(fmt::format("encoder sweep plots: two points at {}", key(chosen[i])));
  return chosen;
}

FigureOrSkip InformationPlaneFigure(const std::vector<SweepPoint>& all, std::size_t latent_dim,
                                    const StoredRun& stored) {
  const std::string name = "information_plane";
  const std::vector<SweepPoint> points = Select(
      all, [&](const SweepPoint& p) { return p.latent_dim == latent_dim; }, [](const SweepPoint& p) { return p.beta; });
  if (points.size() < 2)
    return {std::nullopt,
            {name, fmt::format("{} ib encoder(s) at l = {}: a plane needs two betas", points.size(), latent_dim)}};
  std::string data = fmt::format(
      "# ib encoders at l = {} by beta, measured on held-out windows (docs/latent.md, \"Encoder metrics\").\n"
      "# beta mi_zd_upper_bits mi_zy_lower_bits silhouette accuracy fidelity\n",
      latent_dim);
  for (const SweepPoint& p : points)
    data += fmt::format("{} {} {} {} {} {}\n", NumberText(p.beta), NumberText(p.mi_zd_upper_bits),
                        NumberText(p.mi_zy_lower_bits), NumberText(p.silhouette), NumberText(p.accuracy),
                        NumberText(p.fidelity));
  const std::string body = fmt::format(
      "  set title {}\n  set xlabel \"I(Z;D_o), upper bound (bits)\"\n  set ylabel \"I(Z;Y), lower bound (bits)\"\n"
      "  set key off\n  set grid lc rgb \"#E6E6E6\"\n  set offsets graph 0.05, graph 0.25, graph 0.1, graph 0.1\n"
      "  plot \"{}.dat\" using 2:3 with linespoints pt 7 ps 1 lw 1.5 lc rgb \"{}\", \\\n"
      "       \"{}.dat\" using 2:3:(sprintf(\"beta = %g\", $1)) with labels offset char 1,char 0.8 left",
      GnuplotQuote(fmt::format("Information plane of the ib encoder, l = {}", latent_dim)), name, kLineColour, name);
  Figure figure{.name = name,
                .title = fmt::format("Information plane (ib encoder, l = {})", latent_dim),
                .caption = fmt::format(
                    "Each point one ib encoder trained with the beta beside it (l = {}, otherwise the same settings), "
                    "measured on the held-out windows: x the variational upper bound on I(Z;D_o) (the KL of the "
                    "encoder's posterior to the aggregate posterior's Gaussian), y the Barber-Agakov lower bound on "
                    "I(Z;Y) (label entropy minus the classifier's cross-entropy), both in bits. A larger beta should "
                    "move left (less about the waveform) while keeping y (the label).",
                    latent_dim),
                .script = {},
                .data = {{name + ".dat", data}}};
  return WithScript(std::move(figure), stored, 760, 560, body);
}

FigureOrSkip LatentDimensionFigure(const std::vector<SweepPoint>& all, double beta, const StoredRun& stored) {
  const std::string name = "latent_dimension";
  const std::vector<SweepPoint> points = Select(
      all, [&](const SweepPoint& p) { return p.beta == beta; },
      [](const SweepPoint& p) { return static_cast<double>(p.latent_dim); });
  if (points.size() < 2)
    return {std::nullopt,
            {name, fmt::format("{} ib encoder(s) at beta = {}: a curve needs two dimensions", points.size(), beta)}};
  std::string data = fmt::format(
      "# ib encoders at beta = {} by latent dimension, measured on held-out windows.\n"
      "# latent_dim silhouette accuracy fidelity mi_zy_lower_bits mi_zd_upper_bits\n",
      NumberText(beta));
  for (const SweepPoint& p : points)
    data += fmt::format("{} {} {} {} {} {}\n", p.latent_dim, NumberText(p.silhouette), NumberText(p.accuracy),
                        NumberText(p.fidelity), NumberText(p.mi_zy_lower_bits), NumberText(p.mi_zd_upper_bits));
  std::string body = kDimensionPanels.Start(fmt::format("ib encoder against the latent dimension l (beta = {})", beta));
  body += fmt::format(
      "  set xrange [{}:{}]\n  set xlabel \"latent dimension l\"\n  set key off\n"
      "  set grid lc rgb \"#E6E6E6\"\n",
      0, points.back().latent_dim + 2);
  const std::pair<int, const char*> panels[] = {
      {2, "silhouette"}, {3, "accuracy"}, {4, "fidelity (Spearman rho)"}, {5, "I(Z;Y) lower bound (bits)"}};
  for (const auto& [column, label] : panels)
    body +=
        fmt::format("  set ylabel {}\n  plot \"{}.dat\" using 1:{} with linespoints pt 7 ps 1 lw 1.5 lc rgb \"{}\"\n",
                    GnuplotQuote(label), name, column, kLineColour);
  body += "  unset multiplot";
  Figure figure{.name = name,
                .title = fmt::format("Encoder quality against the latent dimension (ib, beta = {})", beta),
                .caption = fmt::format(
                    "Each point one ib encoder trained with latent dimension l (beta = {}, otherwise the same "
                    "settings), measured on the held-out windows: the silhouette of its latent means by label, its "
                    "classifier's accuracy, its fidelity (Spearman rank correlation of the proxy's and the true "
                    "eye's improvement over random parameter vectors) and the lower bound on I(Z;Y) (the paper's "
                    "figure (b)). Not the downstream Mean of an optimizer run per "
                    "encoder: that costs a Table III run per point.",
                    beta),
                .script = {},
                .data = {{name + ".dat", data}}};
  return WithScript(std::move(figure), stored, kDimensionPanels.width_px(), kDimensionPanels.height_px(), body);
}

}  // namespace

PcaProjection ProjectOnPrincipalPlane(const LatentCloud& cloud) {
  const std::size_t n = cloud.valid.size(), l = cloud.dim;
  if (n == 0 || l == 0 || cloud.means.size() != n * l || cloud.anchor.size() != l)
    throw std::invalid_argument(fmt::format("latent cloud {}: {} means, {} labels, {} anchor values for l = {}",
                                            cloud.name, cloud.means.size(), n, cloud.anchor.size(), l));
  const Eigen::MatrixXd x = Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
                                cloud.means.data(), static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(l))
                                .cast<double>();
  const Eigen::RowVectorXd centre = x.colwise().mean();
  const Eigen::MatrixXd centred = x.rowwise() - centre;
  const Eigen::MatrixXd covariance = centred.transpose() * centred / static_cast<double>(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(covariance);
  // Eigenvalues ascending: the last two columns are the principal axes.
  Eigen::MatrixXd axes = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(l), 2);
  const Eigen::Index components = std::min<Eigen::Index>(2, static_cast<Eigen::Index>(l));
  const double total = std::max(solver.eigenvalues().sum(), 0.0);
  PcaProjection pca;
  for (Eigen::Index k = 0; k < components; ++k) {
    Eigen::VectorXd axis = solver.eigenvectors().col(static_cast<Eigen::Index>(l) - 1 - k);
    Eigen::Index largest = 0;
    axis.cwiseAbs().maxCoeff(&largest);
    if (axis(largest) < 0.0) axis = -axis;
    axes.col(k) = axis;
    const double value = std::max(solver.eigenvalues()(static_cast<Eigen::Index>(l) - 1 - k), 0.0);
    pca.explained[k] = total > 0.0 ? value / total : 0.0;
  }
  const Eigen::MatrixXd projected = centred * axes;
  pca.points.resize(2 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 2; ++k) pca.points[2 * i + k] = projected(static_cast<Eigen::Index>(i), k);
  const Eigen::RowVectorXd anchor =
      (Eigen::Map<const Eigen::RowVectorXd>(cloud.anchor.data(), static_cast<Eigen::Index>(l)) - centre) * axes;
  pca.anchor[0] = anchor(0);
  pca.anchor[1] = anchor(1);
  return pca;
}

ReportPlots WriteLatentProjectionPlots(const std::vector<LatentCloud>& clouds, const LatentPlotSource& source,
                                       const std::filesystem::path& out_dir, const ReportPlotOptions& options) {
  CheckOptions(options);
  const StoredRun stored = StoredRunOf(source);
  FigureWriter writer(out_dir, options);
  for (const LatentCloud& cloud : clouds) writer.Add(ProjectionFigure(cloud, stored));
  return writer.Finish(source.heading, fmt::format("`{}` ({})", source.file.string(), source.command));
}

ReportPlots WriteEncoderSweepPlots(const std::vector<SweepPoint>& points, std::size_t plane_latent_dim,
                                   double dimension_beta, const LatentPlotSource& source,
                                   const std::filesystem::path& out_dir, const ReportPlotOptions& options) {
  CheckOptions(options);
  const StoredRun stored = StoredRunOf(source);
  FigureWriter writer(out_dir, options);
  writer.Add(InformationPlaneFigure(points, plane_latent_dim, stored));
  writer.Add(LatentDimensionFigure(points, dimension_beta, stored));
  return writer.Finish(source.heading, fmt::format("`{}` ({})", source.file.string(), source.command));
}

}  // namespace eqbench::plots
