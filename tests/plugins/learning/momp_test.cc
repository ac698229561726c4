// The MoMP policy (Eq. 1, Algorithm 2): the collapsed mixture equals the naive L-fold mixture of
// the primitives' outputs with the gating network's γ, the modes, exploring selections, and
// library checks.
#include "plugins/learning/momp.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include "learning_test_util.h"

namespace ttsim::learning {
namespace {

namespace tp = ttsim::primitives;
using testing::randomLibrary;
using testing::uniformVector;

MompConfig config(MompMode mode) {
  MompConfig c;
  c.mode = mode;
  c.gating.length_scale = Eigen::VectorXd::Constant(6, 0.5);
  c.gating.reward_scale = 2.0;
  return c;
}

// A few learning trials so that θ differs between primitives.
void train(MompPolicy& momp, int trials, std::uint64_t seed) {
  RngStream rng(seed, "momp", "train", 0);
  const tp::PrimitiveParameters& p0 = momp.library().front();
  for (int k = 0; k < trials; ++k) {
    momp.startMovement(uniformVector(rng, 6, -1.0, 1.0), p0.start_position, p0.start_velocity,
                       p0.start_acceleration, p0.goal_position, p0.goal_velocity, 0.5);
    momp.learn(rng.uniform());
  }
}

TEST(Momp, CollapsedMixtureEqualsNaiveMixtureOfPrimitives) {
  const int L = 10, n = 7, steps = 300;
  const double T = 0.5, dt = 0.002;
  MompConfig cfg = config(MompMode::kMix);
  cfg.min_coefficient = 0.0;  // blend every primitive, however small its weight
  MompPolicy momp(randomLibrary(L, 1), cfg);
  train(momp, 25, 2);
  RngStream rng(3, "momp", "state", 0);
  const Eigen::VectorXd x = uniformVector(rng, 6, -0.5, 0.5);
  const tp::PrimitiveParameters& p0 = momp.library().front();
  const Eigen::VectorXd y0 = p0.start_position, yd0 = p0.start_velocity,
                        ydd0 = p0.start_acceleration;
  const Eigen::VectorXd goal = p0.goal_position.array() + 0.2,
                        goal_vel = p0.goal_velocity.array() - 0.3;
  momp.startMovement(x, y0, yd0, ydd0, goal, goal_vel, T);
  const Eigen::VectorXd c = momp.lastCoefficients();
  ASSERT_EQ(momp.mixedCount(), L);
  ASSERT_NEAR(c.sum(), 1.0, 1e-12);
  ASSERT_GT(c.maxCoeff() / c.minCoeff(), 1.5);  // a real mixture, not a uniform one
  // Naive Eq. 1: every primitive integrated on its own, outputs blended with γ.
  std::vector<tp::Primitive> prims;
  for (const auto& p : momp.library()) {
    prims.emplace_back(p);
    prims.back().start(y0, yd0, ydd0, goal, goal_vel, T);
  }
  double worst_y = 0.0, worst_yd = 0.0, worst_ydd = 0.0, scale_ydd = 1.0;
  for (int k = 0; k <= steps; ++k) {
    Eigen::VectorXd y = Eigen::VectorXd::Zero(n), yd = y, ydd = y;
    for (int i = 0; i < L; ++i) {
      y += c(i) * prims[static_cast<std::size_t>(i)].position();
      yd += c(i) * prims[static_cast<std::size_t>(i)].velocity();
      ydd += c(i) * prims[static_cast<std::size_t>(i)].acceleration();
    }
    worst_y = std::max(worst_y, (momp.movement().position() - y).cwiseAbs().maxCoeff());
    worst_yd = std::max(worst_yd, (momp.movement().velocity() - yd).cwiseAbs().maxCoeff());
    worst_ydd = std::max(worst_ydd, (momp.movement().acceleration() - ydd).cwiseAbs().maxCoeff());
    scale_ydd = std::max(scale_ydd, ydd.cwiseAbs().maxCoeff());
    if (k == steps) break;
    momp.step(dt);
    for (auto& p : prims) p.step(dt);
  }
  EXPECT_LT(worst_y, 1e-12);
  EXPECT_LT(worst_yd, 1e-11);
  EXPECT_LT(worst_ydd / scale_ydd, 1e-12);
}

TEST(Momp, ModesSelectMixOrBestAndUntrainedNeverLearns) {
  const auto lib = randomLibrary(6, 4);
  MompPolicy mix(lib, config(MompMode::kMix)), best(lib, config(MompMode::kBest)),
      untrained(lib, config(MompMode::kUntrained));
  train(mix, 20, 5);
  train(best, 20, 5);
  train(untrained, 20, 5);
  EXPECT_EQ(untrained.updates(), 0u);
  EXPECT_EQ(untrained.gating().regression(0).updates(), 0u);
  EXPECT_EQ(mix.updates(), 20u);
  const Eigen::VectorXd x = mix.centre(2);
  Eigen::VectorXd c(6), gamma(6);
  mix.coefficients(x, c);
  mix.gating().weights(x, gamma);
  EXPECT_EQ(c, gamma);
  best.coefficients(x, c);
  best.gating().weights(x, gamma);
  Eigen::Index arg = 0;
  gamma.maxCoeff(&arg);
  EXPECT_EQ(c.sum(), 1.0);
  EXPECT_EQ(c(arg), 1.0);
  // "best" executes exactly that primitive: the collapse of one primitive is the primitive.
  const tp::PrimitiveParameters& p = best.library()[static_cast<std::size_t>(arg)];
  best.startMovement(x, p.start_position, p.start_velocity, p.start_acceleration, p.goal_position,
                     p.goal_velocity, 0.45);
  EXPECT_EQ(best.mixedCount(), 1);
  tp::Primitive alone(p);
  alone.start(p.start_position, p.start_velocity, p.start_acceleration, p.goal_position,
              p.goal_velocity, 0.45);
  for (int k = 0; k < 200; ++k) {
    best.step(0.002);
    alone.step(0.002);
  }
  EXPECT_LT((best.movement().position() - alone.position()).cwiseAbs().maxCoeff(), 1e-13);
  // In "best" only the executed primitive's θ learns.
  const std::uint64_t before = best.gating().regression(0).updates();
  const double evidence_other = best.gating().regression(arg == 0 ? 1 : 0).evidence();
  best.learn(1.0);
  EXPECT_EQ(best.gating().regression(0).updates(), before + 1);
  EXPECT_EQ(best.gating().regression(arg == 0 ? 1 : 0).evidence(), evidence_other);
}

// select(x, explore): in a mode that learns, c is the mode's choice from the exploring γ (best:
// the argmax of one Thompson draw per primitive), lastGamma() the posterior mean's γ; untrained
// mode, or no stream, is the mean's c and draws nothing.
TEST(Momp, ExploringSelectionUsesTheDrawsOnlyWhereTheGateLearns) {
  const auto lib = randomLibrary(6, 7);
  MompConfig cfg = config(MompMode::kBest);
  cfg.gating.exploration = GatingExploration::kThompson;
  cfg.gating.exploration_scale = 3.0;
  MompPolicy best(lib, cfg);
  train(best, 15, 2);
  const Eigen::VectorXd x = best.centre(1);
  RngStream a(5, "momp", "explore", 0), b(5, "momp", "explore", 0);
  Eigen::VectorXd gamma(6), mean(6);
  int differs = 0;
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd c = best.select(x, &a);
    best.gating().exploringWeights(x, b, gamma);
    Eigen::Index arg = 0;
    gamma.maxCoeff(&arg);
    EXPECT_EQ(c, Eigen::VectorXd(Eigen::VectorXd::Unit(6, arg)));
    best.gating().weights(x, mean);
    EXPECT_EQ(best.lastGamma(), mean);
    Eigen::VectorXd greedy(6);
    best.coefficients(x, greedy);
    differs += c != greedy ? 1 : 0;
  }
  EXPECT_GT(differs, 0);  // the draws do change the choice sometimes
  EXPECT_EQ(a.state().counter, b.state().counter);

