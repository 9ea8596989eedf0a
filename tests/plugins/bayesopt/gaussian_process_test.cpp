// The Gaussian process of the bayesopt plugin: the posterior against its closed form for one and two
// observations, the log marginal likelihood against its closed form and its gradient against
// central differences, the jitter, the hyperparameter fit, and log EI with its gradient.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "eqbench/bayesopt/gaussian_process.hpp"

namespace eqbench::bayesopt {
namespace {

double Matern52(double r) { return (1.0 + std::sqrt(5.0) * r + 5.0 / 3.0 * r * r) * std::exp(-std::sqrt(5.0) * r); }

// theta for length-scales `ell`, signal variance s2 and noise variance n2.
Eigen::VectorXd Theta(const Eigen::VectorXd& ell, double s2, double n2) {
  Eigen::VectorXd theta(ell.size() + 2);
  theta << ell.array().log().matrix(), std::log(s2), std::log(n2);
  return theta;
}

// The ARD distance r between two points.
double ScaledDistance(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& ell) {
  return ((a - b).array() / ell.array()).matrix().norm();
}

Eigen::MatrixXd RandomMatrix(Eigen::Index rows, Eigen::Index cols, std::mt19937_64& engine) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  return Eigen::MatrixXd::NullaryExpr(rows, cols, [&] { return uniform(engine); });
}

TEST(GaussianProcess, OneObservationPosteriorHasTheClosedForm) {
  const Eigen::VectorXd ell = (Eigen::VectorXd(2) << 0.3, 0.7).finished();
  const double s2 = 1.7;
  const double n2 = 0.05;
  const Eigen::VectorXd x0 = (Eigen::VectorXd(2) << 0.2, 0.6).finished();
  const GaussianProcess gp(x0, Eigen::VectorXd::Constant(1, 3.5), Theta(ell, s2, n2));

  const Eigen::MatrixXd at = (Eigen::MatrixXd(2, 3) << 0.2, 0.5, 0.9, 0.6, 0.1, 0.95).finished();
  const GaussianProcess::Posterior posterior = gp.Predict(at);
  for (Eigen::Index j = 0; j < at.cols(); ++j) {
    // One value standardizes to 0 with scale 1: the mean is that value everywhere, and the variance
    // is s² − k*² / (s² + σ_n²).
    const double k = s2 * Matern52(ScaledDistance(at.col(j), x0, ell));
    EXPECT_NEAR(posterior.mean[j], 3.5, 1e-12);
    EXPECT_NEAR(posterior.variance[j], s2 - k * k / (s2 + n2), 1e-12);
  }
}

TEST(GaussianProcess, TwoObservationPosteriorHasTheClosedForm) {
  const Eigen::VectorXd ell = (Eigen::VectorXd(3) << 0.4, 0.25, 1.5).finished();
  const double s2 = 0.8;
  const double n2 = 0.01;
  const Eigen::MatrixXd x = (Eigen::MatrixXd(3, 2) << 0.1, 0.5, 0.3, 0.4, 0.9, 0.2).finished();
  const Eigen::VectorXd y = (Eigen::VectorXd(2) << 2.0, 5.0).finished();
  const GaussianProcess gp(x, y, Theta(ell, s2, n2));

  // Standardized: mean 3.5, (population) deviation 1.5, values −1 and +1. With a = s² + σ_n² and
  // c = k(x1, x2), K_y⁻¹ = [a −c; −c a] / (a² − c²).
  const double mean = 3.5;
  const double scale = 1.5;
  const double a = s2 + n2;
  const double c = s2 * Matern52(ScaledDistance(x.col(0), x.col(1), ell));
  const double det = a * a - c * c;
  const Eigen::MatrixXd at = (Eigen::MatrixXd(3, 3) << 0.1, 0.3, 0.7, 0.3, 0.35, 0.05, 0.9, 0.5, 0.6).finished();
  const GaussianProcess::Posterior posterior = gp.Predict(at);
  for (Eigen::Index j = 0; j < at.cols(); ++j) {
    const double k1 = s2 * Matern52(ScaledDistance(at.col(j), x.col(0), ell));
    const double k2 = s2 * Matern52(ScaledDistance(at.col(j), x.col(1), ell));
    const double standardized_mean = (k1 * (a * -1.0 - c * 1.0) + k2 * (-c * -1.0 + a * 1.0)) / det;
    const double standardized_variance = s2 - (a * k1 * k1 - 2.0 * c * k1 * k2 + a * k2 * k2) / det;
    EXPECT_NEAR(posterior.mean[j], mean + scale * standardized_mean, 1e-12) << j;
    EXPECT_NEAR(posterior.variance[j], scale * scale * standardized_variance, 1e-12) << j;
  }

  // The log marginal likelihood of the standardized values: −½ yᵀK_y⁻¹y − ½ log det − log 2π.
  const double quadratic = (a * 1.0 + 2.0 * c * 1.0 + a * 1.0) / det;  // y = (−1, 1)
  const double expected = -0.5 * quadratic - 0.5 * std::log(det) - std::log(2.0 * std::numbers::pi);
  EXPECT_NEAR(LogMarginalLikelihood(x, Standardize(y).values, Theta(ell, s2, n2)).value(), expected, 1e-12);
}

TEST(GaussianProcess, InterpolatesWithLittleNoiseAndRevertsToThePriorFarAway) {
  std::mt19937_64 engine(3);
  const Eigen::MatrixXd x = RandomMatrix(2, 12, engine);
  const Eigen::VectorXd y = (x.row(0).array() * 3.0 + x.row(1).array().square()).matrix().transpose();
  const Eigen::VectorXd ell = Eigen::VectorXd::Constant(2, 0.3);
  const GaussianProcess gp(x, y, Theta(ell, 1.0, 1e-8));
  const GaussianProcess::Posterior at_data = gp.Predict(x);
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    EXPECT_NEAR(at_data.mean[i], y[i], 1e-4);
    EXPECT_LT(at_data.variance[i], 1e-6);
  }
  // Far from every point (in length-scale units) the mean is the observed mean and the variance s².
  const Standardized s = Standardize(y);
  const GaussianProcess::Posterior far = gp.Predict(Eigen::MatrixXd::Constant(2, 1, 30.0));
  EXPECT_NEAR(far.mean[0], s.mean, 1e-9);
  EXPECT_NEAR(far.variance[0], s.scale * s.scale, 1e-9);
}

