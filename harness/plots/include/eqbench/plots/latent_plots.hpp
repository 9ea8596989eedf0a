// The latent proxy's figures (issue 5, Table III's paragraphs; docs/latent.md "Plots"), drawn by
// gnuplot as the report figures are (report_plots.hpp: NAME.gp, NAME*.dat, NAME.png, NAME.svg and an
// index.md in the folder; a missing gnuplot leaves the scripts and data and says so):
//   latent_projection_<encoder>  the held-out windows' latent means projected on their first two
//                                principal components, coloured by validity label, the anchor marked;
//   information_plane            I(Z;D_o) (upper bound) against I(Z;Y) (lower bound) of ib encoders
//                                trained with several beta;
//   latent_dimension             silhouette, accuracy, fidelity and I(Z;Y) of ib encoders against l.
// The callers (`eqbench encoder table`, `eqbench encoder sweep`) measure the encoders; this part
// only projects and draws, and needs no LibTorch.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "eqbench/plots/report_plots.hpp"

namespace eqbench::plots {

// One encoder's deterministic latent means of held-out windows, with their labels and its anchor.
struct LatentCloud {
  std::string name;            // file-stem part and title, e.g. "ib" (the objective latent:ib)
  std::size_t dim = 0;         // l
  std::vector<float> means;    // count x l, row-major
  std::vector<int> valid;      // per window: 1 valid (the true eye's mask verdict), 0 not
  std::vector<double> anchor;  // l
};

// The first two principal components of a cloud's means (centred on their mean, the anchor with
// them). Each axis's sign makes its largest-magnitude loading positive, so the figure is the same
// for the same latents. With l = 1 the second coordinate is 0.
struct PcaProjection {
  std::vector<double> points;  // count x 2
  double anchor[2] = {0.0, 0.0};
  double explained[2] = {0.0, 0.0};  // fraction of the total variance on each axis
};
// Throws std::invalid_argument for an empty cloud or sizes that do not match dim.
PcaProjection ProjectOnPrincipalPlane(const LatentCloud& cloud);

// One trained encoder of a sweep, measured on held-out windows (docs/latent.md "Encoder metrics").
struct SweepPoint {
  double beta = 0.0;
  std::size_t latent_dim = 0;
  double mi_zy_lower_bits = 0.0;
  double mi_zd_upper_bits = 0.0;
  double silhouette = 0.0;  // NaN where undefined
  double accuracy = 0.0;
  double fidelity = 0.0;  // Spearman rho of the proxy's and the eye's improvements
};

// Where the figures come from, named in every script's header and in index.md.
struct LatentPlotSource {
  std::filesystem::path file;  // the run's store or the sweep's summary
  std::string command;         // "eqbench encoder table", "eqbench encoder sweep"
  std::string heading;         // index.md's title
};

// One projection figure per cloud, into out_dir with its index.md. `options`: only gnuplot and
// gnuplot_timeout_s are read. Throws InputError for invalid options or an unwritable out_dir.
ReportPlots WriteLatentProjectionPlots(const std::vector<LatentCloud>& clouds, const LatentPlotSource& source,
                                       const std::filesystem::path& out_dir, const ReportPlotOptions& options = {});

// The information plane (the points at `plane_latent_dim`, ordered by beta) and the latent-dimension
// figure (the points at `dimension_beta`, ordered by l); a figure with fewer than two points is
// skipped, saying so. Same options and errors as above.
ReportPlots WriteEncoderSweepPlots(const std::vector<SweepPoint>& points, std::size_t plane_latent_dim,
                                   double dimension_beta, const LatentPlotSource& source,
                                   const std::filesystem::path& out_dir, const ReportPlotOptions& options = {});

}  // namespace eqbench::plots
