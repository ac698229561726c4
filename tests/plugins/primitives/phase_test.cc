// learning.md §6 checks 1–3: canonical system (Eq. 5), Gaussian basis (Eq. 7), quintic target.
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "plugins/primitives/phase.h"
#include "plugins/primitives/quintic.h"

namespace ttsim::primitives {
namespace {

TEST(CanonicalSystem, StartsAtOneAndReachesPhaseEndAtDuration) {
  const double alpha = alphaZForPhaseEnd(0.01);
  EXPECT_NEAR(alpha, 4.605170186, 1e-9);
  CanonicalSystem cs(alpha);
  cs.reset(0.5);
  EXPECT_EQ(cs.phase(), 1.0);
  for (int k = 0; k < 250; ++k) cs.step(0.002);
  EXPECT_NEAR(cs.timeS(), 0.5, 1e-14);
  EXPECT_NEAR(cs.phase(), 0.01, 1e-14);
}

TEST(CanonicalSystem, OnlineIntegrationMatchesTheExponentialAndTimePhaseRoundTrip) {
  const double alpha = alphaZForPhaseEnd(0.01);
  CanonicalSystem cs(alpha);
  cs.reset(0.8);
  for (int k = 1; k <= 400; ++k) {
    cs.step(0.001);
    const double t = k * 0.001;
    const double exact = CanonicalSystem::phaseAtTime(t, 0.8, alpha);
    ASSERT_NEAR(cs.phase(), exact, 1e-14 * k) << "step " << k;
    ASSERT_NEAR(CanonicalSystem::timeAtPhase(exact, 0.8, alpha), t, 1e-13);
  }
}

TEST(CanonicalSystem, TauChangeKeepsPhaseContinuousAndChangesItsRate) {
  const double alpha = alphaZForPhaseEnd(0.01);
  CanonicalSystem cs(alpha);
  cs.reset(1.0);
  for (int k = 0; k < 100; ++k) cs.step(0.001);
  const double z = cs.phase();
  cs.setTau(2.0);
  EXPECT_EQ(cs.phase(), z);
  cs.step(0.001);
  EXPECT_NEAR(cs.phase(), z * std::exp(-alpha * 0.001 / 2.0), 1e-15);
  EXPECT_THROW(cs.setTau(0.0), std::invalid_argument);
  EXPECT_THROW(CanonicalSystem(-1.0), std::invalid_argument);
  EXPECT_THROW(alphaZForPhaseEnd(1.0), std::invalid_argument);
}

TEST(GaussianBasis, CentresArePhasesOfEquallySpacedTimesAndNeighboursOverlap) {
  const double alpha = alphaZForPhaseEnd(0.01);
  const GaussianBasis b(10, alpha, 0.8);
  ASSERT_EQ(b.size(), 10);
  for (int j = 0; j < 10; ++j) {
    EXPECT_NEAR(b.centres()(j), CanonicalSystem::phaseAtTime(j / 9.0, 1.0, alpha), 1e-15);
  }
  EXPECT_EQ(b.centres()(0), 1.0);
  EXPECT_NEAR(b.centres()(9), 0.01, 1e-15);
  // Reference values of learning.md §1.1 (same rule, T = 1, 10 functions).
  EXPECT_NEAR(b.centres()(1), 0.599484, 1e-6);
  EXPECT_NEAR(b.widths()(0), 1.391, 1e-3);
  EXPECT_NEAR(b.widths()(8), 4999.2, 0.1);
  EXPECT_EQ(b.widths()(9), b.widths()(8));
  Eigen::VectorXd psi(10);
  for (int j = 0; j + 1 < 10; ++j) {
    b.activations(b.centres()(j + 1), psi);
    // ψ_j(μ_{j+1}) = overlap
    EXPECT_NEAR(std::exp(-b.widths()(j) * std::pow(b.centres()(j + 1) - b.centres()(j), 2)), 0.8, 1e-12);
  }
  for (double z : {1.0, 0.7, 0.31, 0.05, 0.01, 0.003}) {
    b.normalisedActivations(z, psi);
    EXPECT_NEAR(psi.sum(), 1.0, 1e-14) << "z = " << z;
    EXPECT_GE(psi.minCoeff(), 0.0);
  }
}

TEST(GaussianBasis, RejectsBadConfiguration) {
  EXPECT_THROW(GaussianBasis(1, 4.6, 0.5), std::invalid_argument);
  EXPECT_THROW(GaussianBasis(5, 4.6, 1.0), std::invalid_argument);
  Eigen::VectorXd c(3), w(2);
  c << 1, 0.5, 0.1;
  w << 1, 1;
  try {
    GaussianBasis bad(c, w, 0.5);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "basis widths: expected 3, got 2");
  }
}

void expectBoundaryConditions(const QuinticTarget& q, double t0, double h, const TargetState& a,
                              const TargetState& b) {
  const TargetState s = q.evaluate(t0), e = q.evaluate(t0 + h);
  const auto tol = [](double v) { return 1e-12 * std::max(1.0, std::abs(v)); };
  EXPECT_NEAR(s.position, a.position, tol(a.position));
  EXPECT_NEAR(s.velocity, a.velocity, tol(a.velocity));
  EXPECT_NEAR(s.acceleration, a.acceleration, tol(a.acceleration));
  EXPECT_NEAR(e.position, b.position, tol(b.position));
  EXPECT_NEAR(e.velocity, b.velocity, tol(b.velocity));
  EXPECT_NEAR(e.acceleration, b.acceleration, tol(b.acceleration));
}

TEST(QuinticTarget, MinimumJerkAndReferenceCoefficients) {
  QuinticTarget q;
  q.plan(0.0, 1.0, {0, 0, 0}, {1, 0, 0});
  const std::array<double, 6> mj{0, 0, 0, 10, -15, 6};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(q.coefficients()[i], mj[i], 1e-12);
  q.plan(0.0, 1.0, {0, 0, 0}, {0.5, 2, 0});
  const std::array<double, 6> ref{0, 0, 0, -3, 6.5, -3};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(q.coefficients()[i], ref[i], 1e-12);
}

TEST(QuinticTarget, AllSixBoundaryConditionsIncludingALargeStartTime) {
  const TargetState a{0.3, -1.2, 4.0}, b{-0.7, 2.5, -3.0};
  for (double t0 : {0.0, 1000.0}) {
    QuinticTarget q;
    q.plan(t0, 0.37, a, b);
    expectBoundaryConditions(q, t0, 0.37, a, b);
  }
  // Same polynomial in local time whatever t0 (conditioning): coefficients identical.
  QuinticTarget q0, q1;
  q0.plan(0.0, 0.37, a, b);
  q1.plan(1000.0, 0.37, a, b);
  EXPECT_EQ(q0.coefficients(), q1.coefficients());
}

TEST(QuinticTarget, ExtrapolatesWithConstantAccelerationOutsideTheInterval) {
  QuinticTarget q;
  q.plan(0.0, 0.5, {0, 0, 0}, {1, 2, 0});
  // After T_f with g̈_f = 0: constant velocity, zero acceleration (paper §2.3.2).
  const TargetState late = q.evaluate(0.7);
  EXPECT_NEAR(late.position, 1.0 + 2.0 * 0.2, 1e-14);
  EXPECT_NEAR(late.velocity, 2.0, 1e-14);
  EXPECT_EQ(late.acceleration, q.evaluate(0.5).acceleration);
  // Before the start: the start state extrapolated.
  const TargetState early = q.evaluate(-0.1);
  EXPECT_EQ(early.position, 0.0);
  EXPECT_EQ(early.velocity, 0.0);
  EXPECT_THROW(q.plan(0.0, 0.0, {}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace ttsim::primitives
