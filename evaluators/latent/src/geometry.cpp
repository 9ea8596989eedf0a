#include "eqbench/latent/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>

#include "eqbench/datasets/random.hpp"

namespace eqbench::latent {

namespace {

// Added to the valid latents' covariance (times its mean variance) so that the Mahalanobis metric
// exists when the latents span fewer than `dim` directions.
constexpr double kCovarianceRidge = 1e-6;

void CheckRows(std::span<const double> values, std::size_t dim, const char* what) {
  if (dim == 0) throw std::invalid_argument(fmt::format("{}: the dimension must be at least 1", what));
  if (values.empty() || values.size() % dim != 0)
    throw std::invalid_argument(
        fmt::format("{}: {} values are not a whole number (>= 1) of points of dimension {}", what, values.size(), dim));
  for (double v : values)
    if (!std::isfinite(v)) throw std::invalid_argument(fmt::format("{}: a coordinate is not finite", what));
}

double Norm(std::span<const double> v) {
  double sum = 0.0;
  for (double x : v) sum += x * x;
  return std::sqrt(sum);
}

template <typename A, typename B>
double SquaredDistance(std::span<const A> a, std::span<const B> b) {
  double sum = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double d = static_cast<double>(a[k]) - static_cast<double>(b[k]);
    sum += d * d;
  }
  return sum;
}

}  // namespace

WeiszfeldResult FermatWeberPoint(std::span<const double> points, std::size_t dim, const WeiszfeldOptions& options) {
  CheckRows(points, dim, "FermatWeberPoint");
  const std::size_t n = points.size() / dim;
  auto point = [&](std::size_t j) { return points.subspan(j * dim, dim); };
  WeiszfeldResult result;
  result.point.assign(dim, 0.0);
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t k = 0; k < dim; ++k) result.point[k] += point(j)[k] / static_cast<double>(n);

  std::vector<double> weighted(dim);  // sum of z_j / d_j over the points away from y
  std::vector<double> pull(dim);      // sum of (z_j - y) / d_j: minus the gradient away from data points
  for (; result.iterations < options.max_iterations; ++result.iterations) {
    std::vector<double>& y = result.point;
    std::fill(weighted.begin(), weighted.end(), 0.0);
    std::fill(pull.begin(), pull.end(), 0.0);
    double inverse_sum = 0.0;
    double coincident = 0.0;  // eta: how many data points y sits on (within the tolerance)
    for (std::size_t j = 0; j < n; ++j) {
      const double d = std::sqrt(SquaredDistance(point(j), std::span<const double>(y)));
      if (d <= options.tolerance) {
        coincident += 1.0;
        continue;
      }
      inverse_sum += 1.0 / d;
      for (std::size_t k = 0; k < dim; ++k) {
        weighted[k] += point(j)[k] / d;
        pull[k] += (point(j)[k] - y[k]) / d;
      }
    }
    result.on_data_point = coincident > 0.0;
    if (inverse_sum == 0.0) {  // every point coincides with y
      result.converged = true;
      break;
    }
    std::vector<double> next(dim);
    for (std::size_t k = 0; k < dim; ++k) next[k] = weighted[k] / inverse_sum;
    if (result.on_data_point) {
      // Vardi and Zhang (2000): a data point carrying weight eta is the median when the pull of the
      // others is at most eta; otherwise step off it towards the Weiszfeld point.
      const double r = Norm(pull);
      if (r <= coincident) {
        result.converged = true;
        break;
      }
      const double keep = std::min(1.0, coincident / r);
      for (std::size_t k = 0; k < dim; ++k) next[k] = (1.0 - keep) * next[k] + keep * y[k];
    }
    const double step = std::sqrt(SquaredDistance(std::span<const double>(next), std::span<const double>(y)));
    y = std::move(next);
    if (step < options.tolerance) {
      result.converged = true;
      ++result.iterations;
      break;
    }
  }
  return result;
}

std::vector<double> RandomProjections(std::size_t count, std::size_t dim, std::uint64_t seed) {
  if (count == 0 || dim == 0) throw std::invalid_argument("RandomProjections: count and dim must be at least 1");
  Rng rng(StreamSeed(seed, 0, "latent-projections"));
  std::vector<double> rows(count * dim);
  for (std::size_t j = 0; j < count; ++j) {
    const std::span<double> row(rows.data() + j * dim, dim);
    double norm = 0.0;
    while (norm < 1e-12) {  // a zero Gaussian vector has probability 0; redraw it anyway
      for (double& x : row) x = rng.Normal();
      norm = Norm(row);
    }
    for (double& x : row) x /= norm;
  }
  return rows;
}

