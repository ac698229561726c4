// CrKR (Appendix C): the properties — interpolation with C = I and small λ, σ² >= 0 and
// σ² → k(s,s) + λ far from data, incremental update = batch refit — plus an independent dense
// solve, the cost/ridge equivalence, the sampling distribution and input errors.
#include "plugins/learning/crkr.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

#include "learning_test_util.h"
#include "plugins/learning/agent_state.h"

namespace ttsim::learning {
namespace {

using testing::uniformVector;

CrkrConfig config(int m, int d, double ridge, double length) {
  CrkrConfig c;
  c.state_dim = m;
  c.output_dim = d;
  c.ridge = ridge;
  c.length_scale = Eigen::VectorXd::Constant(m, length);
  return c;
}

Crkr trained(const CrkrConfig& c, int n, std::uint64_t seed, bool unit_cost) {
  Crkr crkr(c);
  RngStream rng(seed, "crkr", "data", 0);
  for (int j = 0; j < n; ++j) {
    const Eigen::VectorXd s = uniformVector(rng, c.state_dim, -1.0, 1.0);
    const Eigen::VectorXd delta = uniformVector(rng, c.output_dim, -2.0, 2.0);
    crkr.add(s, delta, unit_cost ? 1.0 : rng.uniform(0.1, 2.0));
  }
  return crkr;
}

TEST(Crkr, MeanInterpolatesTrainingTargetsWithUnitCostsAndSmallRidge) {
  const Crkr crkr = trained(config(3, 4, 1e-9, 0.4), 25, 1, true);
  Eigen::VectorXd mean(4);
  for (int j = 0; j < crkr.size(); ++j) {
    crkr.predict(crkr.states().row(j).transpose(), mean);
    EXPECT_LT((mean - crkr.deltas().row(j).transpose()).cwiseAbs().maxCoeff(), 1e-5)
        << "sample " << j;
  }
}

TEST(Crkr, VarianceIsNonNegativeAndTendsToPriorFarFromData) {
  const double lambda = 0.3;
  CrkrConfig c = config(3, 2, lambda, 0.5);
  c.prior_mean = Eigen::Vector2d(0.7, -0.2);
  const Crkr crkr = trained(c, 60, 2, false);
  RngStream rng(3, "crkr", "probe", 0);
  Eigen::VectorXd mean(2);
  for (int k = 0; k < 500; ++k) {
    const double var = crkr.predict(uniformVector(rng, 3, -1.5, 1.5), mean);
    EXPECT_GE(var, 0.0);
    EXPECT_LE(var, 1.0 + lambda + 1e-12);
  }
  // k(s, s) = 1 for the Gaussian kernel: far from every sample σ² = 1 + λ and δ̄ = δ₀.
  const double far = crkr.predict(Eigen::Vector3d(40.0, -40.0, 40.0), mean);
  EXPECT_NEAR(far, 1.0 + lambda, 1e-12);
  EXPECT_LT((mean - c.prior_mean).cwiseAbs().maxCoeff(), 1e-12);
  // One sample (s₁, δ₁, c) analytically: at s₁, δ̄ = δ₁/(1 + λc) and σ² = 1 + λ − 1/(1 + λc), so
  // a cheap sample pins the mean onto δ₁ and shrinks σ² towards λ; an expensive one barely does.
  for (double cost : {1e-6, 1.0, 1e3}) {
    Crkr one(config(3, 2, lambda, 0.5));
    one.add(Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector2d(1.0, 2.0), cost);
    const double var = one.predict(Eigen::Vector3d(0.1, 0.2, 0.3), mean);
    EXPECT_NEAR(var, 1.0 + lambda - 1.0 / (1.0 + lambda * cost), 1e-14) << cost;
    EXPECT_NEAR(mean(1), 2.0 / (1.0 + lambda * cost), 1e-14) << cost;
  }
}

TEST(Crkr, IncrementalUpdateEqualsBatchRefit) {
  const Crkr crkr = trained(config(6, 15, 0.5, 0.7), 300, 4, false);
  Eigen::MatrixXd l_batch, w_batch;
  crkr.batchFactor(l_batch, w_batch);
  const Eigen::MatrixXd l_inc = crkr.factor();
  EXPECT_LT((l_inc - l_batch).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((crkr.whitenedTargets() - w_batch).cwiseAbs().maxCoeff(), 1e-9);
  // And the predictions against an independent dense solve of Appendix C's formulas.
  const Eigen::MatrixXd a = crkr.gram();
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(a);
  RngStream rng(5, "crkr", "probe", 0);
  Eigen::VectorXd mean(15), k(crkr.size());
  for (int p = 0; p < 20; ++p) {
    const Eigen::VectorXd s = uniformVector(rng, 6, -1.0, 1.0);
    for (int j = 0; j < crkr.size(); ++j) k(j) = crkr.kernel(crkr.states().row(j).transpose(), s);
    const Eigen::VectorXd dense_mean = crkr.deltas().transpose() * ldlt.solve(k);
    const double dense_var = 1.0 + 0.5 - k.dot(ldlt.solve(k));
    const double var = crkr.predict(s, mean);
    EXPECT_LT((mean - dense_mean).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_NEAR(var, dense_var, 1e-10);
  }
}

// Scaling every cost by κ is the same as scaling λ by κ in the mean (K + λκC), and the variances
// differ by exactly the λ term.
TEST(Crkr, CostScalingEqualsRidgeScaling) {
  const double kappa = 3.5;
  Crkr a(config(2, 3, 0.4, 0.6)), b(config(2, 3, 0.4 * kappa, 0.6));
  RngStream rng(6, "crkr", "data", 0);
  for (int j = 0; j < 40; ++j) {
    const Eigen::VectorXd s = uniformVector(rng, 2, -1.0, 1.0),
                          d = uniformVector(rng, 3, -1.0, 1.0);
    const double c = rng.uniform(0.1, 1.0);
    a.add(s, d, kappa * c);
    b.add(s, d, c);
  }
  Eigen::VectorXd ma(3), mb(3);
  for (int p = 0; p < 20; ++p) {
    const Eigen::VectorXd s = uniformVector(rng, 2, -1.2, 1.2);
    const double va = a.predict(s, ma), vb = b.predict(s, mb);
    EXPECT_LT((ma - mb).cwiseAbs().maxCoeff(), 1e-11);
    EXPECT_NEAR(va - 0.4, vb - 0.4 * kappa, 1e-11);
  }
}

TEST(Crkr, SamplesFollowTheGaussianPolicy) {
  CrkrConfig c = config(2, 2, 0.5, 0.5);
  c.exploration_scale = Eigen::Vector2d(1.0, 0.1);
  const Crkr crkr = trained(c, 10, 7, false);
  const Eigen::Vector2d s(0.2, -0.1);
  Eigen::VectorXd mean(2), draw(2);
  const double var = crkr.predict(s, mean);
  RngStream rng(8, "crkr", "explore", 0);
  const int n = 40000;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sum2 = Eigen::Vector2d::Zero();
  for (int k = 0; k < n; ++k) {
    crkr.sample(s, rng, draw);
    sum += draw;
    sum2 += (draw - mean).cwiseAbs2();
  }
  for (int o = 0; o < 2; ++o) {
    const double sd = std::sqrt(var) * c.exploration_scale(o);
    EXPECT_NEAR(sum(o) / n, mean(o), 5.0 * sd / std::sqrt(n));
    EXPECT_NEAR(sum2(o) / n, sd * sd, 5.0 * sd * sd * std::sqrt(2.0 / n));
  }
  // Same stream state, same draw.
  RngStream r1(9, "crkr", "explore", 3), r2(9, "crkr", "explore", 3);
  Eigen::VectorXd d1(2), d2(2);
  crkr.sample(s, r1, d1);
  crkr.sample(s, r2, d2);
  EXPECT_EQ(d1, d2);
}

// A full exploration shape E: the draws' covariance is σ²(s) E (cross terms included).
TEST(Crkr, SamplesFollowAFullExplorationCovariance) {
  CrkrConfig c = config(2, 2, 0.5, 0.5);
  Eigen::Matrix2d e;
  e << 0.04, 0.03, 0.03, 0.09;
  c.exploration_covariance = e;
  const Crkr crkr = trained(c, 10, 7, false);
  const Eigen::Vector2d s(0.2, -0.1);
  Eigen::VectorXd mean(2), draw(2);
  const double var = crkr.predict(s, mean);
  RngStream rng(8, "crkr", "explore", 1);
  const int n = 40000;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Matrix2d outer = Eigen::Matrix2d::Zero();
  for (int k = 0; k < n; ++k) {
    crkr.sample(s, rng, draw);
    sum += draw;
    outer += (draw - mean) * (draw - mean).transpose();
  }
  const Eigen::Matrix2d want = var * e, got = outer / n;
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(sum(i) / n, mean(i), 5.0 * std::sqrt(want(i, i) / n));
    for (int j = 0; j < 2; ++j) {
      // Var of the (i, j) product estimate: (Σii Σjj + Σij²) / n.
      const double sd = std::sqrt((want(i, i) * want(j, j) + want(i, j) * want(i, j)) / n);
      EXPECT_NEAR(got(i, j), want(i, j), 5.0 * sd) << i << "," << j;
    }
  }
}

// The affine prior mean δ₀(s) = a + B (s − s̄): with no data the mean is δ₀(s) exactly; with
// data generated by δ₀ itself (and any costs) the mean stays δ₀(s) everywhere (the kernel part
// only models residuals); the incremental factor still equals the batch refit; a constant
// offset r added to every target shows up as a kernel-regression residual that decays to 0 far
// from the data, so the mean returns to δ₀(s) there.
TEST(Crkr, AffinePriorMeanIsFollowedAwayFromData) {
  CrkrConfig c = config(2, 3, 0.3, 0.5);
  c.prior_mean = Eigen::Vector3d(1.0, -2.0, 0.5);
  c.prior_slope.resize(3, 2);
  c.prior_slope << 1.0, 0.0, -0.5, 2.0, 0.25, 0.25;
  c.prior_state = Eigen::Vector2d(0.1, -0.2);
  auto prior = [&](const Eigen::VectorXd& s) -> Eigen::VectorXd {
    return c.prior_mean + c.prior_slope * (s - c.prior_state);
  };
  Crkr empty(c);
  Eigen::VectorXd mean(3);
  RngStream rng(12, "crkr", "affine", 0);
  for (int p = 0; p < 5; ++p) {
    const Eigen::VectorXd s = uniformVector(rng, 2, -2.0, 2.0);
    empty.predict(s, mean);
    EXPECT_LT((mean - prior(s)).cwiseAbs().maxCoeff(), 1e-14);
  }
  Crkr exact(c), offset(c);
  const Eigen::Vector3d r(0.3, -0.1, 0.2);
  for (int j = 0; j < 40; ++j) {
    const Eigen::VectorXd s = uniformVector(rng, 2, -1.0, 1.0);
    const double cost = rng.uniform(0.1, 2.0);
    exact.add(s, prior(s), cost);
    offset.add(s, prior(s) + r, cost);
  }
  Eigen::MatrixXd l_batch, w_batch;
  offset.batchFactor(l_batch, w_batch);
  EXPECT_LT((offset.factor() - l_batch).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((offset.whitenedTargets() - w_batch).cwiseAbs().maxCoeff(), 1e-9);
  for (int p = 0; p < 10; ++p) {
    const Eigen::VectorXd s = uniformVector(rng, 2, -1.0, 1.0);
    exact.predict(s, mean);
    EXPECT_LT((mean - prior(s)).cwiseAbs().maxCoeff(), 1e-12);
  }
  const Eigen::Vector2d far(8.0, -8.0);
  offset.predict(far, mean);
  EXPECT_LT((mean - prior(far)).cwiseAbs().maxCoeff(), 1e-12);
  // Inside the data the residual is (mostly) learned: closer to prior + r than to the prior.
  const Eigen::Vector2d inside(0.0, 0.0);
  offset.predict(inside, mean);
  EXPECT_LT((mean - prior(inside) - r).norm(), 0.5 * r.norm());
}

// The linear kernel metric: P = diag(1/ℓ) is the diagonal kernel (same model, bit for bit up to
// rounding), and a rank-deficient P makes states that differ only in P's null space identical.
TEST(Crkr, KernelProjectionGeneralisesTheDiagonalMetric) {
  CrkrConfig diag = config(3, 2, 0.3, 0.5);
  diag.length_scale = Eigen::Vector3d(0.5, 0.8, 1.3);
  CrkrConfig proj = diag;
  proj.kernel_projection = diag.length_scale.cwiseInverse().asDiagonal();
  const Crkr a = trained(diag, 30, 15, false), b = trained(proj, 30, 15, false);
  RngStream rng(16, "crkr", "probe", 0);
  Eigen::VectorXd ma(2), mb(2);
  for (int p = 0; p < 10; ++p) {
    const Eigen::VectorXd s = uniformVector(rng, 3, -1.0, 1.0);
    EXPECT_NEAR(a.predict(s, ma), b.predict(s, mb), 1e-12);
    EXPECT_LT((ma - mb).cwiseAbs().maxCoeff(), 1e-10);
  }
  CrkrConfig low = config(3, 1, 0.3, 1.0);
  low.kernel_projection = Eigen::RowVector3d(1.0, -1.0, 0.0) / 0.4;  // depends on s0 − s1 only
  const Crkr c(low);
  const Eigen::Vector3d s0(0.2, 0.1, 0.0), same(0.5, 0.4, 7.0), other(0.2, 0.5, 0.0);
  EXPECT_DOUBLE_EQ(c.kernel(s0, same), 1.0);
  EXPECT_NEAR(c.kernel(s0, other), std::exp(-0.5 * 1.0), 1e-15);
}

// The snapshot carries the full exploration shape and the affine prior: the restored model
// predicts and draws bit for bit like the original.
TEST(Crkr, SnapshotKeepsExplorationCovarianceAndAffinePrior) {
  CrkrConfig c = config(2, 3, 0.3, 0.5);
  c.prior_mean = Eigen::Vector3d(1.0, -2.0, 0.5);
  c.prior_slope.resize(3, 2);
  c.prior_slope << 1.0, 0.0, -0.5, 2.0, 0.25, 0.25;
  c.prior_state = Eigen::Vector2d(0.1, -0.2);
  c.exploration_covariance = Eigen::Matrix3d::Identity() * 0.01;
  c.exploration_covariance(0, 2) = c.exploration_covariance(2, 0) = 0.004;
  c.kernel_projection.resize(1, 2);
  c.kernel_projection << 1.5, -0.7;
  const Crkr a = trained(c, 20, 13, false);
  const Crkr b = crkrFromProto(toProto(a));
  EXPECT_EQ(b.config().exploration_covariance, c.exploration_covariance);
  EXPECT_EQ(b.config().prior_slope, c.prior_slope);
  EXPECT_EQ(b.config().kernel_projection, c.kernel_projection);
  EXPECT_EQ(b.factor(), a.factor());
  RngStream r1(14, "crkr", "explore", 0), r2(14, "crkr", "explore", 0);
  Eigen::VectorXd d1(3), d2(3);
  for (int k = 0; k < 5; ++k) {
    const Eigen::Vector2d s(0.1 * k, -0.05 * k);
    a.sample(s, r1, d1);
    b.sample(s, r2, d2);
    EXPECT_EQ(d1, d2);
  }
}

TEST(Crkr, BadInputNamesTheFieldAndTheValue) {
  Crkr crkr(config(2, 1, 0.5, 1.0));
  EXPECT_THAT([&] { crkr.add(Eigen::Vector2d(0, 0), Eigen::VectorXd::Ones(1), 0.0); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("crkr cost: expected a finite value > 0, got 0")));
  EXPECT_THAT([&] { crkr.add(Eigen::Vector3d(0, 0, 0), Eigen::VectorXd::Ones(1), 1.0); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("crkr state: expected 2, got 3")));
  CrkrConfig bad = config(2, 1, 0.5, 1.0);
  bad.length_scale(1) = -1.0;
  EXPECT_THAT([&] { Crkr c(bad); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr(
                  "crkr.kernel_length_scale[1]: expected a finite value > 0, got -1")));
  bad = config(2, 1, 0.0, 1.0);
  EXPECT_THAT([&] { Crkr c(bad); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("crkr.ridge")));
  bad = config(2, 2, 0.5, 1.0);
  bad.exploration_covariance = Eigen::Matrix2d::Identity();
  bad.exploration_covariance(1, 1) = -1.0;
  EXPECT_THAT([&] { Crkr c(bad); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr(
                  "crkr.exploration_covariance: expected a positive definite matrix")));
  bad.exploration_covariance = Eigen::Matrix3d::Identity();
  EXPECT_THAT([&] { Crkr c(bad); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr(
                  "crkr.exploration_covariance: expected 2 x 2, got 3 x 3")));
  bad = config(2, 2, 0.5, 1.0);
  bad.prior_slope = Eigen::Matrix2d::Identity();
  bad.prior_state = Eigen::Vector3d::Zero();
  EXPECT_THAT([&] { Crkr c(bad); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("crkr.prior_state: expected 2, got 3")));
}

}  // namespace
}  // namespace ttsim::learning
