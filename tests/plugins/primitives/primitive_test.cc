// learning.md §6 checks 4, 6–11 and the DESIGN.md mixture-collapse identity.
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "plugins/primitives/primitive.h"
#include "test_util.h"

namespace ttsim::primitives {
namespace {

using testing::randomPrimitive;

struct Trace {
  Eigen::MatrixXd y, yd, ydd;
};

Trace run(Primitive& p, double dt, int steps) {
  Trace t{Eigen::MatrixXd(p.dofs(), steps + 1), Eigen::MatrixXd(p.dofs(), steps + 1),
          Eigen::MatrixXd(p.dofs(), steps + 1)};
  p.rollout(dt, steps, t.y, t.yd, t.ydd);
  return t;
}

// Check 4 and the "zero forcing makes y follow the moving target exactly": from an
// arbitrary start state (moving, accelerating), with f ≡ 0 the output IS the quintic, bit for bit,
// during the movement and after T_f.
TEST(Primitive, ZeroForcingFollowsTheMovingTargetExactly) {
  PrimitiveParameters p = randomPrimitive(Formulation::kMuelling2013, 3, 20, 0.4, 7);
  p.weights.setZero();
  Primitive prim(p);
  prim.startAsDemonstrated();
  Eigen::VectorXd g(3), gd(3), gdd(3);
  for (int k = 0; k <= 300; ++k) {  // 0.6 s: past T_f = 0.4 s
    prim.reference(prim.timeS(), g, gd, gdd);
    ASSERT_EQ(prim.position(), g) << "tick " << k;
    ASSERT_EQ(prim.velocity(), gd) << "tick " << k;
    ASSERT_EQ(prim.acceleration(), gdd) << "tick " << k;
    prim.step(0.002);
  }
  EXPECT_NEAR(prim.velocity()(0), p.goal_velocity(0), 1e-12);  // constant velocity after T_f
}

// Check 4, bolero's variant: Ijspeert, zero weights, ġ = 0, run to 1.5 τ; compared with the
// analytic critically damped response e(t) = e0 (1 + ωt) exp(−ωt), ω = α_y/(2τ).
TEST(Primitive, ZeroWeightIjspeertMatchesTheAnalyticCriticallyDampedResponse) {
  PrimitiveParameters p = randomPrimitive(Formulation::kIjspeert2002, 1, 10, 1.0, 3);
  p.weights.setZero();
  Primitive prim(p);
  Eigen::VectorXd y0(1), zero(1), goal(1);
  y0 << 0.0;
  zero << 0.0;
  goal << 1.0;
  prim.start(y0, zero, zero, goal, zero, 1.0);
  const double omega = 25.0 / 2.0;
  for (int k = 1; k <= 1500; ++k) {
    prim.step(0.001);
    const double t = k * 0.001;
    const double e = -(1.0 + omega * t) * std::exp(-omega * t);
    ASSERT_NEAR(prim.position()(0) - 1.0, e, 1e-9) << "t = " << t;
  }
  EXPECT_NEAR(prim.position()(0), 1.0, 1e-6);
  EXPECT_NEAR(prim.velocity()(0), 0.0, 1e-5);
  EXPECT_NEAR(prim.acceleration()(0), 0.0, 1e-4);
}

// Check 4: RK4 is fourth order: halving dt divides the error at T_f by ~16 (asymptotic range:
// ω·dt = α_y/(2τ)·dt <= 0.25).
TEST(Primitive, IntegrationErrorFallsWithFourthOrder) {
  const PrimitiveParameters p = randomPrimitive(Formulation::kMuelling2013, 2, 15, 0.3, 11, 200.0);
  auto finalPosition = [&](int steps) {
    Primitive prim(p);
    prim.startAsDemonstrated();
    for (int k = 0; k < steps; ++k) prim.step(0.3 / steps);
    return Eigen::VectorXd(prim.position());
  };
  const Eigen::VectorXd ref = finalPosition(6400);
  const double e1 = (finalPosition(50) - ref).norm();
  const double e2 = (finalPosition(100) - ref).norm();
  const double e3 = (finalPosition(200) - ref).norm();
  EXPECT_GT(e1 / e2, 13.0);
  EXPECT_LT(e1 / e2, 19.0);
  EXPECT_GT(e2 / e3, 13.0);
  EXPECT_LT(e2 / e3, 19.0);
}

// Check 6 (and the no-overshoot bound): the error dynamics are linear and homogeneous in the
// start state, so for ANY goal and final velocity the deviation from the moving target is exactly
// η times the deviation of the demonstration: e_new(t) = η e_demo(t). The grid includes sign
// changes, ġ_f = 0 and g_f = y0.
TEST(Primitive, GeneralisationGridScalesTheDemonstrationDeviationByEta) {
  const Demonstration hit = testing::hitSegment();
  const PrimitiveParameters p = imitate(hit, ImitationOptions{});
  const int n = p.dofs();
  const double dt = hit.sample_period_s;
  const int steps = static_cast<int>(hit.position.cols()) - 1;
  // Deviation of the demonstration reproduction from its own moving target.
  Primitive demo(p);
  demo.startAsDemonstrated();
  Eigen::MatrixXd e_demo(n, steps + 1);
  Eigen::VectorXd r(n), rd(n), rdd(n);
  for (int k = 0; k <= steps; ++k) {
    if (k > 0) demo.step(dt);
    demo.reference(demo.timeS(), r, rd, rdd);
    e_demo.col(k) = demo.position() - r;
  }
  const double scale = e_demo.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 1e-4);  // the demonstration does deviate from its quintic
  int cases = 0;
  for (double dg : {-0.5, 0.0, 0.15, 1.0}) {
    for (double gv : {-1.0, 0.0, 2.0}) {
      for (bool to_start : {false, true}) {
        const Eigen::VectorXd goal =
            to_start ? p.start_position : Eigen::VectorXd(p.goal_position.array() + dg);
        const Eigen::VectorXd goal_vel = Eigen::VectorXd::Constant(n, gv);
        Primitive prim(p);
        prim.start(p.start_position, p.start_velocity, p.start_acceleration, goal, goal_vel, p.duration_s);
        const Eigen::VectorXd eta = prim.forcingScales();
        double worst = 0.0;
        for (int k = 0; k <= steps; ++k) {
          if (k > 0) prim.step(dt);
          prim.reference(prim.timeS(), r, rd, rdd);
          const Eigen::VectorXd e = prim.position() - r;
          worst = std::max(worst, (e - eta.cwiseProduct(e_demo.col(k))).cwiseAbs().maxCoeff());
        }
        EXPECT_LT(worst, 1e-12 * std::max(1.0, eta.maxCoeff())) << "dg " << dg << " gv " << gv;
        // Final state: within η times the demonstration's own final deviation (≈1e-4 rad).
        const Eigen::VectorXd ep = (prim.position() - goal).cwiseAbs();
        const Eigen::VectorXd ev = (prim.velocity() - goal_vel).cwiseAbs();
        EXPECT_LT(ep.maxCoeff(), 1e-3 * eta.maxCoeff());
        EXPECT_LT(ev.maxCoeff(), 0.05 * eta.maxCoeff());
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 24);
}

// Check 6: a multi-DoF primitive equals its DoFs run as independent 1-DoF primitives.
TEST(Primitive, MultiDofEqualsStackedSingleDofPrimitives) {
  const PrimitiveParameters p = randomPrimitive(Formulation::kMuelling2013, 4, 12, 0.35, 5);
  Primitive multi(p);
  multi.startAsDemonstrated();
  const Trace tm = run(multi, 0.002, 200);
  for (int d = 0; d < 4; ++d) {
    PrimitiveParameters q = p;
    q.weights = p.weights.row(d);
    for (auto* v : {&q.start_position, &q.start_velocity, &q.start_acceleration, &q.goal_position,
                    &q.goal_velocity, &q.goal_acceleration, &q.amplitude}) {
      *v = Eigen::VectorXd::Constant(1, (*v)(d));
    }
    Primitive single(q);
    single.startAsDemonstrated();
    const Trace ts = run(single, 0.002, 200);
    EXPECT_LT((ts.y.row(0) - tm.y.row(d)).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((ts.yd.row(0) - tm.yd.row(d)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((ts.ydd.row(0) - tm.ydd.row(d)).cwiseAbs().maxCoeff(), 1e-10);
  }
}

// Check 7: η = exp(g_f − y0)/exp(a); exactly 1 on the demonstration, so the η code path
// reproduces the demonstration bit for bit; per DoF; defined for a = 0.
TEST(Primitive, EtaIsOneOnTheDemonstrationAndExponentialOtherwise) {
  PrimitiveParameters p = randomPrimitive(Formulation::kMuelling2013, 3, 10, 0.3, 9);
  p.amplitude(2) = 0.0;
  p.goal_position(2) = p.start_position(2);  // a zero-amplitude DoF
  Primitive with_eta(p);
  with_eta.startAsDemonstrated();
  EXPECT_EQ(with_eta.forcingScales(), Eigen::VectorXd::Ones(3));
  PrimitiveParameters q = p;
  q.scale_forcing = false;
  Primitive without_eta(q);
  without_eta.startAsDemonstrated();
  const Trace a = run(with_eta, 0.002, 150), b = run(without_eta, 0.002, 150);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.ydd, b.ydd);
  for (double delta : {-2.0, -0.5, 0.3, 1.0, 3.0}) {
    Primitive prim(p);
    const Eigen::VectorXd goal = p.goal_position.array() + delta;
    prim.start(p.start_position, p.start_velocity, p.start_acceleration, goal, p.goal_velocity, 0.3);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(prim.forcingScales()(d), std::exp(delta), 1e-13 * std::exp(delta));
  }
  // Ijspeert/Kober: ratio of amplitudes, disabled for a ≈ 0.
  EXPECT_DOUBLE_EQ(forcingScale(Formulation::kKober2010, true, 1.5, 0.5, 0.5), 2.0);
  EXPECT_EQ(forcingScale(Formulation::kIjspeert2002, true, 1.5, 0.5, 0.0), 1.0);
  EXPECT_EQ(forcingScale(Formulation::kMuelling2013, false, 9.0, 0.0, 0.0), 1.0);
}

// Check 8: temporal scaling. T → kT with ẏ0/k, ÿ0/k², ġ_f/k gives y_k(k t) = y(t).
TEST(Primitive, TemporalScalingStretchesTheTrajectory) {
  const PrimitiveParameters p = randomPrimitive(Formulation::kMuelling2013, 2, 15, 0.4, 13);
  for (double k : {2.0, 0.5}) {
    Primitive base(p), scaled(p);
    base.startAsDemonstrated();
    scaled.start(p.start_position, p.start_velocity / k, p.start_acceleration / (k * k), p.goal_position,
                 p.goal_velocity / k, k * p.duration_s);
    const Trace a = run(base, 0.002, 200), b = run(scaled, 0.002 * k, 200);
    EXPECT_LT((a.y - b.y).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((a.yd - k * b.yd).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((a.ydd - k * k * b.ydd).cwiseAbs().maxCoeff(), 1e-8);
  }
}

// Check 9: step-wise execution equals the batch roll-out bit for bit (also across a re-plan).
TEST(Primitive, StepwiseEqualsBatchBitForBit) {
  for (Formulation f : {Formulation::kIjspeert2002, Formulation::kKober2010, Formulation::kMuelling2013}) {
    const PrimitiveParameters p = randomPrimitive(f, 7, 30, 0.5, 17);
    Primitive a(p), b(p);
    a.startAsDemonstrated();
    b.startAsDemonstrated();
    const Trace batch = run(a, 0.002, 300);
    for (int k = 1; k <= 300; ++k) {
      b.step(0.002);
      ASSERT_EQ(b.position(), batch.y.col(k)) << formulationName(f) << " tick " << k;
      ASSERT_EQ(b.velocity(), batch.yd.col(k));
      ASSERT_EQ(b.acceleration(), batch.ydd.col(k));
    }
  }
}

// Check 10: online goal, final-velocity and duration changes re-plan from the current target
// state, so the commanded acceleration is continuous; re-solving from the start (the public codes'
// behaviour) makes it jump.
TEST(Primitive, OnlineGoalChangeKeepsAccelerationContinuous) {
  const Demonstration hit = testing::hitSegment();
  const PrimitiveParameters p = imitate(hit, ImitationOptions{});
  const double dt = hit.sample_period_s;
  const int steps = static_cast<int>(hit.position.cols()) - 1;
  const Eigen::VectorXd goal = p.goal_position.array() + 0.2;
  const Eigen::VectorXd goal_vel = p.goal_velocity.array() + 0.5;
  double jump_current = 0.0, jump_start = 0.0, max_tick_change = 0.0;
  for (ReplanMode mode : {ReplanMode::kFromCurrentState, ReplanMode::kFromStart}) {
    Primitive prim(p);
    prim.startAsDemonstrated();
    Eigen::VectorXd prev = prim.acceleration();
    for (int k = 1; k <= steps; ++k) {
      prim.step(dt);
      if (mode == ReplanMode::kFromCurrentState) {
        max_tick_change = std::max(max_tick_change, (prim.acceleration() - prev).cwiseAbs().maxCoeff());
      }
      prev = prim.acceleration();
      if (k == steps / 2) {
        const Eigen::VectorXd y = prim.position(), yd = prim.velocity(), ydd = prim.acceleration();
        prim.changeGoal(goal, goal_vel, mode);
        EXPECT_LT((prim.position() - y).cwiseAbs().maxCoeff(), 1e-12);
        EXPECT_LT((prim.velocity() - yd).cwiseAbs().maxCoeff(), 1e-12);
        const double jump = (prim.acceleration() - ydd).cwiseAbs().maxCoeff();
        (mode == ReplanMode::kFromCurrentState ? jump_current : jump_start) = jump;
        prev = prim.acceleration();
      }
    }
    if (mode == ReplanMode::kFromCurrentState) {
      // η is frozen at start (= 1 here), so the final error is the demonstration's own residual.
      EXPECT_LT((prim.position() - goal).cwiseAbs().maxCoeff(), 1e-3);
      EXPECT_LT((prim.velocity() - goal_vel).cwiseAbs().maxCoeff(), 0.05);
    }
  }
  EXPECT_LT(jump_current, 1e-9);
  EXPECT_GT(jump_start, 10.0 * max_tick_change);  // a step far larger than any tick-to-tick change
}

TEST(Primitive, ZeroForcingReachesAGoalChangedOnlineExactly) {
  PrimitiveParameters p = randomPrimitive(Formulation::kMuelling2013, 3, 10, 0.4, 21);
  p.weights.setZero();
  Primitive prim(p);
  prim.startAsDemonstrated();
  for (int k = 0; k < 80; ++k) prim.step(0.002);
  const Eigen::VectorXd goal = p.goal_position.array() - 0.3, goal_vel = p.goal_velocity.array() + 1.0;
  prim.changeGoal(goal, goal_vel);
  for (int k = 80; k < 200; ++k) prim.step(0.002);
  EXPECT_LT((prim.position() - goal).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((prim.velocity() - goal_vel).cwiseAbs().maxCoeff(), 1e-11);
}

TEST(Primitive, OnlineDurationChangeRetimesPhaseAndTarget) {
  PrimitiveParameters p = randomPrimitive(Formulation::kMuelling2013, 3, 10, 0.4, 23);
  Primitive prim(p);
  prim.startAsDemonstrated();
  for (int k = 0; k < 100; ++k) prim.step(0.002);
  const Eigen::VectorXd ydd = prim.acceleration();
  prim.changeDuration(0.5);
  EXPECT_LT((prim.acceleration() - ydd).cwiseAbs().maxCoeff(), 1e-9);
  for (int k = 100; k < 250; ++k) prim.step(0.002);
  EXPECT_NEAR(prim.timeS(), 0.5, 1e-13);
  EXPECT_NEAR(prim.phase(), 0.01, 1e-13);  // z(T_f) = z_end at the new T_f
  Eigen::VectorXd r(3), rd(3), rdd(3);
  prim.reference(0.5, r, rd, rdd);
  EXPECT_LT((r - p.goal_position).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((rd - p.goal_velocity).cwiseAbs().maxCoeff(), 1e-11);
  EXPECT_THROW(prim.changeDuration(0.6), std::logic_error);  // already at T_f
  Primitive other(p);
  other.startAsDemonstrated();
  other.step(0.002);
  EXPECT_THROW(other.changeDuration(0.001), std::invalid_argument);
}

// Ijspeert and Kober have no re-planning: position and velocity stay continuous, the
// acceleration jumps (documented behaviour).
TEST(Primitive, KoberGoalChangeMovesTheLinearTarget) {
  const PrimitiveParameters p = randomPrimitive(Formulation::kKober2010, 2, 10, 0.4, 25);
  Primitive prim(p);
  prim.startAsDemonstrated();
  for (int k = 0; k < 100; ++k) prim.step(0.002);
  const Eigen::VectorXd y = prim.position(), ydd = prim.acceleration();
  prim.changeGoal(p.goal_position.array() + 0.2, p.goal_velocity);
  EXPECT_LT((prim.position() - y).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT((prim.acceleration() - ydd).cwiseAbs().maxCoeff(), 1.0);
  Eigen::VectorXd r(2), rd(2), rdd(2);
  prim.reference(0.4, r, rd, rdd);
  EXPECT_LT((r - (p.goal_position.array() + 0.2).matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

// Check 11: defined behaviour before the start and after T_f.
TEST(Primitive, DefinedOutsideTheMovementInterval) {
  const PrimitiveParameters p = randomPrimitive(Formulation::kMuelling2013, 2, 10, 0.3, 27);
  Primitive prim(p);
  EXPECT_THROW(prim.step(0.002), std::logic_error);
  Eigen::VectorXd r(2), rd(2), rdd(2);
  EXPECT_THROW(prim.reference(0.0, r, rd, rdd), std::logic_error);
  prim.startAsDemonstrated();
  prim.reference(-0.1, r, rd, rdd);  // before the start: start state, constant acceleration
  EXPECT_LT((rdd - p.start_acceleration).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_THROW(prim.step(0.0), std::invalid_argument);
  double max_dev_in = 0.0, max_dev_late = 0.0;
  for (int k = 1; k <= 600; ++k) {  // to 4 T_f
    prim.step(0.002);
    prim.reference(prim.timeS(), r, rd, rdd);
    const double dev = (prim.position() - r).cwiseAbs().maxCoeff();
    if (k <= 150) max_dev_in = std::max(max_dev_in, dev);          // during the movement
    if (k > 450) max_dev_late = std::max(max_dev_late, dev);       // beyond 3 T_f
    ASSERT_TRUE(prim.position().allFinite());
  }
  // After T_f the target moves on with ġ_f, zero acceleration; the output converges onto it.
  EXPECT_LT(max_dev_late, max_dev_in);
  EXPECT_LT((rd - p.goal_velocity).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(rdd.cwiseAbs().maxCoeff(), 1e-10);  // g̈_f = 0 up to the quintic's rounding
  EXPECT_THROW(prim.changeGoal(p.goal_position, p.goal_velocity), std::logic_error);
}

TEST(Primitive, RejectsWrongSizesWithExpectedAndGot) {
  const PrimitiveParameters p = randomPrimitive(Formulation::kMuelling2013, 3, 10, 0.3, 29);
  Primitive prim(p);
  const Eigen::VectorXd two = Eigen::VectorXd::Zero(2), three = Eigen::VectorXd::Zero(3);
  try {
    prim.start(two, three, three, three, three, 0.3);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "y0: expected 3, got 2");
  }
  EXPECT_THROW(prim.start(three, three, three, three, three, 0.0), std::invalid_argument);
  PrimitiveParameters bad = p;
  bad.weights.resize(3, 9);
  try {
    Primitive broken(bad);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "weights cols: expected 10, got 9");
  }
}

// DESIGN.md mixture collapse: L primitives sharing the canonical system and the moving target,
// mixed with normalised weights c_i, equal one primitive with the blended forcing Σ c_i η_i f_i.
TEST(Primitive, MixtureOfPrimitivesCollapsesToOneBlendedPrimitive) {
  for (Formulation f : {Formulation::kMuelling2013, Formulation::kKober2010}) {
    const int L = 5, n = 7, steps = 250;
    const double T = 0.5, dt = 0.002;
    std::vector<PrimitiveParameters> lib;
    for (int i = 0; i < L; ++i) {
      PrimitiveParameters p = randomPrimitive(f, n, 25, T, 100 + i);
      lib.push_back(p);  // each has its own demo amplitude a_i, hence its own η_i
    }
    const PrimitiveParameters& p0 = lib[0];
    const Eigen::VectorXd y0 = p0.start_position, yd0 = p0.start_velocity, ydd0 = p0.start_acceleration;
    const Eigen::VectorXd goal = p0.goal_position.array() + 0.3, goal_vel = p0.goal_velocity.array() - 0.4;
    const CounterRng rng(99, 7);
    Eigen::VectorXd c(L);
    for (int i = 0; i < L; ++i) c(i) = rng.uniform(static_cast<uint64_t>(i), 0.1, 1.0);
    c /= c.sum();
    Eigen::MatrixXd mix_y = Eigen::MatrixXd::Zero(n, steps + 1), mix_yd = mix_y, mix_ydd = mix_y;
    std::vector<const PrimitiveParameters*> ptrs;
    for (int i = 0; i < L; ++i) {
      Primitive prim(lib[static_cast<size_t>(i)]);
      prim.start(y0, yd0, ydd0, goal, goal_vel, T);
      const Trace t = run(prim, dt, steps);
      mix_y += c(i) * t.y;
      mix_yd += c(i) * t.yd;
      mix_ydd += c(i) * t.ydd;
      ptrs.push_back(&lib[static_cast<size_t>(i)]);
    }
    Primitive blended(collapseMixture(ptrs, c, y0, goal));
    blended.start(y0, yd0, ydd0, goal, goal_vel, T);
    const Trace t = run(blended, dt, steps);
    EXPECT_LT((t.y - mix_y).cwiseAbs().maxCoeff(), 1e-12) << formulationName(f);
    EXPECT_LT((t.yd - mix_yd).cwiseAbs().maxCoeff(), 1e-12) << formulationName(f);
    EXPECT_LT((t.ydd - mix_ydd).cwiseAbs().maxCoeff() / std::max(1.0, mix_ydd.cwiseAbs().maxCoeff()), 1e-12);
  }
  const PrimitiveParameters a = randomPrimitive(Formulation::kMuelling2013, 2, 10, 0.5, 1);
  const PrimitiveParameters b = randomPrimitive(Formulation::kMuelling2013, 2, 10, 0.6, 2);
  EXPECT_THROW(collapseMixture({&a, &b}, Eigen::Vector2d(0.5, 0.5), a.start_position, a.goal_position),
               std::invalid_argument);
}

}  // namespace
}  // namespace ttsim::primitives
