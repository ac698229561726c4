// Linear Bayesian regression (Appendix D, Algorithm 1's θ update): the online update equals the
// closed-form weighted ridge solution, and Algorithm 1's literal covariance recursion.
#include "plugins/learning/bayesian_regression.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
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

}  // namespace
}  // namespace ttsim::learning
