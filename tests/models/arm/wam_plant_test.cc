// The Simbody WAM against the Eigen kinematics (two implementations, 1e-12), its dynamics
// against itself (inverse vs forward), and gravity compensation over 2 s.
#include "models/arm/wam_plant.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>

#include "models/arm/arm_params.h"
#include "models/arm/controller.h"
#include "models/arm/table_guard.h"
#include "plugins/kinematics/wam_kinematics.h"
#include "plugins/kinematics/wam_kinematics_proto.h"

#include "tests/models/arm/random_q.h"

namespace ttsim::arm {
namespace {

using testing::randomQ;

Vector7d restQ() {
  Vector7d q;
  for (int i = 0; i < kDof; ++i) q[i] = wam7wParams().rest_q_rad(i);
  return q;
}

TEST(WamPlant, SimbodyKinematicsMatchEigenTo1e12AtRandomConfigurations) {
  PlantOptions simbody;
  simbody.backend = DynamicsBackend::kSimbody;
  const WamPlant plant(wam7wParams(), simbody);
  const kinematics::WamKinematics kin(kinematics::kinematicParamsFromProto(wam7wParams()));
  const DhChain chain(wam7wParams());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int n = 0; n < 100; ++n) {
    const Vector7d q = randomQ(rng);
    Vector7d qd;
    for (int i = 0; i < kDof; ++i) qd[i] = u(rng);
    // Link frames.
    std::array<Eigen::Isometry3d, 8> X_s, X_e;
    plant.linkFrames(q, X_s);
    kin.frames(q, X_e);
    for (int i = 0; i < 8; ++i) {
      EXPECT_LT((X_s[i].matrix() - X_e[i].matrix()).cwiseAbs().maxCoeff(), 1e-12) << "frame " << i;
    }
    // The guard's own DH chain.
    std::array<Eigen::Isometry3d, 8> X_c;
    chain.frames(q, X_c);
    for (int i = 0; i < 8; ++i) {
      EXPECT_LT((X_s[i].matrix() - X_c[i].matrix()).cwiseAbs().maxCoeff(), 1e-12) << "frame " << i;
    }
    // Racket pose, normal and velocity (Simbody station velocity vs Jacobian · q̇).
    const Eigen::Isometry3d R_s = plant.racketPose(q);
    Eigen::Isometry3d R_e;
    kinematics::Matrix67d J;
    kin.racketJacobian(q, R_e, J);
    EXPECT_LT((R_s.matrix() - R_e.matrix()).cwiseAbs().maxCoeff(), 1e-12);
    const RacketState r = plant.racketState(q, qd);
    EXPECT_LT((r.p_W_m - R_e.translation()).norm(), 1e-12);
    EXPECT_LT((r.n_W - R_e.linear().col(2)).norm(), 1e-12);
    EXPECT_LT((r.v_W_mps - J.topRows<3>() * qd).norm(), 1e-12);
  }
}

TEST(WamPlant, HangsFromTheCeilingWithTheRacket) {
  const WamPlant plant(wam7wParams());
  // Straight down: shoulder 0.346 m below the base, then 0.55 + 0.3 + 0.3 m of arm and racket.
  const Eigen::Isometry3d X = plant.racketPose(Vector7d::Zero());
  EXPECT_NEAR(X.translation().z(), -(0.346 + 0.55 + 0.30 + 0.30), 1e-12);
  EXPECT_NEAR(X.translation().head<2>().norm(), 0.0, 1e-12);
  // The moving mass: libbarrett's 19.46 kg plus the 0.18 kg racket.
  EXPECT_NEAR(plant.totalMass_kg(), 19.4583 + 0.18, 1e-3);
  // Swinging the shoulder forward (q2 > 0) moves the arm towards the opponent (−y).
  Vector7d q = Vector7d::Zero();
  q[1] = 0.5;
  EXPECT_LT(plant.racketPose(q).translation().y(), -0.5);
}

TEST(WamPlant, InverseAndForwardDynamicsAgree) {
  const WamPlant plant(wam7wParams());
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int n = 0; n < 50; ++n) {
    const Vector7d q = randomQ(rng);
    Vector7d qd, qdd, tau, qdd_back;
    for (int i = 0; i < kDof; ++i) {
      qd[i] = u(rng);
      qdd[i] = 10 * u(rng);
    }
    plant.inverseDynamics(q, qd, qdd, tau);
    plant.forwardDynamics(q, qd, tau, qdd_back);
    EXPECT_LT((qdd_back - qdd).cwiseAbs().maxCoeff(), 1e-8 * (1 + qdd.cwiseAbs().maxCoeff()));
  }
}

