// The Gaussian process of the bayesopt plugin: a Matérn-5/2 kernel with one length-scale per input
// (ARD) and a noise term, its log marginal likelihood with the analytic gradient, the fit of its
// hyperparameters (Ceres' L-BFGS), and the log of the expected improvement with its gradient.
//
// Kernel, for points x, x' in [0,1]^d:
//
//   k(x, x') = s² (1 + √5 r + 5/3 r²) exp(−√5 r),   r² = Σ_k (x_k − x'_k)² / ℓ_k²,   K_y = K + σ_n² I
//
// The hyperparameters are in log space, packed in one vector theta of d + 2 entries:
// theta[0..d-1] = log ℓ_k, theta[d] = log s² (signal variance), theta[d+1] = log σ_n² (noise
// variance). The observed values are standardized (minus their mean, divided by their standard
// deviation) before the GP sees them, so s² and σ_n² are relative to the observed spread and a
// GP prior mean of 0 is the observed mean.
#pragma once

#include <optional>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace eqbench::bayesopt {

constexpr Eigen::Index SignalIndex(Eigen::Index dim) { return dim; }
constexpr Eigen::Index NoiseIndex(Eigen::Index dim) { return dim + 1; }

// Observed values minus their mean, divided by their (population) standard deviation; a scale of 1
// when they do not spread (a single value, or all equal).
struct Standardized {
  Eigen::VectorXd values;
  double mean = 0.0;
  double scale = 1.0;
};
Standardized Standardize(const Eigen::VectorXd& y);

// The kernel matrix K_y (n × n) of the points (d × n, one point per column) at theta.
Eigen::MatrixXd KernelMatrix(const Eigen::MatrixXd& points, const Eigen::VectorXd& theta);

// Factorizes a symmetric matrix into `llt`; when it is not numerically positive definite, retries
// with jitter·I added, the jitter growing tenfold from 1e-10 to 1e-4 of the mean diagonal. Returns
// the jitter added (0 when the matrix factorized as given), nullopt when even the largest jitter
// fails (a matrix with NaN, for instance).
std::optional<double> FactorizeWithJitter(const Eigen::MatrixXd& matrix, Eigen::LLT<Eigen::MatrixXd>& llt);

// The buffers of LogMarginalLikelihood, kept between calls: a fit evaluates it hundreds of times on
// the same points, and allocating its n × n matrices anew each time costs more than the arithmetic.
struct LikelihoodWorkspace {
  Eigen::MatrixXd distances;
  Eigen::MatrixXd kernel;
  Eigen::MatrixXd inverse;
  Eigen::LLT<Eigen::MatrixXd> llt;
};

// log p(y | points, theta) = −½ yᵀ K_y⁻¹ y − ½ log|K_y| − n/2 log 2π, for standardized values y,
// and when `gradient` is not null its gradient with respect to theta,
// ∂/∂θ_j = ½ tr((α αᵀ − K_y⁻¹) ∂K_y/∂θ_j) with α = K_y⁻¹ y. nullopt when K_y does not factorize.
std::optional<double> LogMarginalLikelihood(const Eigen::MatrixXd& points, const Eigen::VectorXd& y,
                                            const Eigen::VectorXd& theta, Eigen::VectorXd* gradient,
                                            LikelihoodWorkspace& workspace);
// The same with buffers of its own.
std::optional<double> LogMarginalLikelihood(const Eigen::MatrixXd& points, const Eigen::VectorXd& y,
                                            const Eigen::VectorXd& theta, Eigen::VectorXd* gradient = nullptr);

// The box theta is fitted in (log space), and the settings of the fit.
struct HyperparameterFitOptions {
  Eigen::VectorXd lower;    // d + 2 entries
  Eigen::VectorXd upper;    // d + 2 entries, each above its lower bound
  int max_iterations = 50;  // L-BFGS iterations per start
};

struct HyperparameterFit {
  Eigen::VectorXd theta;        // the best fit over the starts
  double log_likelihood = 0.0;  // at theta
  int iterations = 0;           // L-BFGS iterations over all starts
  bool found = false;           // false when no start could be evaluated
};

// Maximizes the log marginal likelihood of standardized values y over theta within the box, with
// Ceres' GradientProblemSolver (L-BFGS) from each start in turn (one start per column, clamped into
// the box), and keeps the best. The box is a change of variables θ = lo + (hi − lo)·sigmoid(u),
// so L-BFGS runs unconstrained in u.
HyperparameterFit FitHyperparameters(const Eigen::MatrixXd& points, const Eigen::VectorXd& y,
                                     const Eigen::MatrixXd& starts, const HyperparameterFitOptions& options);

// log h(z) with h(z) = z Φ(z) + φ(z), the expected improvement of a unit normal over −z, and its
// derivative (Φ(z) / h(z)) when `derivative` is not null. Finite for every z: far in the lower
// tail, where h underflows, from its asymptotic series.
double LogExpectedImprovementFactor(double z, double* derivative = nullptr);

// The GP conditioned on observed points (d × n, one per column) and their values at fixed theta.
class GaussianProcess {
 public:
  // Throws std::runtime_error when K_y does not factorize even with jitter (values with NaN).
  GaussianProcess(Eigen::MatrixXd points, const Eigen::VectorXd& values, Eigen::VectorXd theta);

  Eigen::Index dim() const { return points_.rows(); }
  Eigen::Index size() const { return points_.cols(); }
  const Eigen::VectorXd& theta() const { return theta_; }
  double jitter() const { return jitter_; }
  // The best observed value, standardized: the incumbent of the expected improvement.
  double best_standardized() const { return best_standardized_; }

  // Posterior mean and variance of the latent function (without the noise) at each candidate
  // (d × m, one per column), in the units of the observed values.
  struct Posterior {
    Eigen::VectorXd mean;
    Eigen::VectorXd variance;
  };
  Posterior Predict(const Eigen::MatrixXd& candidates) const;

  // log EI(x) = log(σ h(z)), z = (μ − f* − ξ) / σ, with μ, σ the standardized posterior mean and
  // standard deviation at x and f* the best observed standardized value; ξ (`margin`) is in
  // standard deviations of the observed values. The log has the same maximizer as EI and stays
  // finite where EI underflows to 0. One candidate per column.
  Eigen::VectorXd LogExpectedImprovement(const Eigen::MatrixXd& candidates, double margin) const;
  // At one point (d values), with the gradient with respect to the point when `gradient` is not
  // null (d values).
  double LogExpectedImprovement(const double* point, double margin, double* gradient) const;

 private:
  // Standardized posterior mean and variance at the candidates, variance floored at kMinVariance.
  void StandardizedPosterior(const Eigen::MatrixXd& candidates, Eigen::VectorXd& mean, Eigen::VectorXd& variance) const;

  Eigen::MatrixXd points_;         // d × n
  Eigen::MatrixXd scaled_points_;  // points_ divided by the length-scales, per row
  Eigen::VectorXd theta_;
  Eigen::VectorXd inverse_length_scales_;
  double signal_variance_;
  double mean_;
  double scale_;
  double best_standardized_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd alpha_;  // K_y⁻¹ y (standardized)
  double jitter_;
};

}  // namespace eqbench::bayesopt
