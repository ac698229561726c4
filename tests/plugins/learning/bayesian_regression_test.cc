// Linear Bayesian regression (Appendix D, Algorithm 1's θ update): the online update equals the
// closed-form weighted ridge solution, and Algorithm 1's literal covariance recursion; the
// posterior draws (Thompson sampling) have the posterior's mean and the scaled covariance.
#include "plugins/learning/bayesian_regression.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "learning_test_util.h"

namespace ttsim::learning {
namespace {

using testing::uniformVector;

struct Data {
  Eigen::MatrixXd phi;  // N × p
  Eigen::VectorXd w, t;
};

Data data(int n, int p, std::uint64_t seed) {
  RngStream rng(seed, "lbr", "data", 0);
  Data d{Eigen::MatrixXd(n, p), Eigen::VectorXd(n), Eigen::VectorXd(n)};
  for (int i = 0; i < n; ++i) {
    d.phi.row(i) = uniformVector(rng, p, -1.0, 1.0).transpose();
    d.w(i) = rng.uniform(0.0, 1.0);
    d.t(i) = rng.uniform(-2.0, 3.0);
  }
  d.w(3) = 0.0;  // a primitive that was not used in a trial
  return d;
}

TEST(BayesianRegression, OnlineUpdateEqualsClosedFormWeightedRidge) {
  const int n = 80, p = 4;
  const double alpha = 0.7, beta = 2.5;
  const Data d = data(n, p, 1);
  BayesianRegression lbr(Eigen::VectorXd::Zero(p), alpha, beta);
  for (int i = 0; i < n; ++i) lbr.update(d.phi.row(i).transpose(), d.w(i), d.t(i));
  // Appendix D, zero-mean prior: V_N = (αI + βΦᵀWΦ)⁻¹, m_N = β V_N Φᵀ W t.
  const Eigen::MatrixXd W = d.w.asDiagonal();
  const Eigen::MatrixXd v =
      (alpha * Eigen::MatrixXd::Identity(p, p) + beta * d.phi.transpose() * W * d.phi).inverse();
  const Eigen::VectorXd m = beta * v * d.phi.transpose() * W * d.t;
  EXPECT_LT((lbr.mean() - m).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((lbr.covariance() - v).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(lbr.updates(), static_cast<std::uint64_t>(n));
  EXPECT_NEAR(lbr.evidence(), d.w.sum(), 1e-12);
}

TEST(BayesianRegression, NonZeroPriorMeanEqualsGeneralClosedForm) {
  const int n = 30, p = 2;
  const double alpha = 1.5, beta = 0.8;
  const Eigen::Vector2d m0(0.0, 3.0);
  const Data d = data(n, p, 2);
  BayesianRegression lbr(m0, alpha, beta);
  EXPECT_EQ(lbr.mean(), Eigen::VectorXd(m0));
  for (int i = 0; i < n; ++i) lbr.update(d.phi.row(i).transpose(), d.w(i), d.t(i));
  const Eigen::MatrixXd W = d.w.asDiagonal();
  const Eigen::MatrixXd vinv =
      alpha * Eigen::MatrixXd::Identity(p, p) + beta * d.phi.transpose() * W * d.phi;
  const Eigen::VectorXd m = vinv.lu().solve(alpha * m0 + beta * d.phi.transpose() * W * d.t);
  EXPECT_LT((lbr.mean() - m).cwiseAbs().maxCoeff(), 1e-12);
}

// Algorithm 1 as printed: V ← (V⁻¹ + βφcφᵀ)⁻¹, θ ← V(V_old⁻¹θ + βφcr), with explicit inverses.
TEST(BayesianRegression, EqualsAlgorithm1Recursion) {
  const int n = 60, p = 3;
  const double alpha = 2.0, beta = 1.3;
  const Data d = data(n, p, 3);
  const Eigen::Vector3d m0(0.5, -1.0, 2.0);
  BayesianRegression lbr(m0, alpha, beta);
  Eigen::MatrixXd v = Eigen::MatrixXd::Identity(p, p) / alpha;
  Eigen::VectorXd theta = m0;
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd phi = d.phi.row(i).transpose();
    const Eigen::MatrixXd v_old_inv = v.inverse();
    v = (v_old_inv + beta * d.w(i) * phi * phi.transpose()).inverse();
    theta = v * (v_old_inv * theta + beta * d.w(i) * d.t(i) * phi);
    lbr.update(phi, d.w(i), d.t(i));
    ASSERT_LT((lbr.mean() - theta).cwiseAbs().maxCoeff(), 1e-9) << "update " << i;
  }
}

TEST(BayesianRegression, ZeroWeightChangesNothingAndBadInputThrows) {
  BayesianRegression lbr(Eigen::Vector2d(1.0, 2.0), 1.0, 1.0);
  lbr.update(Eigen::Vector2d(0.3, 0.4), 0.0, 100.0);
  EXPECT_EQ(lbr.mean(), Eigen::VectorXd(Eigen::Vector2d(1.0, 2.0)));
  EXPECT_THROW(lbr.update(Eigen::Vector2d(0.3, 0.4), -0.1, 1.0), std::invalid_argument);
  EXPECT_THROW(lbr.update(Eigen::Vector3d(0.3, 0.4, 0.5), 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(BayesianRegression(Eigen::Vector2d(0, 0), 0.0, 1.0), std::invalid_argument);
}

// θ̃ ~ N(θ, s²V): over n draws the sample mean and covariance agree with θ and s²V within five
// standard errors (mean: sqrt(s²V_jj/n); covariance entry jk: s² sqrt((V_jj V_kk + V_jk²)/n),
// the Wishart variance), for a posterior with correlated parameters.
TEST(BayesianRegression, PosteriorDrawsHaveTheMeanAndScaledCovariance) {
  const Data d = data(12, 3, 5);
  BayesianRegression r(Eigen::Vector3d(0.5, -1.0, 2.0), 2.0, 0.7);
  for (Eigen::Index i = 0; i < d.phi.rows(); ++i) r.update(d.phi.row(i).transpose(), d.w(i), d.t(i));
  r.update(Eigen::Vector3d(1.0, 1.0, 0.5), 4.0, 1.0);  // couples θ_0 and θ_1
  const Eigen::MatrixXd V = r.covariance();
  ASSERT_LT(V(0, 1) / std::sqrt(V(0, 0) * V(1, 1)), -0.3);  // correlated
  const double s = 2.5;
  const int n = 40000;
  RngStream rng(9, "lbr", "draws", 0);
  Eigen::MatrixXd draws(n, 3);
  Eigen::VectorXd theta(3);
  for (int k = 0; k < n; ++k) {
    r.sample(rng, s, theta);
    draws.row(k) = theta.transpose();
  }
  const Eigen::VectorXd mean = draws.colwise().mean().transpose();
  const Eigen::MatrixXd centred = draws.rowwise() - mean.transpose();
  const Eigen::MatrixXd cov = centred.transpose() * centred / (n - 1);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(mean(j), r.mean()(j), 5.0 * s * std::sqrt(V(j, j) / n)) << j;
    for (int k = 0; k < 3; ++k) {
      const double se = s * s * std::sqrt((V(j, j) * V(k, k) + V(j, k) * V(j, k)) / n);
      EXPECT_NEAR(cov(j, k), s * s * V(j, k), 5.0 * se) << j << "," << k;
    }
  }
}

TEST(BayesianRegression, DrawUsesPNormalsAndScaleZeroIsTheMean) {
  const Data d = data(6, 2, 6);
  BayesianRegression r(Eigen::Vector2d(0.0, 1.0), 1.0, 3.0);
  for (Eigen::Index i = 0; i < d.phi.rows(); ++i) r.update(d.phi.row(i).transpose(), d.w(i), d.t(i));
  // The draw is θ + s L⁻ᵀz with z the stream's next two normals (P = LLᵀ).
  RngStream a(3, "lbr", "draw", 0), b(3, "lbr", "draw", 0);
  Eigen::VectorXd theta(2);
  r.sample(a, 1.5, theta);
  Eigen::Vector2d z;
  z(0) = b.normal();
  z(1) = b.normal();
  const Eigen::Matrix2d L = r.precision().llt().matrixL();
  const Eigen::Vector2d expected = r.mean() + 1.5 * L.transpose().triangularView<Eigen::Upper>().solve(z);
  EXPECT_LT((theta - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(a.state().counter, b.state().counter);
  r.sample(a, 0.0, theta);
  EXPECT_EQ(theta, r.mean());
  // sqrt(φᵀVφ) against the explicit covariance.
  const Eigen::Vector2d phi(0.3, -1.2);
  EXPECT_NEAR(r.predictiveStd(phi), std::sqrt(phi.dot(r.covariance() * phi)), 1e-12);
  EXPECT_THROW(r.sample(a, -1.0, theta), std::invalid_argument);
  Eigen::VectorXd wrong(3);
  EXPECT_THROW(r.sample(a, 1.0, wrong), std::invalid_argument);
}

}  // namespace
}  // namespace ttsim::learning