// Gravity compensation: hold the rest posture with the controller's computed torque
// (ID(q_rest, 0, 0) + PD, zero-order hold at 500 Hz), integrating every period (no rest
// skipping here: WamPlant integrates whatever it is given).
TEST(WamPlant, GravityCompensationHoldsTheArmWithin1e6RadFor2s) {
  WamPlant plant(wam7wParams());
  const ComputedTorqueController ctrl(wam7wParams());
  const Vector7d q0 = restQ();
  plant.reset(q0, Vector7d::Zero());
  double worst = 0.0;
  Vector7d tau;
  for (int k = 0; k < 1000; ++k) {
    ctrl.compute(plant, plant.q(), plant.qd(), q0, Vector7d::Zero(), Vector7d::Zero(), tau);
    plant.setTorque(tau);
    plant.stepPeriod();
    worst = std::max(worst, (plant.q() - q0).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_EQ(plant.stats().periods, 1000);
  EXPECT_EQ(plant.stats().skipped, 0);
  // Without the torque the arm falls: the test above is not vacuous.
  plant.reset(q0, Vector7d::Zero());
  plant.setTorque(Vector7d::Zero());
  for (int k = 0; k < 50; ++k) plant.stepPeriod();
  EXPECT_GT((plant.q() - q0).cwiseAbs().maxCoeff(), 1e-2);
}

// The simulation study's world: the WAM's base 1.67 m above the floor, a 0.76 m table 0.3 m
// from the robot.
proto::World simulationWorld() {
  proto::World w;
  w.set_base_height_m(1.67);
  w.mutable_table()->set_distance_m(0.3);
  w.mutable_table()->set_height_m(0.76);
  return w;
}

TEST(TableGuard, TableFromTheScenarioWorldAndExactDistances) {
  const TableBox t = tableBoxFromWorld(simulationWorld());
  EXPECT_NEAR(t.topZ_W_m(), -0.91, 1e-12);
  EXPECT_NEAR(t.center_W_m().y(), -(0.3 + 1.37), 1e-12);
  const TableGuard guard(wam7wParams(), t);
  const WamPlant plant(wam7wParams());
  // Straight down, the racket hangs behind and below the table, its blade in the y-z plane:
  // the nearest table point is the bottom of the near edge, (y, z) = (−0.3, top − thickness),
  // and the blade's nearest point lies 8 cm from its centre towards it.
  std::array<Eigen::Isometry3d, 8> X;
  plant.linkFrames(Vector7d::Zero(), X);
  const RacketState r = plant.racketState(Vector7d::Zero(), Vector7d::Zero());
  ASSERT_NEAR(std::abs(r.n_W.x()), 1.0, 1e-12);
  const double dy = -t.near_edge_distance_m - r.p_W_m.y();
  const double dz = (t.topZ_W_m() - t.thickness_m) - r.p_W_m.z();
  const auto all = guard.allDistances(X);
  const int racket = guard.geometryCount() - 1;
  EXPECT_EQ(guard.geometryName(racket), "racket");
  EXPECT_NEAR(all[racket], std::hypot(dy, dz) - 0.08, 1e-6);  // GJK accuracy (engine.md §2.3)
  // The broad phase never reports more than the exact distance.
  const TableDistance d = guard.minDistance(X, 0.0);
  EXPECT_LE(d.distance_m, *std::min_element(all.begin(), all.end()) + 1e-9);
}

// The displacement bound (what lets a stroke check skip configurations) covers the change
// of every geometry's exact distance to the table, for joint moves small and large.
TEST(TableGuard, DisplacementBoundCoversEveryDistanceChange) {
  const TableGuard guard(wam7wParams(), tableBoxFromWorld(simulationWorld()));
  const DhChain chain(wam7wParams());
  std::mt19937_64 rng(5);
  int moved = 0;
  for (double scale : {0.01, 0.1, 0.5}) {
    std::uniform_real_distribution<double> u(-scale, scale);
    for (int n = 0; n < 60; ++n) {
      const Vector7d q = randomQ(rng);
      Vector7d dq;
      for (int i = 0; i < kDof; ++i) dq[i] = u(rng);
      std::array<Eigen::Isometry3d, 8> X0, X1;
      chain.frames(q, X0);
      chain.frames(q + dq, X1);
      const auto d0 = guard.allDistances(X0), d1 = guard.allDistances(X1);
      const double bound = guard.displacementBound_m(dq);
      for (std::size_t g = 0; g < d0.size(); ++g) {
        // Distances clamp at 0 in contact, which only shrinks the change.
        EXPECT_LE(std::abs(d1[g] - d0[g]), bound + 1e-6) << guard.geometryName(static_cast<int>(g));
        if (std::abs(d1[g] - d0[g]) > 1e-3) ++moved;
      }
      // A single joint: the racket's frame origin moves no farther than the bound either.
      Vector7d one = Vector7d::Zero();
      one[0] = dq[0];
      chain.frames(q + one, X1);
      EXPECT_LE((X1[7].translation() - X0[7].translation()).norm(), guard.displacementBound_m(one) + 1e-12);
    }
  }
  EXPECT_GT(moved, 100);   // the moves did change the distances
}

// The box bound of checkClearance is a lower bound on every geometry's exact distance, and
// checkClearance gives minDistance's verdict (and, when a geometry is too close, its very
// result) at clearances around the player's, over configurations across the joint space.
TEST(TableGuard, CheckClearanceNeverPassesAConfigurationMinDistanceFails) {
  const TableGuard guard(wam7wParams(), tableBoxFromWorld(simulationWorld()));
  const DhChain chain(wam7wParams());
  std::mt19937_64 rng(7);
  int passed = 0, failed = 0, skipped_by_box = 0;
  for (int n = 0; n < 1500; ++n) {
    const Vector7d q = randomQ(rng);
    std::array<Eigen::Isometry3d, 8> X;
    chain.frames(q, X);
    const auto all = guard.allDistances(X);
    const double exact_min = *std::min_element(all.begin(), all.end());
    for (int g = 0; g < guard.geometryCount(); ++g) {
      // GJK is ≈1e-7 accurate (engine.md §2.3).
      EXPECT_LE(guard.boxLowerBound_m(X, g), all[g] + 1e-7) << guard.geometryName(g);
    }
    for (double clear : {0.0, 0.05, 0.055, 0.2}) {
      const TableDistance ref = guard.minDistance(X, clear);
      const TableDistance d = guard.checkClearance(X, clear);
      ASSERT_EQ(d.distance_m >= clear, ref.distance_m >= clear) << "clearance " << clear;
      if (ref.distance_m < clear) {
        ++failed;
        EXPECT_EQ(d.distance_m, ref.distance_m);
        EXPECT_EQ(d.geometry, ref.geometry);
        EXPECT_EQ(d.exact, ref.exact);
      } else {
        ++passed;
        EXPECT_LE(d.distance_m, exact_min + 1e-7);  // still a lower bound to reuse
        // minDistance needed FCL for its nearest geometry; checkClearance did not.
        if (ref.exact && !d.exact) ++skipped_by_box;
      }
    }
  }
  // Both verdicts occur, and the box bound did decide some configurations.
  EXPECT_GT(failed, 300);
  EXPECT_GT(passed, 300);
  EXPECT_GT(skipped_by_box, 50);  // 145 of 1500 x 4 with this seed
}

// DhChain writes the frame products out by hand; they are Eigen's Isometry3d products of the
// DH transforms, bit for bit (so the guard's distances did not move by a rounding error).
TEST(TableGuard, DhChainMatchesTheIsometryProductBitForBit) {
  const auto& p = wam7wParams();
  const DhChain chain(p);
  std::mt19937_64 rng(9);
  for (int n = 0; n < 20000; ++n) {
    const Vector7d q = randomQ(rng);
    std::array<Eigen::Isometry3d, 8> X, Y;
    chain.frames(q, X);
    const Eigen::Quaterniond q_base(p.base_qw(), p.base_qx(), p.base_qy(), p.base_qz());
    Y[0] = Eigen::Isometry3d::Identity();
    Y[0].linear() = q_base.toRotationMatrix();
    Y[0].translation() = Y[0].linear() * Eigen::Vector3d(0.0, 0.0, p.base_to_shoulder_m());
    for (int i = 0; i < 7; ++i) {
      const auto& j = p.joint(i);
      const double ca = std::cos(j.dh_alpha_rad()), sa = std::sin(j.dh_alpha_rad());
      const double th = q[i] + j.dh_theta_offset_rad(), ct = std::cos(th), st = std::sin(th);
      Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
      D.linear() << ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca;
      D.translation() << j.dh_a_m() * ct, j.dh_a_m() * st, j.dh_d_m();
      Y[i + 1] = Y[i] * D;
    }
    for (int i = 0; i < 8; ++i) {
      ASSERT_EQ(std::memcmp(X[i].data(), Y[i].data(), sizeof(double) * 16), 0)
          << "frame " << i << " at sample " << n;
    }
  }
}

TEST(WamPlant, FixedStepMustDivideThePeriod) {
  PlantOptions o;
  o.fixed_step_s = 0.0015;
  EXPECT_THROW(WamPlant(wam7wParams(), o), std::invalid_argument);
}

TEST(WamPlant, FrictionOptionDampsAFreeSwing) {
  PlantOptions o;
  o.backend = DynamicsBackend::kSimbody;  // the integrators below are Simbody's
  o.friction = true;
  o.integrator = IntegratorKind::kSemiExplicitEuler;
  EXPECT_THROW(WamPlant(wam7wParams(), o), std::invalid_argument);  // explicit Euler: unstable
  o.integrator = IntegratorKind::kRungeKuttaMerson;
  PlantOptions o0 = o;
  o0.friction = false;
  WamPlant with(wam7wParams(), o), without(wam7wParams(), o0);
  Vector7d qd = Vector7d::Zero();
  qd[0] = 2.0;  // spin the base yaw: gravity does not act on it
  Vector7d q = restQ();
  with.reset(q, qd);
  without.reset(q, qd);
  Vector7d qdd_f, qdd_0;
  with.forwardDynamics(q, qd, Vector7d::Zero(), qdd_f);
  without.forwardDynamics(q, qd, Vector7d::Zero(), qdd_0);
  // The difference is M⁻¹ τ_friction with τ_friction[0] = −1.98 · 2 − 0.
  Vector7d tau_back;
  with.inverseDynamics(q, qd, qdd_f - qdd_0, tau_back);
  Vector7d tau_gc;
  with.inverseDynamics(q, qd, Vector7d::Zero(), tau_gc);
  // ID(q, qd, a) − ID(q, qd, 0) = M a
  EXPECT_NEAR((tau_back - tau_gc)[0], -1.98 * 2.0, 1e-9);
  for (int k = 0; k < 100; ++k) {
    with.stepPeriod();
    without.stepPeriod();
  }
  EXPECT_LT(std::abs(with.qd()[0]), std::abs(without.qd()[0]));
}

}  // namespace
}  // namespace ttsim::arm
