// The Eigen rigid-body chain (rigid_body.h) and WamPlant's Eigen backend against the Simbody
// backend (two implementations of one model), against itself (forward ∘ inverse, symmetry and
// definiteness of M) and against physics (energy conservation of the free arm).
#include "models/arm/rigid_body.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>
#include <string>

#include "models/arm/arm_params.h"
#include "models/arm/controller.h"
#include "models/arm/trajectory.h"
#include "models/arm/wam_plant.h"

#include "tests/models/arm/random_q.h"

namespace ttsim::arm {
namespace {

using testing::randomQ;

Vector7d randomV(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vector7d v;
  for (int i = 0; i < kDof; ++i) v[i] = u(rng);
  return v;
}

Vector7d restQ() {
  Vector7d q;
  for (int i = 0; i < kDof; ++i) q[i] = wam7wParams().rest_q_rad(i);
  return q;
}

PlantOptions options(DynamicsBackend backend, bool friction, bool cable) {
  PlantOptions o;
  o.backend = backend;
  o.friction = friction;
  o.cable_transmission = cable;
  return o;
}

std::string label(bool friction, bool cable) {
  return std::string(friction ? "friction" : "no friction") + (cable ? ", cable" : ", no cable");
}

// M(q) by columns of Simbody's inverse dynamics: M e_j = ID(q, 0, e_j) − ID(q, 0, 0).
Matrix7d simbodyMassMatrix(const WamPlant& simbody, const Vector7d& q) {
  Matrix7d M;
  Vector7d g, col;
  simbody.inverseDynamics(q, Vector7d::Zero(), Vector7d::Zero(), g);
  for (int j = 0; j < kDof; ++j) {
    simbody.inverseDynamics(q, Vector7d::Zero(), Vector7d::Unit(j), col);
    M.col(j) = col - g;
  }
  return M;
}

TEST(RigidBodyChain, MassMatrixIsSymmetricPositiveDefiniteAndEqualsSimbodys) {
  const RigidBodyChain chain(wam7wParams());
  const WamPlant simbody(wam7wParams(), options(DynamicsBackend::kSimbody, false, false));
  std::mt19937_64 rng(21);
  RigidBodyChain::Kinematics k;
  for (int n = 0; n < 200; ++n) {
    const Vector7d q = randomQ(rng);
    chain.kinematics(q, k);
    Matrix7d M;
    chain.massMatrix(k, M);
    EXPECT_EQ((M - M.transpose()).cwiseAbs().maxCoeff(), 0.0);
    const Eigen::SelfAdjointEigenSolver<Matrix7d> eig(M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << "q = " << q.transpose();
    const Matrix7d Ms = simbodyMassMatrix(simbody, q);
    EXPECT_LT((M - Ms).norm(), 1e-10 * Ms.norm()) << "q = " << q.transpose();
  }
}

// Both backends of WamPlant at random (q, q̇, q̈, τ), with every option that changes the
// dynamics: inverse and forward dynamics agree to 1e-9, and the Eigen forward dynamics
// inverts the Eigen inverse dynamics.
TEST(RigidBodyChain, InverseAndForwardDynamicsEqualSimbodysWithEveryOption) {
  for (const bool friction : {false, true}) {
    for (const bool cable : {false, true}) {
      SCOPED_TRACE(label(friction, cable));
      const WamPlant eigen(wam7wParams(), options(DynamicsBackend::kEigen, friction, cable));
      const WamPlant simbody(wam7wParams(), options(DynamicsBackend::kSimbody, friction, cable));
      std::mt19937_64 rng(22);
      for (int n = 0; n < 200; ++n) {
        const Vector7d q = randomQ(rng), qd = randomV(rng, 5.0), qdd = randomV(rng, 100.0),
                       tau = randomV(rng, 30.0);
        Vector7d te, ts;
        eigen.inverseDynamics(q, qd, qdd, te);
        simbody.inverseDynamics(q, qd, qdd, ts);
        EXPECT_LT((te - ts).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + ts.cwiseAbs().maxCoeff()));
        Vector7d ae, as;
        eigen.forwardDynamics(q, qd, tau, ae);
        simbody.forwardDynamics(q, qd, tau, as);
        EXPECT_LT((ae - as).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + as.cwiseAbs().maxCoeff()));
        if (!friction) {  // forward(inverse(q̈)) = q̈ (the friction is in forward only)
          Vector7d back;
          eigen.forwardDynamics(q, qd, te, back);
          EXPECT_LT((back - qdd).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + qdd.cwiseAbs().maxCoeff()));
        }
      }
    }
  }
}