TEST(GaussianProcess, LogMarginalLikelihoodGradientMatchesCentralDifferences) {
  std::mt19937_64 engine(11);
  std::uniform_real_distribution<double> log_uniform(-2.5, 0.5);
  // 20 and 70 points: the inverse of K_y goes by halves above 24.
  for (Eigen::Index dim : {1, 3, 8}) {
    for (int trial = 0; trial < 6; ++trial) {
      const Eigen::MatrixXd x = RandomMatrix(dim, trial % 2 == 0 ? 20 : 70, engine);
      const Eigen::VectorXd y =
          Standardize((x.colwise().sum().array().sin() + 0.1 * x.row(0).array()).matrix().transpose()).values;
      Eigen::VectorXd theta(dim + 2);
      for (Eigen::Index j = 0; j < dim + 2; ++j) theta[j] = log_uniform(engine);
      theta[NoiseIndex(dim)] = std::log(0.01) + log_uniform(engine);
      Eigen::VectorXd gradient;
      ASSERT_TRUE(LogMarginalLikelihood(x, y, theta, &gradient).has_value());
      ASSERT_EQ(gradient.size(), dim + 2);
      for (Eigen::Index j = 0; j < dim + 2; ++j) {
        const double h = 1e-5;
        Eigen::VectorXd up = theta;
        Eigen::VectorXd down = theta;
        up[j] += h;
        down[j] -= h;
        const double numeric =
            (LogMarginalLikelihood(x, y, up).value() - LogMarginalLikelihood(x, y, down).value()) / (2.0 * h);
        EXPECT_NEAR(gradient[j], numeric, 1e-5 * std::max(1.0, std::abs(numeric)))
            << "d = " << dim << ", trial " << trial << ", theta[" << j << "]";
      }
    }
  }
}

