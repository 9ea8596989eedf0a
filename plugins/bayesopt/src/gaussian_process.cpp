#include "eqbench/bayesopt/gaussian_process.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include <ceres/first_order_function.h>
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>

namespace eqbench::bayesopt {
namespace {

const double kSqrt5 = std::sqrt(5.0);
const double kLogSqrt2Pi = 0.5 * std::log(2.0 * std::numbers::pi);
// Posterior variances (standardized) are floored here: at an observed point of a noise-free model
// rounding can make them 0 or negative, and log EI needs log σ.
constexpr double kMinVariance = 1e-12;
// Below z = −kTailStart, log h(z) comes from its asymptotic series: the direct formula cancels
// (h ≈ φ(z)/z² is far smaller than z Φ(z) and φ(z)) and then underflows.
constexpr double kTailStart = 25.0;

// Matérn 5/2 as a function of the scaled distance r: f(r) = (1 + √5 r + 5/3 r²) exp(−√5 r). With
// g(r) = 5/3 (1 + √5 r) exp(−√5 r), f'(r) = −r g(r): the derivatives of the kernel with respect to
// a log length-scale and to a coordinate have no 1/r singularity at r = 0. g is computed as
// f · g/f, the ratio without the exponential, from kernel values already at hand.
double MaternShape(double r) { return (1.0 + kSqrt5 * r + 5.0 / 3.0 * r * r) * std::exp(-kSqrt5 * r); }
double MaternSlopeOverShape(double r) {
  return 5.0 / 3.0 * (1.0 + kSqrt5 * r) / (1.0 + kSqrt5 * r + 5.0 / 3.0 * r * r);
}

Eigen::VectorXd InverseLengthScales(const Eigen::VectorXd& theta, Eigen::Index dim) {
  return (-theta.head(dim).array()).exp().matrix();
}

// Points divided by their length-scales, per coordinate: distances in these units are r.
Eigen::MatrixXd Scaled(const Eigen::MatrixXd& points, const Eigen::VectorXd& inverse_length_scales) {
  return (points.array().colwise() * inverse_length_scales.array()).matrix();
}

// Distances r_ij between the columns of two matrices of scaled points, into `r`, as
// √(|a_i|² + |b_j|² − 2 a_i·b_j): one matrix product. Its rounding near r = 0 does not matter
// (the kernel is flat there: f(r) = 1 − 5/6 r² + ...).
void Distances(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, Eigen::MatrixXd& r) {
  r.resize(a.cols(), b.cols());
  r.noalias() = -2.0 * a.transpose() * b;
  r.colwise() += a.colwise().squaredNorm().transpose();
  r.rowwise() += b.colwise().squaredNorm();
  r = r.cwiseMax(0.0).cwiseSqrt();
}

// s² f(r), elementwise, into `k`.
void KernelFromDistances(const Eigen::MatrixXd& r, double signal_variance, Eigen::MatrixXd& k) {
  k = signal_variance * r.unaryExpr([](double x) { return MaternShape(x); });
}

// The cross-kernel between two matrices of scaled points.
Eigen::MatrixXd CrossKernel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double signal_variance) {
  Eigen::MatrixXd r;
  Distances(a, b, r);
  Eigen::MatrixXd k;
  KernelFromDistances(r, signal_variance, k);
  return k;
}

// K_y⁻¹ = L⁻ᵀ L⁻¹ from the Cholesky factor L, by the two recursive triangular steps of LAPACK's
// potri (n³/3 operations, where solving against the identity takes n³: the likelihood gradient is
// most of a fit, and this is most of the gradient). Both work in place on the lower triangle.
constexpr Eigen::Index kDirectBlock = 24;  // below this, plain triangular solves and products

// A lower-triangular L to L⁻¹: [A 0; B C]⁻¹ = [A⁻¹ 0; −C⁻¹ B A⁻¹ C⁻¹].
void InvertLowerTriangular(Eigen::Ref<Eigen::MatrixXd> l) {
  const Eigen::Index n = l.rows();
  if (n <= kDirectBlock) {
    Eigen::MatrixXd inverse = Eigen::MatrixXd::Identity(n, n);
    l.triangularView<Eigen::Lower>().solveInPlace(inverse);
    l.triangularView<Eigen::Lower>() = inverse;
    return;
  }
  const Eigen::Index h = n / 2;
  auto b = l.bottomLeftCorner(n - h, h);
  l.bottomRightCorner(n - h, n - h).triangularView<Eigen::Lower>().solveInPlace(b);  // C⁻¹ B
  InvertLowerTriangular(l.topLeftCorner(h, h));
  b = -(b * l.topLeftCorner(h, h).triangularView<Eigen::Lower>());  // −C⁻¹ B A⁻¹
  InvertLowerTriangular(l.bottomRightCorner(n - h, n - h));
}

// A lower-triangular M to the lower triangle of Mᵀ M: [P 0; Q R] gives [PᵀP + QᵀQ, ·; RᵀQ, RᵀR].
void LowerTransposeTimesLower(Eigen::Ref<Eigen::MatrixXd> m) {
  const Eigen::Index n = m.rows();
  if (n <= kDirectBlock) {
    const Eigen::MatrixXd lower = m.triangularView<Eigen::Lower>();
    m.triangularView<Eigen::Lower>() = lower.transpose() * lower;
    return;
  }
  const Eigen::Index h = n / 2;
  auto q = m.bottomLeftCorner(n - h, h);
  LowerTransposeTimesLower(m.topLeftCorner(h, h));
  m.topLeftCorner(h, h).selfadjointView<Eigen::Lower>().rankUpdate(q.transpose());
  q = m.bottomRightCorner(n - h, n - h).triangularView<Eigen::Lower>().transpose() * q;
  LowerTransposeTimesLower(m.bottomRightCorner(n - h, n - h));
}

// Sigmoid change of variables between the box [lower, upper] and the unconstrained u of L-BFGS.
struct BoxTransform {
  const Eigen::VectorXd& lower;
  const Eigen::VectorXd& upper;

