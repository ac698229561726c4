// The gating network (Eq. 2, Algorithm 1): γ normalised and non-negative, equal to the literal
// ξ exp(θᵀφ) form, stable for large scores, local before training, responsive to rewards, and
// the pruning rule.
#include "plugins/learning/gating.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "learning_test_util.h"

namespace ttsim::learning {
namespace {

using testing::uniformVector;

GatingConfig config(int dim) {
  GatingConfig c;
  c.length_scale = Eigen::VectorXd::Constant(dim, 0.3);
  return c;
}

Eigen::MatrixXd centres(int L, int dim, std::uint64_t seed) {
  RngStream rng(seed, "gating", "centres", 0);
  Eigen::MatrixXd c(L, dim);
  for (int i = 0; i < L; ++i) c.row(i) = uniformVector(rng, dim, -1.0, 1.0).transpose();
  return c;
}

// A network after `n` updates at random states with random rewards and random coefficients.
GatingNetwork trainedNetwork(GatingConfig cfg, int L, int dim, int n, std::uint64_t seed) {
  GatingNetwork g(std::move(cfg), centres(L, dim, seed));
  RngStream rng(seed, "gating", "train", 0);
  Eigen::VectorXd gamma(L);
  for (int k = 0; k < n; ++k) {
    const Eigen::VectorXd x = uniformVector(rng, dim, -1.0, 1.0);
    g.weights(x, gamma);
    g.update(x, gamma, rng.uniform());
  }
  return g;
}

TEST(Gating, WeightsAreNormalisedNonNegativeAndEqualEq2) {
  const int L = 12, dim = 4;
  const GatingNetwork g = trainedNetwork(config(dim), L, dim, 200, 1);
  RngStream rng(2, "gating", "probe", 0);
  Eigen::VectorXd gamma(L), phi(2);
  for (int k = 0; k < 100; ++k) {
    const Eigen::VectorXd x = uniformVector(rng, dim, -1.5, 1.5);
    g.weights(x, gamma);
    EXPECT_NEAR(gamma.sum(), 1.0, 1e-12);
    EXPECT_GE(gamma.minCoeff(), 0.0);
    // Eq. 2 literally: γ_i = ξ exp(θ_iᵀφ_i(x)), ξ = 1/Σ_j exp(θ_jᵀφ_j(x)).
    Eigen::VectorXd e(L);
    for (int i = 0; i < L; ++i) {
      g.features(i, x, phi);
      const double gauss =
          std::exp(-0.5 * ((x - g.centres().row(i).transpose()).array() / 0.3).square().sum());
      EXPECT_NEAR(phi(1) / gauss, 1.0, 1e-13);
      e(i) = std::exp(g.regression(i).mean().dot(phi));
    }
    EXPECT_LT((gamma - e / e.sum()).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(Gating, LargeScoresDoNotOverflow) {
  GatingConfig c = config(2);
  c.reward_scale = 5000.0;  // scores of order 10³: exp overflows, exp(s − max s) does not
  c.noise_precision = 100.0;
  const GatingNetwork g = trainedNetwork(c, 6, 2, 50, 3);
  Eigen::VectorXd gamma(6);
  g.weights(Eigen::Vector2d(0.1, 0.2), gamma);
  EXPECT_TRUE(gamma.allFinite());
  EXPECT_NEAR(gamma.sum(), 1.0, 1e-12);
}

TEST(Gating, UntrainedGatePrefersThePrimitiveDemonstratedNearest) {
  const int L = 8, dim = 3;
  const GatingNetwork g(config(dim), centres(L, dim, 4));
  Eigen::VectorXd gamma(L);
  for (int i = 0; i < L; ++i) {
    g.weights(g.centres().row(i).transpose(), gamma);
    Eigen::Index best = 0;
    gamma.maxCoeff(&best);
    EXPECT_EQ(best, i);
  }
}

// Two primitives demonstrated in the same situation, tried in turn there: the one that earns
// rewards gains weight after every pair of trials (its score moves from the prior κ towards ρ,
// the other's towards 0) until it takes nearly all of it.
TEST(Gating, RewardedPrimitiveGainsWeight) {
  GatingNetwork g(config(2), Eigen::MatrixXd::Zero(2, 2));
  const Eigen::Vector2d x(0.05, -0.05);
  Eigen::VectorXd gamma(2);
  g.weights(x, gamma);
  EXPECT_DOUBLE_EQ(gamma(0), 0.5);
  double last = gamma(0);
  for (int k = 0; k < 40; ++k) {
    const int used = k % 2;
    g.update(x, used == 0 ? Eigen::Vector2d(1.0, 0.0) : Eigen::Vector2d(0.0, 1.0),
             used == 0 ? 1.0 : 0.0);
    if (used == 1) {
      g.weights(x, gamma);
      EXPECT_GT(gamma(0), last) << k;
      last = gamma(0);
    }
  }
  EXPECT_GT(gamma(0), 0.99);
}

// Two primitives mixed at the same state x, near the first, always earning the same reward:
// the literal prior (θ ~ N([0, κ])) lets both scores converge to the one target ρ·r, so the
// untrained gate's preference for the nearer one vanishes; with fixed_locality the learned
// terms grow alike and the score gap stays κ (G_1(x) − G_2(x)).
TEST(Gating, FixedLocalityKeepsTheUntrainedOrderingUnderEqualRewards) {
  Eigen::MatrixXd c(2, 1);
  c << 0.0, 0.5;
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(1, 0.1);
  for (const bool fixed : {false, true}) {
    GatingConfig cfg = config(1);
    cfg.bias_feature = false;
    cfg.locality_gain = 6.0;
    cfg.fixed_locality = fixed;
    GatingNetwork g(cfg, c);
    const double g1 = std::exp(-0.5 * std::pow(0.1 / 0.3, 2));
    const double g2 = std::exp(-0.5 * std::pow(0.4 / 0.3, 2));
    const double gap0 = g.score(0, x) - g.score(1, x);
    EXPECT_NEAR(gap0, 6.0 * (g1 - g2), 1e-12);
    const int n = 400;
    for (int k = 0; k < n; ++k) g.update(x, Eigen::Vector2d(0.5, 0.5), 0.5);
    // The posterior mean in closed form (one feature G_i, prior N(m0, 1/α), n observations of
    // weight c = 0.5 and target ρ·r): θ_i = (α m0 + β n c G_i ρ r) / (α + β n c G_i²).
    const double a = cfg.prior_precision, b = cfg.noise_precision, t = cfg.reward_scale * 0.5;
    const double m0 = fixed ? 0.0 : 6.0;
    const auto learned = [&](double G) { return G * (a * m0 + b * n * 0.5 * G * t) / (a + b * n * 0.5 * G * G); };
    const double base = fixed ? 6.0 : 0.0;
    EXPECT_NEAR(g.score(0, x), base * g1 + learned(g1), 1e-9);
    EXPECT_NEAR(g.score(1, x), base * g2 + learned(g2), 1e-9);
    const double gap = g.score(0, x) - g.score(1, x);
    if (fixed) {
      // The learned terms are both ρ·r up to the prior's shrinkage: the gap keeps the locality.
      EXPECT_NEAR(gap, gap0, 0.05 * gap0) << "the learned terms grew alike";
    } else {
      EXPECT_LT(std::abs(gap), 0.1 * gap0) << "both scores converged to ρ·r";
    }
  }
}

TEST(Gating, PrunesPrimitivesWhoseWeightConvergedToZero) {
  GatingConfig cfg = config(1);
  cfg.prune_min_observations = 20;
  cfg.prune_decay = 0.8;
  cfg.prune_ratio = 1e-2;
  Eigen::MatrixXd c(3, 1);
  c << -0.5, 0.0, 0.5;
  GatingNetwork g(cfg, c);
  Eigen::VectorXd gamma(3);
  // Primitive 1 always fails, the others always succeed, in the middle of the range.
  for (int k = 0; k < 60; ++k) {
    const Eigen::VectorXd x = Eigen::VectorXd::Constant(1, -0.6 + 1.2 * (k % 7) / 6.0);
    g.weights(x, gamma);
    g.update(x, gamma, gamma.maxCoeff() == gamma(1) ? 0.0 : 1.0);
    g.update(x, Eigen::Vector3d(0, 1, 0), 0.0);  // each trial also tries primitive 1 alone
    g.observe(gamma);
    g.prune();
  }
  EXPECT_TRUE(g.pruned(1));
  EXPECT_FALSE(g.pruned(0));
  EXPECT_FALSE(g.pruned(2));
  EXPECT_EQ(g.activeCount(), 2);
  g.weights(Eigen::VectorXd::Zero(1), gamma);
  EXPECT_EQ(gamma(1), 0.0);
  EXPECT_NEAR(gamma.sum(), 1.0, 1e-12);
}

TEST(Gating, NeverPrunesTheLastPrimitive) {
  GatingConfig cfg = config(1);
  cfg.prune_min_observations = 0;
  cfg.prune_decay = 0.0;  // the peak is the last observation
  GatingNetwork g(cfg, Eigen::MatrixXd::Zero(2, 1));
  g.observe(Eigen::Vector2d(1.0, 0.0));  // peak of 1 drops to 0
  EXPECT_EQ(g.prune(), 1);
  g.observe(Eigen::Vector2d(0.0, 0.0));
  EXPECT_EQ(g.prune(), 0);
  EXPECT_EQ(g.activeCount(), 1);
}

TEST(Gating, BadConfigNamesFieldAndValue) {
  GatingConfig cfg = config(2);
  cfg.prune_ratio = 1.5;
  EXPECT_THAT([&] { GatingNetwork g(cfg, Eigen::MatrixXd::Zero(2, 2)); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("gating.prune_ratio = 1.5")));
  EXPECT_THAT([&] { GatingNetwork g(config(3), Eigen::MatrixXd::Zero(2, 2)); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("gating.length_scale: expected 2")));
}

}  // namespace
}  // namespace ttsim::learning