double Wasserstein2Squared1d(std::vector<double> a, std::vector<double> b) {
  if (a.empty() || b.empty()) throw std::invalid_argument("Wasserstein2Squared1d: both sets need a point");
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  // Walk the merged breakpoints i/n and j/m of the two quantile functions, in integers (i+1)m vs
  // (j+1)n so that equal breakpoints are found exactly.
  const std::size_t n = a.size();
  const std::size_t m = b.size();
  std::size_t i = 0;
  std::size_t j = 0;
  std::size_t t = 0;  // the current breakpoint, in units of 1 / (n m)
  double sum = 0.0;
  while (i < n && j < m) {
    const std::size_t next = std::min((i + 1) * m, (j + 1) * n);
    const double d = a[i] - b[j];
    sum += static_cast<double>(next - t) * d * d;
    t = next;
    if ((i + 1) * m == next) ++i;
    if ((j + 1) * n == next) ++j;
  }
  return sum / static_cast<double>(n * m);
}

double SlicedWasserstein2(std::span<const double> projections, std::size_t dim, std::span<const double> a,
                          std::span<const double> b) {
  CheckRows(projections, dim, "SlicedWasserstein2 projections");
  CheckRows(a, dim, "SlicedWasserstein2 a");
  CheckRows(b, dim, "SlicedWasserstein2 b");
  const std::size_t directions = projections.size() / dim;
  auto project = [dim](std::span<const double> u, std::span<const double> set) {
    std::vector<double> out(set.size() / dim);
    for (std::size_t i = 0; i < out.size(); ++i)
      out[i] = std::inner_product(u.begin(), u.end(), set.begin() + static_cast<std::ptrdiff_t>(i * dim), 0.0);
    return out;
  };
  double sum = 0.0;
  for (std::size_t j = 0; j < directions; ++j) {
    const std::span<const double> u = projections.subspan(j * dim, dim);
    sum += Wasserstein2Squared1d(project(u, a), project(u, b));
  }
  return std::sqrt(sum / static_cast<double>(directions));
}

std::string_view DistanceName(Distance distance) {
  switch (distance) {
    case Distance::kSw2: return "sw2";
    case Distance::kEuclidean: return "euclidean";
    case Distance::kCosine: return "cosine";
    case Distance::kMahalanobis: return "mahalanobis";
    case Distance::kMmd: return "mmd";
  }
  return "?";
}

std::optional<Distance> DistanceFromName(std::string_view name) {
  for (Distance d : {Distance::kSw2, Distance::kEuclidean, Distance::kCosine, Distance::kMahalanobis, Distance::kMmd})
    if (DistanceName(d) == name) return d;
  return std::nullopt;
}

std::vector<std::string> DistanceNames() {
  std::vector<std::string> names;
  for (Distance d : {Distance::kSw2, Distance::kEuclidean, Distance::kCosine, Distance::kMahalanobis, Distance::kMmd})
    names.emplace_back(DistanceName(d));
  return names;
}