  Eigen::VectorXd Theta(const double* u, Eigen::VectorXd* dtheta_du = nullptr) const {
    const Eigen::Index n = lower.size();
    Eigen::VectorXd theta(n);
    if (dtheta_du) dtheta_du->resize(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      const double s = 1.0 / (1.0 + std::exp(-u[j]));
      theta[j] = lower[j] + (upper[j] - lower[j]) * s;
      if (dtheta_du) (*dtheta_du)[j] = (upper[j] - lower[j]) * s * (1.0 - s);
    }
    return theta;
  }

  // u of a start, clamped a little inside the box (the sigmoid never reaches its ends).
  Eigen::VectorXd U(const Eigen::VectorXd& theta) const {
    Eigen::VectorXd u(theta.size());
    for (Eigen::Index j = 0; j < theta.size(); ++j) {
      const double p = std::clamp((theta[j] - lower[j]) / (upper[j] - lower[j]), 1e-3, 1.0 - 1e-3);
      u[j] = std::log(p / (1.0 - p));
    }
    return u;
  }
};

// −log p(y | theta(u)) for Ceres, which minimizes.
class NegativeLogLikelihood final : public ceres::FirstOrderFunction {
 public:
  NegativeLogLikelihood(const Eigen::MatrixXd& points, const Eigen::VectorXd& y, BoxTransform box)
      : points_(points), y_(y), box_(box) {}

  bool Evaluate(const double* u, double* cost, double* gradient) const override {
    Eigen::VectorXd dtheta_du;
    const Eigen::VectorXd theta = box_.Theta(u, gradient ? &dtheta_du : nullptr);
    Eigen::VectorXd dlml_dtheta;
    const std::optional<double> lml =
        LogMarginalLikelihood(points_, y_, theta, gradient ? &dlml_dtheta : nullptr, workspace_);
    if (!lml || !std::isfinite(*lml)) return false;
    *cost = -*lml;
    if (gradient)
      for (Eigen::Index j = 0; j < theta.size(); ++j) gradient[j] = -dlml_dtheta[j] * dtheta_du[j];
    return true;
  }

  int NumParameters() const override { return static_cast<int>(box_.lower.size()); }

  std::optional<double> LogLikelihoodAt(const Eigen::VectorXd& theta) const {
    return LogMarginalLikelihood(points_, y_, theta, nullptr, workspace_);
  }

 private:
  const Eigen::MatrixXd& points_;
  const Eigen::VectorXd& y_;
  BoxTransform box_;
  mutable LikelihoodWorkspace workspace_;  // Ceres evaluates through a const function
};

}  // namespace

