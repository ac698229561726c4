// The analytic player's return planning: shooting against closed forms, the racket law
// against its own inverse and against the world's impact law (two implementations).
#include <gtest/gtest.h>

#include <cmath>

#include "models/ball/ball_model.h"
#include "models/ball/racket.h"
#include "plugins/player/return_planner.h"

namespace ttsim::player {
namespace {

TEST(ReturnPlanner, DragFreeShootingIsTheBallisticClosedForm) {
  FlightModel m;
  m.drag_k_per_m = 0.0;
  const Eigen::Vector3d p0(0.1, 0.0, -0.5), target(-0.2, -2.355, -0.89);
  for (double T : {0.45, 0.6, 0.9}) {
    Eigen::Vector3d v;
    ASSERT_TRUE(solveOutgoingVelocity(m, p0, target, T, v));
    Eigen::Vector3d expected = (target - p0) / T;
    expected.z() += 0.5 * m.g_mps2 * T;
    EXPECT_LT((v - expected).norm(), 1e-12) << T;
  }
}

TEST(ReturnPlanner, DragShootingLandsOnTargetAndNeedsMoreSpeed) {
  FlightModel drag, vacuum;
  vacuum.drag_k_per_m = 0.0;
  const Eigen::Vector3d p0(0.0, 0.0, -0.45), target(0.3, -2.4, -0.89);
  Eigen::Vector3d v_drag, v_vac;
  ASSERT_TRUE(solveOutgoingVelocity(drag, p0, target, 0.6, v_drag));
  ASSERT_TRUE(solveOutgoingVelocity(vacuum, p0, target, 0.6, v_vac));
  Eigen::Vector3d p = p0, v = v_drag;
  fly(drag, p, v, 0.6);
  EXPECT_LT((p - target).norm(), 1e-6);
  EXPECT_GT(v_drag.norm(), v_vac.norm() * 1.02);
}

TEST(ReturnPlanner, HeightAtPlaneOfAParabola) {
  FlightModel m;
  m.drag_k_per_m = 0.0;
  const Eigen::Vector3d p0(0, 0, 0), v0(0, -4, 2);
  // Crosses y = -1 at t = 0.25 s: z = 2·0.25 − ½ g 0.25².
  const double z = heightAtPlane(m, p0, v0, -1.0, 2.0);
  EXPECT_NEAR(z, 0.5 - 0.5 * m.g_mps2 * 0.0625, 1e-12);  // closed form
  // Integrated (a drag of 1e-14 1/m takes the RK4 path) at a coarse step: the crossing on the
  // cubic Hermite of the step's end points is exact for the parabola.
  FlightModel coarse = m;
  coarse.drag_k_per_m = 1e-14;
  coarse.step_s = 0.02;
  EXPECT_NEAR(heightAtPlane(coarse, p0, v0, -1.0, 2.0), z, 1e-9);
}

// The shooting's Jacobian from the variational equations is the derivative of the flight:
// against central differences of fly() (same steps), to the differences' own accuracy.
TEST(ReturnPlanner, VariationalJacobianIsTheFlightsDerivative) {
  FlightModel m;
  m.step_s = 0.02;
  const Eigen::Vector3d p0(0.05, 0.0, -0.4), target(0.1, -2.3, -0.89);
  for (double T : {0.45, 0.7, 1.0}) {
    const Eigen::Vector3d v = ballisticVelocity(m, p0, target, T);
    Eigen::Matrix3d J = Eigen::Matrix3d::Constant(std::nan(""));
    // One chord-free solve fills J with the exact Jacobian at its answer.
    const ReturnFlight r = solveReturnFlight(m, p0, target, T, -1.67, v, &J);
    ASSERT_TRUE(r.ok) << T;
    Eigen::Matrix3d fd;
    const double e = 1e-5;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d a = r.v_out, b = r.v_out, pa = p0, pb = p0;
      a[k] += e;
      b[k] -= e;
      fly(m, pa, a, T);
      fly(m, pb, b, T);
      fd.col(k) = (pa - pb) / (2 * e);
    }
    // J is at the last Newton iterate, within 1e-6 m of the answer's flight: far closer than
    // the differences resolve.
    EXPECT_LT((J - fd).norm(), 1e-6 * fd.norm()) << T;
  }
}

// The new shooting lands where the old one aimed: fly() of its answer (the same integrator)
// is on the target, a 0.2 ms integration of it within 1e-6 m too (the coarse step's own error
// is ~4e-8 m), and its net height is heightAtPlane's of the same flight.
TEST(ReturnPlanner, ShootingWithTheExactJacobianLandsOnTarget) {
  FlightModel m, fine;
  m.step_s = 0.02;
  fine.step_s = 0.0002;
  const Eigen::Vector3d target(0.0, -2.355, -0.89);
  for (const Eigen::Vector3d& p0 : {Eigen::Vector3d(0.05, 0.0, -0.4), Eigen::Vector3d(-0.5, 0.1, -0.25),
                                     Eigen::Vector3d(0.3, -0.1, -0.6)}) {
    for (double T : {0.45, 0.6, 0.8, 1.0}) {
      const ReturnFlight r =
          solveReturnFlight(m, p0, target, T, -1.67, ballisticVelocity(m, p0, target, T));
      ASSERT_TRUE(r.ok) << T;
      EXPECT_LE(r.iterations, 6) << T;   // quadratic convergence from the ballistic start
      Eigen::Vector3d p = p0, v = r.v_out;
      fly(m, p, v, T);
      EXPECT_LT((p - target).norm(), 1e-6) << T;
      p = p0;
      v = r.v_out;
      fly(fine, p, v, T);
      EXPECT_LT((p - target).norm(), 1.5e-6) << T;
      EXPECT_NEAR(r.z_at_plane_m, heightAtPlane(fine, p0, r.v_out, -1.67, T), 1e-6) << T;
      // The old entry point gives the same answer.
      Eigen::Vector3d v_old;
      ASSERT_TRUE(solveOutgoingVelocity(m, p0, target, T, v_old));
      EXPECT_LT((v_old - r.v_out).norm(), 1e-12) << T;
    }
  }
}

// Chord steps with a Jacobian from a nearby answer converge to the same answer (within the
// tolerance), on plain flights, and a useless Jacobian falls back to Newton.
TEST(ReturnPlanner, ChordStepsFromANeighbouringAnswerConverge) {
  FlightModel m;
  m.step_s = 0.02;
  const Eigen::Vector3d target(0.0, -2.355, -0.89), p0(0.05, 0.0, -0.4), moved(0.053, 0.0, -0.402);
  const double T = 0.7;
  Eigen::Matrix3d J = Eigen::Matrix3d::Constant(std::nan(""));
  const ReturnFlight a = solveReturnFlight(m, p0, target, T, -1.67, ballisticVelocity(m, p0, target, T), &J);
  ASSERT_TRUE(a.ok);
  // The flight does not depend on where it starts: the moved point's answer is one chord
  // step away, −J⁻¹(moved − p0).
  const Eigen::Vector3d start = a.v_out - J.partialPivLu().solve(moved - p0);
  Eigen::Matrix3d J_chord = J;
  const ReturnFlight b = solveReturnFlight(m, moved, target, T, -1.67, start, &J_chord);
  const ReturnFlight cold =
      solveReturnFlight(m, moved, target, T, -1.67, ballisticVelocity(m, moved, target, T));
  ASSERT_TRUE(b.ok);
  ASSERT_TRUE(cold.ok);
  EXPECT_LE(b.iterations, 2);
  EXPECT_LT((b.v_out - cold.v_out).norm(), 1e-5);
  Eigen::Matrix3d bad = Eigen::Matrix3d::Identity() * 1e3;   // far from ∂p/∂v₀ ≈ T I
  const ReturnFlight c = solveReturnFlight(m, moved, target, T, -1.67, start, &bad);
  ASSERT_TRUE(c.ok);
  EXPECT_LT((c.v_out - cold.v_out).norm(), 1e-5);
}

// The drag-free closed forms against the integrator they replace (a drag of 1e-14 1/m
// takes the RK4 path and changes the flight by far less than 1e-9 m).
TEST(ReturnPlanner, DragFreeClosedFormsAgreeWithTheIntegrator) {
  FlightModel closed, integrated;
  closed.drag_k_per_m = 0.0;
  integrated.drag_k_per_m = 1e-14;
  const Eigen::Vector3d p0(0.05, 0.0, -0.4), target(0.1, -2.3, -0.89);
  for (double T : {0.45, 0.5, 0.75, 1.0}) {
    Eigen::Vector3d v_c, v_i;
    ASSERT_TRUE(solveOutgoingVelocity(closed, p0, target, T, v_c)) << T;
    ASSERT_TRUE(solveOutgoingVelocity(integrated, p0, target, T, v_i)) << T;
    EXPECT_LT((v_c - v_i).norm(), 1e-9) << T;
    for (double y : {-0.3, -1.67, -2.2}) {
      const double z_c = heightAtPlane(closed, p0, v_c, y, T + 0.1);
      const double z_i = heightAtPlane(integrated, p0, v_c, y, T + 0.1);
      EXPECT_NEAR(z_c, z_i, 1e-9) << T << " " << y;
    }
    // Not reached within max_s: both NaN.
    EXPECT_TRUE(std::isnan(heightAtPlane(closed, p0, v_c, -2.2, 0.05)));
    EXPECT_TRUE(std::isnan(heightAtPlane(integrated, p0, v_c, -2.2, 0.05)));
  }
  // Moving away from the plane: never crosses.
  EXPECT_TRUE(std::isnan(heightAtPlane(closed, p0, Eigen::Vector3d(0, 1, 1), -1.0, 2.0)));
}

TEST(ReturnPlanner, RacketLawInvertsExactly) {
  const double eps = 0.78;
  const Eigen::Vector3d v_in(-0.4, 3.9, -0.2);
  for (const Eigen::Vector3d& v_out :
       {Eigen::Vector3d(0.1, -4.0, 2.0), Eigen::Vector3d(-1.0, -5.5, 1.0), Eigen::Vector3d(0, -3, 3)}) {
    const RacketAim a = racketFor(v_in, v_out, eps);
    EXPECT_NEAR(a.n_W.norm(), 1.0, 1e-15);
    EXPECT_LT((reflect(v_in, a, eps) - v_out).norm(), 1e-12);
    EXPECT_LT(a.n_W.cross(a.v_W).norm(), 1e-12);  // the racket moves along its normal
  }
  EXPECT_THROW(racketFor(v_in, v_in, eps), std::invalid_argument);
  EXPECT_THROW(racketFor(v_in, -v_in, 1.5), std::invalid_argument);
}

// The world's ball meets a racket moving as planned and leaves with the planned velocity
// (up to gravity and drag over the last integrator step: the world flies with drag off here).
TEST(ReturnPlanner, WorldImpactLawAgreesWithThePlannersLaw) {
  proto::BallModelConfig cfg;
  cfg.mutable_flight()->set_drag_enabled(false);
  cfg.mutable_flight()->set_magnus_enabled(false);
  cfg.mutable_contact()->set_racket_restitution(0.78);
  cfg.mutable_contact()->set_racket_friction(0.0);
  ball::BallModel ball(cfg, "ball");
  const Eigen::Vector3d p_hit(0.0, 0.0, -0.45), v_in(0.2, 3.5, -0.3), v_out(0.1, -4.2, 1.6);
  const RacketAim aim = racketFor(v_in, v_out, 0.78);
  const double t_hit = 0.2;
  // Racket centre at contact: behind the ball along the normal by radius + half thickness.
  const double r = 0.02, h = 0.01;
  const Eigen::Vector3d c_hit = p_hit - (r + 0.5 * h) * aim.n_W;
  ball::ScriptedRacket racket(t_hit, c_hit, aim.n_W, aim.v_W);
  ball.setRacket(&racket);
  // Launch so that the ball (free flight, gravity only) is at p_hit with v_in at t_hit.
  const double g = 9.81;
  const Eigen::Vector3d v0 = v_in + Eigen::Vector3d(0, 0, g * t_hit);
  const Eigen::Vector3d p0 = p_hit - v0 * t_hit + Eigen::Vector3d(0, 0, 0.5 * g * t_hit * t_hit);
  ball.launch(0.0, p0, v0, Eigen::Vector3d::Zero());
  for (int i = 0; i < 2000 && ball.contacts().empty(); ++i) {
    ball.advanceToSeconds(ball.integratorTime() + 1e-3);
  }
  ASSERT_FALSE(ball.contacts().empty());
  const auto& c = ball.contacts().front();
  EXPECT_EQ(c.surface, proto::RACKET);
  EXPECT_NEAR(c.t_s, t_hit, 1e-6);
  EXPECT_LT((c.v_out_W - v_out).norm(), 1e-4);
}

}  // namespace
}  // namespace ttsim::player