TEST(RigidBodyChain, FramesAndRacketEqualSimbodysTo1e12) {
  const WamPlant eigen(wam7wParams(), options(DynamicsBackend::kEigen, false, false));
  const WamPlant simbody(wam7wParams(), options(DynamicsBackend::kSimbody, false, false));
  EXPECT_NEAR(eigen.totalMass_kg(), simbody.totalMass_kg(), 1e-12);
  std::mt19937_64 rng(23);
  for (int n = 0; n < 200; ++n) {
    const Vector7d q = randomQ(rng), qd = randomV(rng, 5.0);
    std::array<Eigen::Isometry3d, 8> Xe, Xs;
    eigen.linkFrames(q, Xe);
    simbody.linkFrames(q, Xs);
    for (int i = 0; i < 8; ++i) {
      EXPECT_LT((Xe[i].matrix() - Xs[i].matrix()).cwiseAbs().maxCoeff(), 1e-12) << "frame " << i;
    }
    EXPECT_LT((eigen.racketPose(q).matrix() - simbody.racketPose(q).matrix()).cwiseAbs().maxCoeff(),
              1e-12);
    const RacketState re = eigen.racketState(q, qd), rs = simbody.racketState(q, qd);
    EXPECT_LT((re.p_W_m - rs.p_W_m).norm(), 1e-12);
    EXPECT_LT((re.n_W - rs.n_W).norm(), 1e-12);
    EXPECT_LT((re.v_W_mps - rs.v_W_mps).norm(), 1e-12);
    EXPECT_LT((re.w_W_radps - rs.w_W_radps).norm(), 1e-12);
  }
}

// The free arm (zero torque, no friction) conserves ½ q̇ᵀ M q̇ + Σ m g z_c. Classical RK4 on
// the Eigen forward dynamics at h = 0.1 ms for 1 s, from a fast state far from rest: the
// energy (kinetic energy swinging over ~9 J) drifts by ~1e-10 J (measured 8e-11 J). The drift is
// RK4's (O(h⁴)): at 0.2 ms it is ~16 times larger, which the check also states, so it is not
// the tolerance that makes it pass.
double energyDrift(const RigidBodyChain& chain, double h, double* exchanged) {
  Vector7d q = restQ(), u;
  u << 2.0, -1.5, 2.5, -2.0, 3.0, -3.0, 4.0;
  RigidBodyChain::Kinematics k;
  auto energy = [&](const Vector7d& qq, const Vector7d& uu) {
    chain.kinematics(qq, k);
    return chain.kineticEnergy(k, uu) + chain.potentialEnergy(k);
  };
  auto f = [&](const Vector7d& qq, const Vector7d& uu, Vector7d& a) {
    chain.kinematics(qq, k);
    chain.forwardDynamics(k, uu, Vector7d::Zero(), a);
  };
  const double e0 = energy(q, u);
  chain.kinematics(q, k);
  const double t0 = chain.kineticEnergy(k, u);
  double drift = 0.0, tmin = t0, tmax = t0;
  const int n = static_cast<int>(std::lround(1.0 / h));
  for (int s = 0; s < n; ++s) {
    Vector7d a1, a2, a3, a4;
    f(q, u, a1);
    const Vector7d q2 = q + 0.5 * h * u, u2 = u + 0.5 * h * a1;
    f(q2, u2, a2);
    const Vector7d q3 = q + 0.5 * h * u2, u3 = u + 0.5 * h * a2;
    f(q3, u3, a3);
    const Vector7d q4 = q + h * u3, u4 = u + h * a3;
    f(q4, u4, a4);
    q += h / 6.0 * (u + 2.0 * u2 + 2.0 * u3 + u4);
    u += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    drift = std::max(drift, std::abs(energy(q, u) - e0));
    chain.kinematics(q, k);
    const double t = chain.kineticEnergy(k, u);
    tmin = std::min(tmin, t);
    tmax = std::max(tmax, t);
  }
  *exchanged = tmax - tmin;
  return drift;
}

TEST(RigidBodyChain, FreeArmConservesEnergyUnderFineRk4) {
  const RigidBodyChain chain(wam7wParams());
  double exchanged = 0.0, exchanged2 = 0.0;
  const double fine = energyDrift(chain, 1e-4, &exchanged);
  const double coarse = energyDrift(chain, 2e-4, &exchanged2);
  std::printf("energy drift over 1 s: %.3g J at 0.1 ms, %.3g J at 0.2 ms; kinetic energy range %.3g J\n",
              fine, coarse, exchanged);
  EXPECT_GT(exchanged, 1.0);  // the motion really exchanges kinetic and potential energy
  EXPECT_LT(fine, 1e-9);
  EXPECT_GT(coarse, 4.0 * fine);  // the drift is the integrator's, shrinking with h
}