Standardized Standardize(const Eigen::VectorXd& y) {
  Standardized s;
  s.mean = y.size() > 0 ? y.mean() : 0.0;
  const double spread = y.size() > 0 ? std::sqrt((y.array() - s.mean).square().mean()) : 0.0;
  // Equal values up to rounding do not spread: keep the scale at 1 rather than blow rounding up.
  s.scale = spread > 1e-12 * std::max(1.0, std::abs(s.mean)) ? spread : 1.0;
  s.values = (y.array() - s.mean) / s.scale;
  return s;
}

Eigen::MatrixXd KernelMatrix(const Eigen::MatrixXd& points, const Eigen::VectorXd& theta) {
  const Eigen::Index dim = points.rows();
  const Eigen::MatrixXd scaled = Scaled(points, InverseLengthScales(theta, dim));
  Eigen::MatrixXd k = CrossKernel(scaled, scaled, std::exp(theta[SignalIndex(dim)]));
  k.diagonal().array() += std::exp(theta[NoiseIndex(dim)]);
  return k;
}

std::optional<double> FactorizeWithJitter(const Eigen::MatrixXd& matrix, Eigen::LLT<Eigen::MatrixXd>& llt) {
  if (!matrix.allFinite()) return std::nullopt;  // Eigen's LLT lets NaN through as a "success"
  llt.compute(matrix);
  if (llt.info() == Eigen::Success) return 0.0;
  const double mean_diagonal = matrix.diagonal().mean();
  for (double relative = 1e-10; relative < 2e-4; relative *= 10.0) {
    const double jitter = relative * mean_diagonal;
    llt.compute(matrix + jitter * Eigen::MatrixXd::Identity(matrix.rows(), matrix.cols()));
    if (llt.info() == Eigen::Success) return jitter;
  }
  return std::nullopt;
}

std::optional<double> LogMarginalLikelihood(const Eigen::MatrixXd& points, const Eigen::VectorXd& y,
                                            const Eigen::VectorXd& theta, Eigen::VectorXd* gradient) {
  LikelihoodWorkspace workspace;
  return LogMarginalLikelihood(points, y, theta, gradient, workspace);
}

std::optional<double> LogMarginalLikelihood(const Eigen::MatrixXd& points, const Eigen::VectorXd& y,
                                            const Eigen::VectorXd& theta, Eigen::VectorXd* gradient,
                                            LikelihoodWorkspace& workspace) {
  const Eigen::Index dim = points.rows();
  const Eigen::Index n = points.cols();
  const Eigen::MatrixXd scaled = Scaled(points, InverseLengthScales(theta, dim));
  const double signal_variance = std::exp(theta[SignalIndex(dim)]);
  const double noise_variance = std::exp(theta[NoiseIndex(dim)]);
  Eigen::MatrixXd& r = workspace.distances;
  Distances(scaled, scaled, r);
  KernelFromDistances(r, signal_variance, workspace.kernel);
  workspace.kernel.diagonal().array() += noise_variance;

  Eigen::LLT<Eigen::MatrixXd>& llt = workspace.llt;
  if (!FactorizeWithJitter(workspace.kernel, llt)) return std::nullopt;
  const Eigen::VectorXd alpha = llt.solve(y);
  const double log_determinant_half = llt.matrixLLT().diagonal().array().log().sum();
  const double lml = -0.5 * y.dot(alpha) - log_determinant_half - static_cast<double>(n) * kLogSqrt2Pi;
  if (!gradient) return lml;

  // With W = α αᵀ − K_y⁻¹, each gradient entry is ½ Σ_ij W_ij ∂K_ij/∂θ_j, summed over the
  // symmetric W by its lower triangle (off-diagonal pairs twice; on the diagonal r = 0, so only s²
  // and σ_n² count there).
  Eigen::MatrixXd& inverse = workspace.inverse;  // its lower triangle only
  inverse.resize(n, n);
  inverse.triangularView<Eigen::Lower>() = llt.matrixL();
  inverse.triangularView<Eigen::StrictlyUpper>().setZero();
  InvertLowerTriangular(inverse);
  LowerTransposeTimesLower(inverse);
  const double trace_w = alpha.squaredNorm() - inverse.trace();
  gradient->setZero(dim + 2);
  double signal = trace_w * signal_variance;
  const Eigen::MatrixXd& k = workspace.kernel;  // off the diagonal, s² f(r_ij)
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double w = alpha[i] * alpha[j] - inverse(i, j);
      signal += 2.0 * w * k(i, j);
      const double weight = 2.0 * w * k(i, j) * MaternSlopeOverShape(r(i, j));
      gradient->head(dim) += weight * (scaled.col(i) - scaled.col(j)).cwiseAbs2();
    }
  }
  (*gradient)[SignalIndex(dim)] = signal;
  (*gradient)[NoiseIndex(dim)] = trace_w * noise_variance;
  *gradient *= 0.5;
  return lml;
}

