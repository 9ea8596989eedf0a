// The latent space's geometry: the anchor (Fermat-Weber point of the valid training latents, by
// Weiszfeld's iterations), the sliced 2-Wasserstein distance, and the other distances of the
// reward ablation (Euclidean, cosine, Mahalanobis, MMD). Plain C++: no LibTorch.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace eqbench::latent {

// Weiszfeld's iterations with Vardi and Zhang's rule for an iterate on a data point.
struct WeiszfeldOptions {
  double tolerance = 1e-6;  // stop when an iteration moves the point less than this (latent units)
  int max_iterations = 10000;
};

struct WeiszfeldResult {
  std::vector<double> point;
  int iterations = 0;
  bool converged = false;  // moved less than the tolerance, or a data point passed the optimality test
  bool on_data_point = false;
};

// The point minimizing the sum of Euclidean distances to `points` (row-major n x dim, n >= 1).
// Starts at the mean. Throws std::invalid_argument for sizes that do not fit or a non-finite value.
WeiszfeldResult FermatWeberPoint(std::span<const double> points, std::size_t dim, const WeiszfeldOptions& options = {});

// `count` unit vectors drawn uniformly on the sphere S^{dim-1} (normalized Gaussians) from `seed`,
// row-major count x dim.
std::vector<double> RandomProjections(std::size_t count, std::size_t dim, std::uint64_t seed);

// Squared 2-Wasserstein distance between the empirical distributions of two sets of reals (any
// sizes >= 1): the integral over t in (0, 1) of the squared difference of their quantile functions.
double Wasserstein2Squared1d(std::vector<double> a, std::vector<double> b);

// Sliced 2-Wasserstein distance between the empirical distributions of `a` (n x dim) and `b`
// (m x dim): ( (1/L) sum_j W2^2(u_j^T a, u_j^T b) )^{1/2} over the L rows u_j of `projections`
// (L x dim). For two single points it is ( (1/L) sum_j (u_j^T (a - b))^2 )^{1/2}.
double SlicedWasserstein2(std::span<const double> projections, std::size_t dim, std::span<const double> a,
                          std::span<const double> b);

enum class Distance { kSw2, kEuclidean, kCosine, kMahalanobis, kMmd };

std::string_view DistanceName(Distance distance);  // "sw2", "euclidean", "cosine", "mahalanobis", "mmd"
std::optional<Distance> DistanceFromName(std::string_view name);
std::vector<std::string> DistanceNames();

// What a model stores about its latent space (computed once after training, docs/latent.md).
struct LatentGeometry {
  std::size_t dim = 0;
  std::vector<double> anchor;            // dim: Fermat-Weber point of the valid training latents
  std::vector<double> projections;       // L x dim unit rows
  std::vector<double> valid_covariance;  // dim x dim: covariance of the valid training latents
  std::vector<double> mmd_reference;     // K x dim valid training latents for the MMD
  double mmd_bandwidth = 1.0;            // RBF kernel width h (median pairwise distance of the reference)

  // Computes everything from the deterministic latents of the training windows and their labels.
  // Throws std::invalid_argument when no window is valid.
  static LatentGeometry FromLatents(std::span<const double> latents, std::size_t dim,
                                    std::span<const unsigned char> valid, std::size_t projections,
                                    std::size_t mmd_reference, std::uint64_t seed);

  // True when the sizes agree and every value is finite; otherwise a one-line reason.
  bool IsValid(std::string* error) const;
};

// Distances of latents to the anchor, with what each needs precomputed (the Mahalanobis metric's
// Cholesky factor, the MMD's reference self-similarity).
class AnchorDistance {
 public:
  // Throws std::invalid_argument for an invalid geometry.
  explicit AnchorDistance(LatentGeometry geometry);

  const LatentGeometry& geometry() const { return geometry_; }

  // The distance of a latent `mean` (dim) to the anchor. kMmd needs the MC-dropout sample set
  // `samples` (M x dim) and compares it with the reference valid latents; the others use the mean.
  double operator()(Distance distance, std::span<const float> mean, std::span<const float> samples = {}) const;

  double Sw2(std::span<const float> mean) const;  // SW2 between the point and the anchor
  double Euclidean(std::span<const float> mean) const;
  double Cosine(std::span<const float> mean) const;       // 1 - cos(angle between mean and anchor)
  double Mahalanobis(std::span<const float> mean) const;  // under the valid latents' covariance
  double Mmd(std::span<const float> samples) const;       // sqrt of the biased MMD^2 with an RBF kernel

 private:
  LatentGeometry geometry_;
  std::vector<double> cholesky_;  // lower factor of the (ridged) valid covariance
  double reference_self_kernel_ = 0.0;
};

}  // namespace eqbench::latent