LatentGeometry LatentGeometry::FromLatents(std::span<const double> latents, std::size_t dim,
                                           std::span<const unsigned char> valid, std::size_t projections,
                                           std::size_t mmd_reference, std::uint64_t seed) {
  CheckRows(latents, dim, "LatentGeometry");
  if (latents.size() / dim != valid.size())
    throw std::invalid_argument(
        fmt::format("LatentGeometry: {} latents for {} labels", latents.size() / dim, valid.size()));
  std::vector<double> valid_latents;
  for (std::size_t i = 0; i < valid.size(); ++i)
    if (valid[i] != 0)
      valid_latents.insert(valid_latents.end(), latents.begin() + static_cast<std::ptrdiff_t>(i * dim),
                           latents.begin() + static_cast<std::ptrdiff_t>((i + 1) * dim));
  if (valid_latents.empty()) throw std::invalid_argument("LatentGeometry: no training window is valid (no anchor)");
  const std::size_t n = valid_latents.size() / dim;

  LatentGeometry g;
  g.dim = dim;
  g.anchor = FermatWeberPoint(valid_latents, dim).point;
  g.projections = RandomProjections(projections, dim, seed);

  std::vector<double> mean(dim, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < dim; ++k) mean[k] += valid_latents[i * dim + k] / static_cast<double>(n);
  g.valid_covariance.assign(dim * dim, 0.0);
  const double norm = n > 1 ? static_cast<double>(n - 1) : 1.0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t a = 0; a < dim; ++a)
      for (std::size_t b = 0; b < dim; ++b)
        g.valid_covariance[a * dim + b] +=
            (valid_latents[i * dim + a] - mean[a]) * (valid_latents[i * dim + b] - mean[b]) / norm;

  // The MMD reference: a uniform sample of the valid latents without replacement (all when few).
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  Rng rng(StreamSeed(seed, 0, "latent-mmd-reference"));
  const std::size_t keep = std::min(n, std::max<std::size_t>(mmd_reference, 1));
  for (std::size_t i = 0; i < keep; ++i) {
    const std::size_t pick = i + static_cast<std::size_t>(rng.Uniform() * static_cast<double>(n - i));
    std::swap(order[i], order[std::min(pick, n - 1)]);
    g.mmd_reference.insert(g.mmd_reference.end(), valid_latents.begin() + static_cast<std::ptrdiff_t>(order[i] * dim),
                           valid_latents.begin() + static_cast<std::ptrdiff_t>((order[i] + 1) * dim));
  }
  // The median heuristic for the RBF width: the median distance between reference points.
  std::vector<double> distances;
  for (std::size_t i = 0; i < keep; ++i)
    for (std::size_t j = i + 1; j < keep; ++j)
      distances.push_back(std::sqrt(SquaredDistance(std::span<const double>(g.mmd_reference).subspan(i * dim, dim),
                                                    std::span<const double>(g.mmd_reference).subspan(j * dim, dim))));
  if (!distances.empty()) {
    std::nth_element(distances.begin(), distances.begin() + static_cast<std::ptrdiff_t>(distances.size() / 2),
                     distances.end());
    g.mmd_bandwidth = distances[distances.size() / 2];
  }
  if (!(g.mmd_bandwidth > 1e-9)) g.mmd_bandwidth = 1.0;  // coincident reference points: any width
  return g;
}

bool LatentGeometry::IsValid(std::string* error) const {
  auto fail = [error](std::string message) {
    if (error) *error = std::move(message);
    return false;
  };
  if (dim == 0) return fail("latent dimension 0");
  if (anchor.size() != dim) return fail(fmt::format("the anchor has {} values, not {}", anchor.size(), dim));
  if (projections.empty() || projections.size() % dim != 0)
    return fail(fmt::format("{} projection values are not whole directions of dimension {}", projections.size(), dim));
  if (valid_covariance.size() != dim * dim) return fail("the covariance is not dim x dim");
  if (mmd_reference.empty() || mmd_reference.size() % dim != 0) return fail("the MMD reference is not whole points");
  if (!(mmd_bandwidth > 0.0 && std::isfinite(mmd_bandwidth))) return fail("the MMD bandwidth is not positive");
  for (const std::vector<double>* values : {&anchor, &projections, &valid_covariance, &mmd_reference})
    for (double v : *values)
      if (!std::isfinite(v)) return fail("a geometry value is not finite");
  for (std::size_t j = 0; j < projections.size() / dim; ++j) {
    if (std::abs(Norm(std::span<const double>(projections).subspan(j * dim, dim)) - 1.0) > 1e-9)
      return fail(fmt::format("projection {} is not a unit vector", j));
  }
  return true;
}

AnchorDistance::AnchorDistance(LatentGeometry geometry) : geometry_(std::move(geometry)) {
  std::string error;
  if (!geometry_.IsValid(&error)) throw std::invalid_argument("latent geometry: " + error);
  const std::size_t dim = geometry_.dim;
  // Cholesky factor of covariance + ridge * (mean variance) * I.
  double trace = 0.0;
  for (std::size_t k = 0; k < dim; ++k) trace += geometry_.valid_covariance[k * dim + k];
  const double ridge = kCovarianceRidge * std::max(trace / static_cast<double>(dim), 1e-12);
  cholesky_.assign(dim * dim, 0.0);
  for (std::size_t i = 0; i < dim; ++i) {
    for (std::size_t j = 0; j <= i; ++j) {
      double sum = geometry_.valid_covariance[i * dim + j] + (i == j ? ridge : 0.0);
      for (std::size_t k = 0; k < j; ++k) sum -= cholesky_[i * dim + k] * cholesky_[j * dim + k];
      if (i == j) {
        if (!(sum > 0.0)) throw std::invalid_argument("latent geometry: the valid covariance is not positive definite");
        cholesky_[i * dim + i] = std::sqrt(sum);
      } else {
        cholesky_[i * dim + j] = sum / cholesky_[j * dim + j];
      }
    }
  }
  const std::size_t k = geometry_.mmd_reference.size() / dim;
  const std::span<const double> reference(geometry_.mmd_reference);
  const double inv_two_h2 = 1.0 / (2.0 * geometry_.mmd_bandwidth * geometry_.mmd_bandwidth);
  double sum = 0.0;
  for (std::size_t a = 0; a < k; ++a)
    for (std::size_t b = 0; b < k; ++b)
      sum += std::exp(-SquaredDistance(reference.subspan(a * dim, dim), reference.subspan(b * dim, dim)) * inv_two_h2);
  reference_self_kernel_ = sum / static_cast<double>(k * k);
}