HyperparameterFit FitHyperparameters(const Eigen::MatrixXd& points, const Eigen::VectorXd& y,
                                     const Eigen::MatrixXd& starts, const HyperparameterFitOptions& options) {
  const BoxTransform box{options.lower, options.upper};
  ceres::GradientProblemSolver::Options solver_options;
  solver_options.line_search_direction_type = ceres::LBFGS;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.logging_type = ceres::SILENT;
  std::string error;
  if (!solver_options.IsValid(&error)) throw std::invalid_argument("FitHyperparameters: " + error);

  HyperparameterFit fit;
  fit.log_likelihood = -std::numeric_limits<double>::infinity();
  // The problem owns its function; one problem serves every start.
  auto* likelihood = new NegativeLogLikelihood(points, y, box);
  const ceres::GradientProblem problem(likelihood);
  for (Eigen::Index s = 0; s < starts.cols(); ++s) {
    Eigen::VectorXd u = box.U(starts.col(s));
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(solver_options, problem, u.data(), &summary);
    fit.iterations += static_cast<int>(summary.iterations.size());
    // Judged by the likelihood at the point returned, whatever the termination: Ceres returns the
    // best point it reached even when a line search fails.
    const Eigen::VectorXd theta = box.Theta(u.data());
    const std::optional<double> lml = likelihood->LogLikelihoodAt(theta);
    if (lml && std::isfinite(*lml) && *lml > fit.log_likelihood) {
      fit.theta = theta;
      fit.log_likelihood = *lml;
      fit.found = true;
    }
  }
  return fit;
}

double LogExpectedImprovementFactor(double z, double* derivative) {
  if (z > -kTailStart) {
    const double cdf = 0.5 * std::erfc(-z / std::numbers::sqrt2);
    const double pdf = std::exp(-0.5 * z * z - kLogSqrt2Pi);
    const double h = z * cdf + pdf;
    if (derivative) *derivative = cdf / h;
    return std::log(h);
  }
  // h(z) = φ(z) S(t), t = −z, S(t) = 1/t² − 3/t⁴ + 15/t⁶ − 105/t⁸ + 945/t¹⁰ (relative error ~1e-10 here).
  const double t = -z;
  const double q = 1.0 / (t * t);
  const double series = q * (1.0 + q * (-3.0 + q * (15.0 + q * (-105.0 + q * 945.0))));
  const double series_slope = -q / t * (2.0 + q * (-12.0 + q * (90.0 + q * (-840.0 + q * 9450.0))));  // dS/dt
  if (derivative) *derivative = t - series_slope / series;  // d/dz [−z²/2 + log S(−z)]
  return -0.5 * z * z - kLogSqrt2Pi + std::log(series);
}

GaussianProcess::GaussianProcess(Eigen::MatrixXd points, const Eigen::VectorXd& values, Eigen::VectorXd theta)
    : points_(std::move(points)), theta_(std::move(theta)) {
  const Eigen::Index dim = points_.rows();
  if (points_.cols() == 0 || values.size() != points_.cols() || theta_.size() != dim + 2)
    throw std::invalid_argument("GaussianProcess: " + std::to_string(points_.cols()) + " points of dimension " +
                                std::to_string(dim) + ", " + std::to_string(values.size()) + " values and " +
                                std::to_string(theta_.size()) + " hyperparameters");
  const Standardized standardized = Standardize(values);
  mean_ = standardized.mean;
  scale_ = standardized.scale;
  best_standardized_ = standardized.values.maxCoeff();
  inverse_length_scales_ = InverseLengthScales(theta_, dim);
  scaled_points_ = Scaled(points_, inverse_length_scales_);
  signal_variance_ = std::exp(theta_[SignalIndex(dim)]);
  const std::optional<double> jitter = FactorizeWithJitter(KernelMatrix(points_, theta_), llt_);
  if (!jitter) throw std::runtime_error("GaussianProcess: the kernel matrix does not factorize, even with jitter");
  jitter_ = *jitter;
  alpha_ = llt_.solve(standardized.values);
}

