// The cable transmission: libbarrett's motor/joint matrices against their analytic inverses
// and against power balance, the reflected rotor inertia against the rotors' kinetic energy,
// the motor-side saturation's coupling of the differential joints, and the plant's dynamics
// with the reflected inertia (inverse vs forward, and the direct step vs semi-explicit Euler
// written out with forwardDynamics).
#include "models/arm/transmission.h"

#include <gtest/gtest.h>

#include <random>

#include "models/arm/arm_params.h"
#include "models/arm/controller.h"
#include "models/arm/wam_plant.h"

namespace ttsim::arm {
namespace {

using V = CableTransmission::Vector7;
using M = CableTransmission::Matrix7;

V randomV(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  V v;
  for (int i = 0; i < kDof; ++i) v[i] = u(rng);
  return v;
}

TEST(CableTransmission, MatricesAreLibbarrettsAndInvertEachOther) {
  const CableTransmission tr(wam7wParams());
  EXPECT_LT((tr.m2jp() * tr.j2mp() - M::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((tr.j2mp() * tr.m2jp() - M::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_TRUE(tr.j2mt() == tr.m2jp().transpose());
  // The differentials' inverses in closed form (WAM User's Manual Eq. 6-7 structure):
  // shoulder [a −b; −a −b]⁻¹ = [1/2a −1/2a; −1/2b −1/2b], wrist [c −c; c c]⁻¹ = [1/2c 1/2c; −1/2c 1/2c].
  const double a = 28.25, b = 16.8155, c = 9.7;
  EXPECT_NEAR(tr.m2jp()(1, 1), 1.0 / (2 * a), 1e-16);
  EXPECT_NEAR(tr.m2jp()(1, 2), -1.0 / (2 * a), 1e-16);
  EXPECT_NEAR(tr.m2jp()(2, 1), -1.0 / (2 * b), 1e-16);
  EXPECT_NEAR(tr.m2jp()(2, 2), -1.0 / (2 * b), 1e-16);
  EXPECT_NEAR(tr.m2jp()(4, 4), 1.0 / (2 * c), 1e-16);
  EXPECT_NEAR(tr.m2jp()(4, 5), 1.0 / (2 * c), 1e-16);
  EXPECT_NEAR(tr.m2jp()(5, 4), -1.0 / (2 * c), 1e-16);
  EXPECT_NEAR(tr.m2jp()(5, 5), 1.0 / (2 * c), 1e-16);
  EXPECT_NEAR(tr.m2jp()(0, 0), -1.0 / 42.0, 1e-16);
  EXPECT_NEAR(tr.m2jp()(3, 3), -1.0 / 18.0, 1e-16);
  EXPECT_NEAR(tr.m2jp()(6, 6), -1.0 / 14.93, 1e-16);
  // Round trips.
  std::mt19937_64 rng(3);
  for (int k = 0; k < 100; ++k) {
    const V q = randomV(rng, 3.0), t = randomV(rng, 50.0);
    EXPECT_LT((tr.jointPosition(tr.motorPosition(q)) - q).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((tr.jointTorque(tr.motorTorque(t)) - t).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// τ_j = (∂θ_m/∂θ_j)ᵀ τ_m: the Jacobian by central differences of the position map, and the
// power balance τ_mᵀ θ̇_m = τ_jᵀ θ̇_j for random motions and motor torques.
TEST(CableTransmission, TorqueMapIsThePositionMapsTransposedJacobian) {
  const CableTransmission tr(wam7wParams());
  std::mt19937_64 rng(5);
  const V q0 = randomV(rng, 2.0);
  M J;
  const double h = 1e-6;
  for (int c = 0; c < kDof; ++c) {
    V dq = V::Zero();
    dq[c] = h;
    J.col(c) = (tr.motorPosition(q0 + dq) - tr.motorPosition(q0 - dq)) / (2 * h);
  }
  EXPECT_LT((J - tr.j2mp()).cwiseAbs().maxCoeff(), 1e-8);
  for (int k = 0; k < 100; ++k) {
    const V tau_m = randomV(rng, 1.5), qd = randomV(rng, 5.0);
    const V tau_j = tr.jointTorque(tau_m);
    EXPECT_LT((tau_j - J.transpose() * tau_m).cwiseAbs().maxCoeff(), 1e-6);
    const double p_motor = tau_m.dot(tr.motorPosition(qd)), p_joint = tau_j.dot(qd);
    EXPECT_NEAR(p_joint, p_motor, 1e-12 * (1.0 + std::abs(p_motor)));
  }
}

// ½ θ̇_jᵀ M_r θ̇_j = ½ Σ_m J_m θ̇_m²: the rotors' kinetic energy seen from the joints.
TEST(CableTransmission, ReflectedInertiaCarriesTheRotorsKineticEnergy) {
  const CableTransmission tr(wam7wParams());
  const M& Mr = tr.reflectedInertia();
  EXPECT_TRUE(Mr == Mr.transpose());
  std::mt19937_64 rng(7);
  for (int k = 0; k < 100; ++k) {
    const V qd = randomV(rng, 5.0);
    const V w = tr.motorPosition(qd);
    const double e_motor = 0.5 * (tr.rotorInertia_kgm2().array() * w.array().square()).sum();
    EXPECT_NEAR(0.5 * qd.dot(Mr * qd), e_motor, 1e-14 * (1.0 + e_motor));
  }
  // Single-motor joints: J_m N²; the differentials: 2 J_m N² on each joint and, with equal
  // rotors on both motors, no coupling term.
  const double Jb = 9.293e-5, Jw = 1.472e-5;
  EXPECT_NEAR(Mr(0, 0), Jb * 42.0 * 42.0, 1e-15);
  EXPECT_NEAR(Mr(1, 1), 2 * Jb * 28.25 * 28.25, 1e-15);
  EXPECT_NEAR(Mr(2, 2), 2 * Jb * 16.8155 * 16.8155, 1e-15);
  EXPECT_NEAR(Mr(3, 3), Jb * 18.0 * 18.0, 1e-15);
  EXPECT_NEAR(Mr(4, 4), 2 * Jw * 9.7 * 9.7, 1e-16);
  EXPECT_NEAR(Mr(6, 6), 1.349e-6 * 14.93 * 14.93, 1e-17);
  EXPECT_EQ((Mr - M(Mr.diagonal().asDiagonal())).cwiseAbs().maxCoeff(), 0.0);
}

TEST(CableTransmission, MotorSaturationCouplesTheDifferentialJoints) {
  const CableTransmission tr(wam7wParams());
  const double m_max = 1.490;  // M2, M3 continuous rating [N·m]
  // 80 N·m on J2 alone: ±80/56.5 = 1.416 N·m on M2 and M3, inside the rating: untouched.
  V tau = V::Zero();
  tau[1] = 80.0;
  V before = tau;
  EXPECT_FALSE(tr.saturate(tau));
  EXPECT_TRUE(tau == before);
  // Add 10 N·m on J3 (far inside its 35 N·m joint limit): M3 now needs −1.416 − 0.297 N·m and
  // clips; M2 keeps its torque. Both J2 and J3 lose torque.
  tau[2] = 10.0;
  const V m_wanted = tr.motorTorque(tau);
  ASSERT_GT(std::abs(m_wanted[2]), m_max);
  ASSERT_LT(std::abs(m_wanted[1]), m_max);
  EXPECT_TRUE(tr.saturate(tau));
  const V m_real = tr.motorTorque(tau);
  EXPECT_NEAR(m_real[2], -m_max, 1e-14);
  EXPECT_NEAR(m_real[1], m_wanted[1], 1e-14);
  EXPECT_LT(tau[1], 80.0 - 5.0);   // analytic: 28.25 (M2 − M3) = 73.7 N·m
  EXPECT_NEAR(tau[1], 28.25 * (m_wanted[1] + m_max), 1e-12);
  EXPECT_NEAR(tau[2], -16.8155 * (m_wanted[1] - m_max), 1e-12);
  EXPECT_LT(tau[2], 10.0);
  for (int i : {0, 3, 4, 5, 6}) EXPECT_EQ(tau[i], 0.0);  // other joints unaffected
  // The same J3 torque alone is realised: the limit of J2 depends on what J3 asks for.
  V only3 = V::Zero();
  only3[2] = 10.0;
  EXPECT_FALSE(tr.saturate(only3));
  // The wrist: J7's motor rating (0.091 N·m × 14.93 = 1.359 N·m) is tighter than its joint
  // limit (2 N·m): the controller with the transmission realises less than without.
  V wrist = V::Zero();
  wrist[6] = 1.8;
  const ComputedTorqueController plain(wam7wParams()), cable(wam7wParams(), FeedForwardAt::kMeasuredState,
                                                              0.0, true);
  Vector7d a = wrist, b = wrist;
  EXPECT_FALSE(plain.saturate(a));
  EXPECT_TRUE(cable.saturate(b));
  EXPECT_EQ(a[6], 1.8);
  EXPECT_NEAR(b[6], 0.091 * 14.93, 1e-14);
  ASSERT_NE(cable.transmission(), nullptr);
  EXPECT_EQ(plain.transmission(), nullptr);
}

Vector7d restQ() {
  Vector7d q;
  for (int i = 0; i < kDof; ++i) q[i] = wam7wParams().rest_q_rad(i);
  return q;
}

TEST(WamPlantCableTransmission, InverseDynamicsAddsTheReflectedInertiaAndInvertsForward) {
  PlantOptions on;
  on.cable_transmission = true;
  const WamPlant with(wam7wParams(), on), without(wam7wParams());
  const CableTransmission tr(wam7wParams());
  std::mt19937_64 rng(9);
  for (int k = 0; k < 20; ++k) {
    const Vector7d q = restQ() + 0.3 * randomV(rng, 1.0), qd = randomV(rng, 3.0),
                   qdd = randomV(rng, 50.0);
    Vector7d t_with, t_without, back;
    with.inverseDynamics(q, qd, qdd, t_with);
    without.inverseDynamics(q, qd, qdd, t_without);
    EXPECT_LT((t_with - t_without - tr.reflectedInertia() * qdd).cwiseAbs().maxCoeff(), 1e-12);
    with.forwardDynamics(q, qd, t_with, back);
    EXPECT_LT((back - qdd).cwiseAbs().maxCoeff(), 1e-9 * 50.0);
  }
}

// The direct stepper's implicit solve against semi-explicit Euler written out with
// forwardDynamics: u₁ = u₀ + h q̈(q₀, u₀), q₁ = q₀ + h u₁.
TEST(WamPlantCableTransmission, DirectStepIsSemiExplicitEulerOnTheAugmentedInertia) {
  PlantOptions on;
  on.cable_transmission = true;
  WamPlant plant(wam7wParams(), on);
  std::mt19937_64 rng(13);
  Vector7d q = restQ(), u = randomV(rng, 2.0);
  plant.reset(q, u);
  const Vector7d tau = randomV(rng, 5.0);
  plant.setTorque(tau);
  const double h = plant.period_s();
  for (int k = 0; k < 50; ++k) {
    Vector7d qdd;
    plant.forwardDynamics(q, u, tau, qdd);
    u = u + h * qdd;
    q = q + h * u;
    plant.stepPeriod();
    EXPECT_LT((plant.q() - q).cwiseAbs().maxCoeff(), 1e-11) << k;
    EXPECT_LT((plant.qd() - u).cwiseAbs().maxCoeff(), 1e-9) << k;
  }
}

TEST(WamPlantCableTransmission, NeedsTheDirectStepper) {
  PlantOptions o;
  o.backend = DynamicsBackend::kSimbody;
  o.cable_transmission = true;
  o.integrator = IntegratorKind::kRungeKuttaMerson;
  try {
    WamPlant plant(wam7wParams(), o);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("SemiExplicitEulerDirect"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ttsim::arm