TEST(GaussianProcess, JitterRescuesASingularMatrixAndNaNIsRefused) {
  Eigen::LLT<Eigen::MatrixXd> llt;
  // Two equal points without noise: K is singular.
  const std::optional<double> jitter = FactorizeWithJitter(Eigen::MatrixXd::Ones(2, 2), llt);
  ASSERT_TRUE(jitter.has_value());
  EXPECT_GT(*jitter, 0.0);
  EXPECT_LE(*jitter, 1e-4);
  EXPECT_EQ(llt.info(), Eigen::Success);
  EXPECT_EQ(FactorizeWithJitter(Eigen::MatrixXd::Identity(3, 3), llt), 0.0);
  Eigen::MatrixXd with_nan = Eigen::MatrixXd::Identity(2, 2);
  with_nan(1, 0) = with_nan(0, 1) = std::nan("");
  EXPECT_FALSE(FactorizeWithJitter(with_nan, llt).has_value());
  EXPECT_FALSE(FactorizeWithJitter(-Eigen::MatrixXd::Identity(2, 2), llt).has_value());
  // Duplicated observations without noise: the GP still conditions, with jitter.
  const Eigen::MatrixXd x = (Eigen::MatrixXd(1, 3) << 0.4, 0.4, 0.8).finished();
  const GaussianProcess gp(x, Eigen::Vector3d(1.0, 1.0, 2.0), Theta(Eigen::VectorXd::Constant(1, 0.5), 1.0, 1e-300));
  EXPECT_GT(gp.jitter(), 0.0);
  EXPECT_NEAR(gp.Predict(x).mean[2], 2.0, 1e-3);
}

TEST(GaussianProcess, TheFitBeatsItsStartsAndFindsTheIrrelevantInput) {
  std::mt19937_64 engine(5);
  const Eigen::MatrixXd x = RandomMatrix(2, 40, engine);
  // The value varies along x0 only.
  const Eigen::VectorXd y = Standardize((6.0 * x.row(0).array()).sin().matrix().transpose()).values;
  HyperparameterFitOptions options;
  options.lower = (Eigen::VectorXd(4) << std::log(0.01), std::log(0.01), std::log(0.05), std::log(1e-6)).finished();
  options.upper = (Eigen::VectorXd(4) << std::log(10.0), std::log(10.0), std::log(20.0), std::log(1.0)).finished();
  const Eigen::MatrixXd starts = (Eigen::MatrixXd(4, 2) << std::log(0.2), std::log(1.0), std::log(0.2), std::log(0.05),
                                  0.0, 1.0, std::log(1e-3), std::log(0.1))
                                     .finished();
  const HyperparameterFit fit = FitHyperparameters(x, y, starts, options);
  ASSERT_TRUE(fit.found);
  EXPECT_GT(fit.iterations, 2);
  for (Eigen::Index s = 0; s < starts.cols(); ++s)
    EXPECT_GT(fit.log_likelihood, LogMarginalLikelihood(x, y, starts.col(s)).value());
  EXPECT_NEAR(fit.log_likelihood, LogMarginalLikelihood(x, y, fit.theta).value(), 1e-9);
  EXPECT_LT(fit.theta[0], std::log(1.0));                 // x0 matters on a scale below the range
  EXPECT_GT(fit.theta[1], fit.theta[0] + std::log(5.0));  // x1 is irrelevant: a far longer scale
  EXPECT_TRUE(((fit.theta - options.lower).array() >= 0.0).all() && ((options.upper - fit.theta).array() >= 0.0).all());
}