double AnchorDistance::operator()(Distance distance, std::span<const float> mean,
                                  std::span<const float> samples) const {
  switch (distance) {
    case Distance::kSw2: return Sw2(mean);
    case Distance::kEuclidean: return Euclidean(mean);
    case Distance::kCosine: return Cosine(mean);
    case Distance::kMahalanobis: return Mahalanobis(mean);
    case Distance::kMmd: return Mmd(samples);
  }
  return std::nan("");
}

double AnchorDistance::Sw2(std::span<const float> mean) const {
  // Both arguments are points: each projection's W2 is the distance of the projected points.
  const std::size_t dim = geometry_.dim;
  const std::size_t directions = geometry_.projections.size() / dim;
  double sum = 0.0;
  for (std::size_t j = 0; j < directions; ++j) {
    double projected = 0.0;
    for (std::size_t k = 0; k < dim; ++k)
      projected += geometry_.projections[j * dim + k] * (static_cast<double>(mean[k]) - geometry_.anchor[k]);
    sum += projected * projected;
  }
  return std::sqrt(sum / static_cast<double>(directions));
}

double AnchorDistance::Euclidean(std::span<const float> mean) const {
  return std::sqrt(SquaredDistance(mean, std::span<const double>(geometry_.anchor)));
}

double AnchorDistance::Cosine(std::span<const float> mean) const {
  double dot = 0.0;
  double mean_norm = 0.0;
  for (std::size_t k = 0; k < geometry_.dim; ++k) {
    dot += static_cast<double>(mean[k]) * geometry_.anchor[k];
    mean_norm += static_cast<double>(mean[k]) * mean[k];
  }
  const double norms = std::sqrt(mean_norm) * Norm(geometry_.anchor);
  return norms > 0.0 ? 1.0 - dot / norms : 1.0;  // the zero vector has no direction: as if orthogonal
}

double AnchorDistance::Mahalanobis(std::span<const float> mean) const {
  // ||L^{-1} (x - c)||_2 with Sigma = L L^T, by forward substitution.
  const std::size_t dim = geometry_.dim;
  std::vector<double> y(dim);
  double sum = 0.0;
  for (std::size_t i = 0; i < dim; ++i) {
    double v = static_cast<double>(mean[i]) - geometry_.anchor[i];
    for (std::size_t k = 0; k < i; ++k) v -= cholesky_[i * dim + k] * y[k];
    y[i] = v / cholesky_[i * dim + i];
    sum += y[i] * y[i];
  }
  return std::sqrt(sum);
}

double AnchorDistance::Mmd(std::span<const float> samples) const {
  const std::size_t dim = geometry_.dim;
  if (samples.empty() || samples.size() % dim != 0)
    throw std::invalid_argument("AnchorDistance::Mmd: needs the MC-dropout samples (M x dim)");
  const std::size_t m = samples.size() / dim;
  const std::size_t k = geometry_.mmd_reference.size() / dim;
  const std::span<const double> reference(geometry_.mmd_reference);
  const double inv_two_h2 = 1.0 / (2.0 * geometry_.mmd_bandwidth * geometry_.mmd_bandwidth);
  double self = static_cast<double>(m);  // k(x, x) = 1; the kernel is symmetric
  for (std::size_t a = 0; a < m; ++a)
    for (std::size_t b = a + 1; b < m; ++b)
      self +=
          2.0 * std::exp(-SquaredDistance(samples.subspan(a * dim, dim), samples.subspan(b * dim, dim)) * inv_two_h2);
  double cross = 0.0;
  for (std::size_t a = 0; a < m; ++a)
    for (std::size_t b = 0; b < k; ++b)
      cross += std::exp(-SquaredDistance(samples.subspan(a * dim, dim), reference.subspan(b * dim, dim)) * inv_two_h2);
  const double mmd2 =
      self / static_cast<double>(m * m) + reference_self_kernel_ - 2.0 * cross / static_cast<double>(m * k);
  return std::sqrt(std::max(0.0, mmd2));
}

}  // namespace eqbench::latent