  cfg.mode = MompMode::kUntrained;
  MompPolicy untrained(lib, cfg);
  RngStream c(5, "momp", "explore", 0);
  Eigen::VectorXd expected(6);
  untrained.coefficients(x, expected);
  EXPECT_EQ(untrained.select(x, &c), expected);
  EXPECT_EQ(c.state().counter, 0u);
  best.coefficients(x, expected);
  EXPECT_EQ(best.select(x), expected);
}

TEST(Momp, LibraryErrorsNameThePrimitive) {
  auto lib = randomLibrary(3, 6);
  lib[2].augmented_state.clear_racket_velocity_mps();
  EXPECT_THAT(
      [&] { MompPolicy m(lib, config(MompMode::kMix)); },
      ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr(
          "primitive 2 (\"p2\"): augmented_state.racket_velocity_mps: expected 3 values, got 0")));
  lib = randomLibrary(3, 6);
  lib[1].basis = tp::GaussianBasis(20, lib[1].alpha_z, 0.6);
  EXPECT_THAT([&] { MompPolicy m(lib, config(MompMode::kMix)); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("primitive 1 does not share")));
  EXPECT_THAT([&] { parseMompMode("blend"); }, ::testing::ThrowsMessage<std::invalid_argument>(
                                                   ::testing::HasSubstr("momp mode = \"blend\"")));
  MompPolicy ok(randomLibrary(2, 7), config(MompMode::kMix));
  EXPECT_THROW(ok.learn(1.0), std::logic_error);
  EXPECT_THROW(ok.step(0.002), std::logic_error);
}

}  // namespace
}  // namespace ttsim::learning
