// The WAM's cable transmission: motors drive the joints through cable reductions, with
// Barrett's cable differentials coupling J2/J3 (motors M2, M3 in the shoulder) and J5/J6
// (M5, M6 in the wrist). Sources and numbers: models/arm/wam7w.pbtxt.
//
// Positions (libbarrett's matrices, computed as its LowLevelWam does):
//   θ_m = J2MP θ_j,   θ_j = M2JP θ_m,   M2JP = J2MP⁻¹.
// Torques follow from power balance, τ_mᵀ θ̇_m = τ_jᵀ θ̇_j for every θ̇_j:
//   τ_j = J2MPᵀ τ_m = (∂θ_m/∂θ_j)ᵀ τ_m,   τ_m = J2MT τ_j,   J2MT = M2JPᵀ.
// Motor-side saturation: every motor puck clips its own torque command to ±τmax_m (libbarrett
// MotorPuck::nm2i), so a joint torque is realised as τ_j = J2MPᵀ clamp(J2MT τ_j). Inside a
// differential the clip of one motor changes both joints' torques: the joint limits couple
// (e.g. J2 can deliver less while J3 also pulls).
// Reflected rotor inertia: the rotors' kinetic energy ½ θ̇_mᵀ J_m θ̇_m = ½ θ̇_jᵀ M_r θ̇_j with
//   M_r = J2MPᵀ diag(J_m) J2MP,
// a constant joint-space inertia added to the links' M(q) (diagonal for this WAM, since the two
// motors of each differential have equal rotors). The cables are rigid: no public stiffness.
//
// Eigen only (no Simbody): the controller, the plant and the hardware bridge share it.
#pragma once

#include <Eigen/Core>

#include "arm.pb.h"

namespace ttsim::arm {

class CableTransmission {
 public:
  using Vector7 = Eigen::Matrix<double, 7, 1>;
  using Matrix7 = Eigen::Matrix<double, 7, 7>;

  /// From validated parameters (arm_params.h: j2mp invertible, 7 motor limits and inertias).
  explicit CableTransmission(const proto::ArmParams& params);

  const Matrix7& j2mp() const { return j2mp_; }
  const Matrix7& m2jp() const { return m2jp_; }
  const Matrix7& j2mt() const { return j2mt_; }
  /// Motor torque limits [N·m] and the reflected rotor inertia M_r [kg·m²].
  const Vector7& motorTorqueMax_Nm() const { return motor_max_; }
  const Vector7& rotorInertia_kgm2() const { return rotor_; }
  const Matrix7& reflectedInertia() const { return reflected_; }

  Vector7 motorPosition(const Vector7& q_rad) const { return j2mp_ * q_rad; }
  Vector7 jointPosition(const Vector7& motor_rad) const { return m2jp_ * motor_rad; }
  Vector7 motorTorque(const Vector7& joint_Nm) const { return j2mt_ * joint_Nm; }
  Vector7 jointTorque(const Vector7& motor_Nm) const { return j2mp_.transpose() * motor_Nm; }

  /// Realise the joint torque `tau_Nm` through the motors: if any motor torque J2MT τ exceeds
  /// its limit, every motor is clipped to its own limit and τ becomes J2MPᵀ of the clipped
  /// motor torques; otherwise τ is left untouched (bit for bit). Returns true if clipped.
  /// Allocation-free.
  bool saturate(Vector7& tau_Nm) const;

 private:
  Matrix7 j2mp_, m2jp_, j2mt_, reflected_;
  Vector7 motor_max_, rotor_;
};

}  // namespace ttsim::arm