TEST(ExpectedImprovement, LogFactorIsLogHAndContinuousIntoItsTail) {
  const auto h = [](double z) {
    return z * 0.5 * std::erfc(-z / std::numbers::sqrt2) + std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi);
  };
  for (double z : {-10.0, -3.0, -0.5, 0.0, 0.7, 4.0})
    EXPECT_NEAR(LogExpectedImprovementFactor(z), std::log(h(z)), 1e-10) << z;
  // Just inside the tail, where the series takes over, it agrees with the direct formula.
  EXPECT_NEAR(LogExpectedImprovementFactor(-25.0 - 1e-12), std::log(h(-25.0 - 1e-12)), 1e-9);
  EXPECT_NEAR(LogExpectedImprovementFactor(-30.0), std::log(h(-30.0)), 1e-9);
  EXPECT_TRUE(std::isfinite(LogExpectedImprovementFactor(-1e4)));
  for (double z : {-200.0, -30.0, -24.0, -5.0, -1.0, 0.0, 2.0}) {
    double derivative = 0.0;
    LogExpectedImprovementFactor(z, &derivative);
    const double step = 1e-6 * std::max(1.0, std::abs(z));
    const double numeric =
        (LogExpectedImprovementFactor(z + step) - LogExpectedImprovementFactor(z - step)) / (2.0 * step);
    EXPECT_NEAR(derivative, numeric, 1e-5 * std::max(1.0, std::abs(numeric))) << z;
  }
}

TEST(ExpectedImprovement, GradientMatchesCentralDifferencesAndTheBatchAgrees) {
  std::mt19937_64 engine(17);
  for (Eigen::Index dim : {2, 4, 8}) {
    const Eigen::MatrixXd x = RandomMatrix(dim, 25, engine);
    const Eigen::VectorXd y = (x.array() - 0.4).square().colwise().sum().matrix().transpose() * -1.0;
    Eigen::VectorXd ell = Eigen::VectorXd::Constant(dim, 0.4);
    ell[0] = 0.15;
    const GaussianProcess gp(x, y, Theta(ell, 1.3, 1e-4));
    const Eigen::MatrixXd at = RandomMatrix(dim, 10, engine);
    const Eigen::VectorXd batch = gp.LogExpectedImprovement(at, 0.01);
    for (Eigen::Index j = 0; j < at.cols(); ++j) {
      Eigen::VectorXd gradient(dim);
      const double value = gp.LogExpectedImprovement(at.col(j).data(), 0.01, gradient.data());
      EXPECT_NEAR(value, batch[j], 1e-9 * std::max(1.0, std::abs(value)));
      for (Eigen::Index m = 0; m < dim; ++m) {
        const double step = 1e-6;
        Eigen::VectorXd up = at.col(j);
        Eigen::VectorXd down = at.col(j);
        up[m] += step;
        down[m] -= step;
        const double numeric = (gp.LogExpectedImprovement(up.data(), 0.01, nullptr) -
                                gp.LogExpectedImprovement(down.data(), 0.01, nullptr)) /
                               (2.0 * step);
        EXPECT_NEAR(gradient[m], numeric, 1e-4 * std::max(1.0, std::abs(numeric)))
            << "d = " << dim << ", point " << j << ", x" << m;
      }
    }
  }
}

TEST(ExpectedImprovement, IsLargestWhereTheModelPromisesMost) {
  // Observations of −(x − 0.3)² on a line: EI is larger near 0.3 than at the far end.
  const Eigen::MatrixXd x = (Eigen::MatrixXd(1, 5) << 0.0, 0.2, 0.45, 0.7, 1.0).finished();
  const Eigen::VectorXd y = -(x.array() - 0.3).square().matrix().transpose();
  const GaussianProcess gp(x, y, Theta(Eigen::VectorXd::Constant(1, 0.3), 1.0, 1e-6));
  const Eigen::MatrixXd at = (Eigen::MatrixXd(1, 2) << 0.31, 0.9).finished();
  const Eigen::VectorXd log_ei = gp.LogExpectedImprovement(at, 0.0);
  EXPECT_GT(log_ei[0], log_ei[1]);
}

}  // namespace
}  // namespace eqbench::bayesopt