// 1 s of WamPlant::stepPeriod from both backends under one torque sequence: the torques the
// computed-torque controller produced on the Eigen plant along a fast stroke, replayed open
// loop into both. With and without friction and the cable transmission.
TEST(RigidBodyChain, OneSecondOfStepsEqualsSimbodysUnderTheSameTorques) {
  for (const bool friction : {false, true}) {
    for (const bool cable : {false, true}) {
      SCOPED_TRACE(label(friction, cable));
      WamPlant eigen(wam7wParams(), options(DynamicsBackend::kEigen, friction, cable));
      WamPlant simbody(wam7wParams(), options(DynamicsBackend::kSimbody, friction, cable));
      const ComputedTorqueController ctrl(wam7wParams(), FeedForwardAt::kMeasuredState,
                                          friction ? 0.01 : 0.0, cable);
      Vector7d q_end;
      q_end << 0.9, -0.1, -0.6, 1.6, -0.4, 0.8, 1.0;
      const QuinticTrajectory stroke(0.1, 0.4, restQ(), q_end);
      eigen.reset(restQ(), Vector7d::Zero());
      simbody.reset(restQ(), Vector7d::Zero());
      double worst_q = 0.0, worst_qd = 0.0, top_speed = 0.0;
      for (int n = 0; n < 500; ++n) {
        const double t = n * eigen.period_s();
        Vector7d q_d, qd_d, qdd_d, tau;
        stroke.evaluate(t, q_d, qd_d, qdd_d);
        ctrl.compute(eigen, eigen.q(), eigen.qd(), q_d, qd_d, qdd_d, tau);
        eigen.setTorque(tau);
        simbody.setTorque(tau);
        eigen.stepPeriod();
        simbody.stepPeriod();
        worst_q = std::max(worst_q, (eigen.q() - simbody.q()).cwiseAbs().maxCoeff());
        worst_qd = std::max(worst_qd, (eigen.qd() - simbody.qd()).cwiseAbs().maxCoeff());
        top_speed = std::max(top_speed, eigen.qd().cwiseAbs().maxCoeff());
      }
      std::printf("%s: 1 s of steps, max |q_eigen - q_simbody| %.3g rad, |qd| %.3g rad/s\n",
                  label(friction, cable).c_str(), worst_q, worst_qd);
      EXPECT_GT(top_speed, 3.0);  // a real stroke
      EXPECT_LT(worst_q, 1e-9);
      EXPECT_LT(worst_qd, 1e-7);
      EXPECT_EQ(eigen.stats().periods, 500);
      EXPECT_EQ(eigen.stats().steps, 500);
    }
  }
}

// The Eigen step, the feed-forward at the state and the guard's frames touch no heap
// (Eigen's own check; the whole tick's count is in sim_arm_test).
TEST(RigidBodyChain, EigenBackendStepsWithoutHeapAllocation) {
  WamPlant plant(wam7wParams(), options(DynamicsBackend::kEigen, true, true));
  plant.reset(restQ(), Vector7d::Constant(0.5));
  Vector7d tau;
  std::array<Eigen::Isometry3d, 8> X;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int n = 0; n < 10; ++n) {
    plant.currentLinkFrames(X);
    plant.inverseDynamicsAtState(Vector7d::Ones(), tau);
    plant.setTorque(tau);
    plant.stepPeriod();
  }
  plant.forwardDynamics(restQ(), Vector7d::Ones(), tau, tau);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(plant.q().allFinite());
}

TEST(RigidBodyChain, EigenBackendRefusesSimbodysIntegrators) {
  for (const IntegratorKind kind :
       {IntegratorKind::kSemiExplicitEuler, IntegratorKind::kRungeKuttaMerson,
        IntegratorKind::kRungeKutta3, IntegratorKind::kVerlet}) {
    PlantOptions o;
    o.backend = DynamicsBackend::kEigen;
    o.integrator = kind;
    try {
      WamPlant plant(wam7wParams(), o);
      ADD_FAILURE() << "expected std::invalid_argument for " << integratorName(kind);
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(integratorName(kind)), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("kSimbody"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace ttsim::arm