void GaussianProcess::StandardizedPosterior(const Eigen::MatrixXd& candidates, Eigen::VectorXd& mean,
                                            Eigen::VectorXd& variance) const {
  // In blocks of candidates: the n × block matrices stay small and in cache.
  constexpr Eigen::Index kBlock = 64;
  const Eigen::Index m = candidates.cols();
  mean.resize(m);
  variance.resize(m);
  Eigen::MatrixXd cross;
  for (Eigen::Index start = 0; start < m; start += kBlock) {
    const Eigen::Index count = std::min(kBlock, m - start);
    const Eigen::MatrixXd scaled = Scaled(candidates.middleCols(start, count), inverse_length_scales_);
    cross = CrossKernel(scaled_points_, scaled, signal_variance_);  // n × count
    mean.segment(start, count).noalias() = cross.transpose() * alpha_;
    llt_.matrixL().solveInPlace(cross);
    variance.segment(start, count) =
        (signal_variance_ - cross.colwise().squaredNorm().transpose().array()).max(kMinVariance).matrix();
  }
}

GaussianProcess::Posterior GaussianProcess::Predict(const Eigen::MatrixXd& candidates) const {
  Posterior posterior;
  StandardizedPosterior(candidates, posterior.mean, posterior.variance);
  posterior.mean = (posterior.mean.array() * scale_ + mean_).matrix();
  posterior.variance *= scale_ * scale_;
  return posterior;
}

Eigen::VectorXd GaussianProcess::LogExpectedImprovement(const Eigen::MatrixXd& candidates, double margin) const {
  Eigen::VectorXd mean;
  Eigen::VectorXd variance;
  StandardizedPosterior(candidates, mean, variance);
  Eigen::VectorXd log_ei(candidates.cols());
  for (Eigen::Index j = 0; j < candidates.cols(); ++j) {
    const double sigma = std::sqrt(variance[j]);
    log_ei[j] = std::log(sigma) + LogExpectedImprovementFactor((mean[j] - best_standardized_ - margin) / sigma);
  }
  return log_ei;
}

double GaussianProcess::LogExpectedImprovement(const double* point, double margin, double* gradient) const {
  const Eigen::Index dim = points_.rows();
  const Eigen::Index n = points_.cols();
  const Eigen::Map<const Eigen::VectorXd> x(point, dim);
  // k_i = s² f(r_i) and, for the gradient, ∂k_i/∂x = −s² g(r_i) (x − x_i) / ℓ².
  const Eigen::MatrixXd offsets =
      (-scaled_points_).colwise() + x.cwiseProduct(inverse_length_scales_);  // (x − x_i) / ℓ
  Eigen::VectorXd k(n);
  Eigen::VectorXd slope(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double r = offsets.col(i).norm();
    k[i] = signal_variance_ * MaternShape(r);
    slope[i] = k[i] * MaternSlopeOverShape(r);
  }
  const double mean = k.dot(alpha_);
  const Eigen::VectorXd v = llt_.matrixL().solve(k);
  const double raw_variance = signal_variance_ - v.squaredNorm();
  const double variance = std::max(raw_variance, kMinVariance);
  const double sigma = std::sqrt(variance);
  const double z = (mean - best_standardized_ - margin) / sigma;
  double dlogh_dz = 0.0;
  const double log_ei = std::log(sigma) + LogExpectedImprovementFactor(z, gradient ? &dlogh_dz : nullptr);
  if (!gradient) return log_ei;

  // ∂x_m of (x_m − x_im)/ℓ_m² is offsets(m, i)/ℓ_m: one more 1/ℓ_m on the whole column sum.
  const Eigen::VectorXd dmean = -(offsets * slope.cwiseProduct(alpha_)).cwiseProduct(inverse_length_scales_);
  Eigen::VectorXd dvariance = Eigen::VectorXd::Zero(dim);
  if (raw_variance > kMinVariance) {
    const Eigen::VectorXd w = llt_.matrixU().solve(v);  // K_y⁻¹ k
    dvariance = 2.0 * (offsets * slope.cwiseProduct(w)).cwiseProduct(inverse_length_scales_);
  }
  const Eigen::VectorXd dsigma_over_sigma = dvariance / (2.0 * variance);
  Eigen::Map<Eigen::VectorXd> g(gradient, dim);
  g = dsigma_over_sigma + dlogh_dz * (dmean / sigma - z * dsigma_over_sigma);
  return log_ei;
}

}  // namespace eqbench::bayesopt
