// The gating network (Eq. 2, Algorithm 1): γ normalised and non-negative, equal to the literal
// ξ exp(θᵀφ) form, stable for large scores, local before training, responsive to rewards, and
// the pruning rule; the exploring scores (Thompson draws from the posterior, UCB) and a bandit
// where exploration finds the best primitive and Algorithm 1's greedy gate does not.
#include "plugins/learning/gating.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>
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

// Thompson: γ is Eq. 2 of s̃_i = θ̃_iᵀφ_i(x), one posterior draw per active primitive in library
// order from the stream (pruned primitives: no draw, γ_i = 0), with and without fixed locality.
TEST(Gating, ThompsonWeightsAreEq2OfOnePosteriorDrawPerPrimitive) {
  const int L = 7, dim = 3;
  for (bool fixed : {false, true}) {
    GatingConfig cfg = config(dim);
    cfg.fixed_locality = fixed;
    cfg.exploration_scale = 1.7;
    cfg.exploration = GatingExploration::kThompson;
    const GatingNetwork g = trainedNetwork(cfg, L, dim, 60, 3);
    const Eigen::VectorXd x = Eigen::VectorXd::Constant(dim, 0.2);
    RngStream a(4, "gating", "explore", 0), b(4, "gating", "explore", 0);
    Eigen::VectorXd gamma(L), phi(2), theta(2), s(L);
    g.exploringWeights(x, a, gamma);
    for (int i = 0; i < L; ++i) {
      g.features(i, x, phi);
      g.regression(i).sample(b, 1.7, theta);
      s(i) = theta.dot(phi) + (fixed ? cfg.locality_gain * phi(1) : 0.0);
    }
    Eigen::VectorXd e = (s.array() - s.maxCoeff()).exp();
    EXPECT_LT((gamma - e / e.sum()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(a.state().counter, b.state().counter);

    std::vector<BayesianRegression> theta_all;
    for (int i = 0; i < L; ++i) theta_all.push_back(g.regression(i));
    std::vector<bool> pruned(L, false);
    pruned[2] = true;
    const GatingNetwork p(cfg, g.centres(), theta_all, pruned, Eigen::VectorXd::Ones(L), 0);
    RngStream c(4, "gating", "explore", 0), d(4, "gating", "explore", 0);
    p.exploringWeights(x, c, gamma);
    for (int i = 0; i < L; ++i) {
      if (i == 2) continue;
      p.features(i, x, phi);
      p.regression(i).sample(d, 1.7, theta);
      s(i) = theta.dot(phi) + (fixed ? cfg.locality_gain * phi(1) : 0.0);
    }
    s(2) = -std::numeric_limits<double>::infinity();
    e = (s.array() - s.maxCoeff()).exp();
    EXPECT_EQ(gamma(2), 0.0);
    EXPECT_LT((gamma - e / e.sum()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(c.state().counter, d.state().counter);
  }
}

TEST(Gating, UcbAddsTheScaledPredictiveStdAndNoneIsTheMean) {
  const int L = 5, dim = 2;
  GatingConfig cfg = config(dim);
  cfg.exploration = GatingExploration::kUcb;
  cfg.exploration_scale = 2.0;
  const GatingNetwork g = trainedNetwork(cfg, L, dim, 40, 8);
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(dim, -0.3);
  RngStream rng(1, "gating", "ucb", 0);
  Eigen::VectorXd gamma(L), phi(2), s(L);
  g.exploringWeights(x, rng, gamma);
  EXPECT_EQ(rng.state().counter, 0u);  // UCB draws nothing
  for (int i = 0; i < L; ++i) {
    g.features(i, x, phi);
    s(i) = g.score(i, x) + 2.0 * std::sqrt(phi.dot(g.regression(i).covariance() * phi));
  }
  const Eigen::VectorXd e = (s.array() - s.maxCoeff()).exp();
  EXPECT_LT((gamma - e / e.sum()).cwiseAbs().maxCoeff(), 1e-12);

  cfg.exploration = GatingExploration::kNone;
  const GatingNetwork n = trainedNetwork(cfg, L, dim, 40, 8);
  Eigen::VectorXd mean(L);
  n.weights(x, mean);
  n.exploringWeights(x, rng, gamma);
  EXPECT_EQ(gamma, mean);
  EXPECT_EQ(rng.state().counter, 0u);
}

// A bandit in P8's situation: every ball lies far from all demonstrations (the Gaussian
// features ≈ 0, so only the bias learns), the primitives differ only in how often they return
// the ball (reward 0.8 for a return, exp(−5) for a miss, the agent's defaults ρ = 10, β = 10,
// α = 1), and the gate executes its best primitive (mode best, c one-hot). The best primitive
// comes last in library order. Algorithm 1's greedy gate keeps the first primitive that ever
// returned a ball (its mean score jumps from ≈ 0 to ≈ 7, where no untried one can follow);
// Thompson sampling and UCB, with the posterior's scale s = 5 (≈ the spread of ρ·r of a
// 50 % primitive, 4, against the model's 0.3), keep trying the others until the posterior
// separates them. Measured over 20 independent bandits, on the last 50 of 200 pulls.
double bestArmShare(GatingExploration e, std::uint64_t seed) {
  const std::vector<double> p_return = {0.3, 0.25, 0.35, 0.3, 0.25, 0.9};
  const int L = static_cast<int>(p_return.size());
  GatingConfig cfg;
  cfg.length_scale = Eigen::VectorXd::Constant(2, 0.1);
  cfg.noise_precision = 10.0;
  cfg.prune_min_observations = 1000000;
  cfg.exploration = e;
  cfg.exploration_scale = 5.0;
  Eigen::MatrixXd centres(L, 2);
  for (int i = 0; i < L; ++i) centres.row(i) << 0.1 * i, 0.0;
  GatingNetwork g(cfg, centres);
  const Eigen::Vector2d x(5.0, 5.0);  // every feature exp(−½·50²) = 0
  RngStream explore(seed, "bandit", "explore", 0), world(seed, "bandit", "world", 0);
  Eigen::VectorXd gamma(L), c(L);
  int best = 0;
  const int pulls = 200, last = 50;
  for (int k = 0; k < pulls; ++k) {
    g.exploringWeights(x, explore, gamma);
    Eigen::Index arm = 0;
    gamma.maxCoeff(&arm);
    c = Eigen::VectorXd::Unit(L, arm);
    const double r = world.uniform() < p_return[static_cast<std::size_t>(arm)] ? 0.8 : std::exp(-5.0);
    g.update(x, c, r);
    if (k >= pulls - last && arm == L - 1) ++best;
  }
  return static_cast<double>(best) / last;
}

TEST(Gating, ExplorationFindsTheBestPrimitiveWhereTheGreedyGateLocksOn) {
  double greedy = 0.0, thompson = 0.0, ucb = 0.0;
  const int runs = 20;
  for (int s = 1; s <= runs; ++s) {
    greedy += bestArmShare(GatingExploration::kNone, s) / runs;
    thompson += bestArmShare(GatingExploration::kThompson, s) / runs;
    ucb += bestArmShare(GatingExploration::kUcb, s) / runs;
  }
  RecordProperty("greedy_share", std::to_string(greedy));
  RecordProperty("thompson_share", std::to_string(thompson));
  RecordProperty("ucb_share", std::to_string(ucb));
  // Greedy ends on the best primitive only if that one was the first to return a ball.
  EXPECT_LT(greedy, 0.4) << "greedy";
  EXPECT_GT(thompson, 0.8) << "thompson";
  EXPECT_GT(ucb, 0.8) << "ucb";
}

TEST(Gating, FittedLengthScaleIsAFactorOfTheCentresSpread) {
  Eigen::MatrixXd c(4, 3);
  c << 0.0, 1.0, 5.0,  //
      1.0, 1.0, 5.0,   //
      2.0, 1.0, 5.0,   //
      3.0, 1.0, 5.0;
  const Eigen::Vector3d fallback(0.1, 0.2, 0.3);
  const Eigen::VectorXd ell = fittedLengthScale(c, 2.0, fallback);
  EXPECT_NEAR(ell(0), 2.0 * std::sqrt(5.0 / 3.0), 1e-12);  // sd of 0, 1, 2, 3
  EXPECT_EQ(ell(1), 0.2);                                  // no spread: the fallback
  EXPECT_EQ(ell(2), 0.3);
  EXPECT_EQ(fittedLengthScale(c.topRows(1), 2.0, fallback), Eigen::VectorXd(fallback));
  EXPECT_THAT([&] { fittedLengthScale(c, 0.0, fallback); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("length_scale_fit = 0")));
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
  cfg = config(2);
  cfg.exploration_scale = -1.0;
  EXPECT_THAT([&] { GatingNetwork g(cfg, Eigen::MatrixXd::Zero(2, 2)); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("gating.exploration_scale = -1")));
}

}  // namespace
}  // namespace ttsim::learning
