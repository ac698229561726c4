// The Barrett WAM + racket as a 7-link rigid-body chain in Eigen (no Simbody): the same model
// as WamPlant's Simbody system (wam_plant.h), computed with fixed-size Eigen types and no heap.
//
// Model (identical to the Simbody one): link i's frame is libbarrett's DH frame i,
//   X_{i-1,i}(q) = [X_W0 ·] Rz(θ_offset,i) · Rz(q_i) · Tz(d_i) Tx(a_i) Rx(α_i),
// the base frame X_W0 hangs from the ceiling (the base quaternion, then base_to_shoulder_m
// along the rotated z); joint i turns about the z axis of frame i-1 (of X_W0 for i = 1), which
// passes through that frame's origin. Each link has its mass, COM and central inertia from
// wam7w.pbtxt (inertia matrix [[ixx ixy ixz] [ixy iyy iyz] [ixz iyz izz]] in the link frame);
// the racket, a uniform disc (axis = its normal), is merged into link 7. Gravity is −g z_W.
//
// Everything is written in world coordinates with plain 3-vectors:
//   * kinematics(q): the position-dependent part (frames, joint axes, COMs, inertias in W),
//     shared by everything else at one configuration;
//   * inverseDynamics: recursive Newton–Euler, τ = M(q) q̈ + C(q, q̇) q̇ + g(q);
//   * massMatrix: the composite-rigid-body algorithm, M(i, j) = z_i · (angular momentum about
//     joint i's axis point of the subtree j..7 turning at unit rate about joint j), i ≤ j;
//   * forwardDynamics: q̈ = M⁻¹ (τ − C q̇ − g) by Cholesky (LLᵀ) of M.
// The energy (kinetic ½ q̇ᵀ M q̇ and gravitational Σ m_i g z_ci) is here for the tests'
// conservation checks.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>

#include "arm.pb.h"
#include "models/arm/arm_interface.h"

namespace ttsim::arm {

using Matrix7d = Eigen::Matrix<double, 7, 7>;

class RigidBodyChain {
 public:
  static constexpr int kLinks = 7;

  /// The position-dependent quantities of one configuration, all in W.
  struct Kinematics {
    std::array<Eigen::Matrix3d, kLinks> R;  ///< link frame orientations
    std::array<Eigen::Vector3d, kLinks> p;  ///< link frame origins
    std::array<Eigen::Vector3d, kLinks> z;  ///< joint axes (unit)
    std::array<Eigen::Vector3d, kLinks> o;  ///< a point on each joint axis (the parent frame's origin)
    std::array<Eigen::Vector3d, kLinks> c;  ///< link centres of mass
    std::array<Eigen::Matrix3d, kLinks> I;  ///< central inertias
  };

  /// From validated parameters (arm_params.h).
  explicit RigidBodyChain(const proto::ArmParams& params);

  /// Frames, axes, COMs and inertias in W at q. Allocation-free.
  void kinematics(const Vector7d& q, Kinematics& k) const;

  /// τ = M q̈ + C q̇ [+ g if `gravity`] at the configuration of `k`. Allocation-free.
  void inverseDynamics(const Kinematics& k, const Vector7d& qd, const Vector7d& qdd, bool gravity,
                       Vector7d& tau_Nm) const;
  /// The joint-space mass matrix M(q) (symmetric positive definite). Allocation-free.
  void massMatrix(const Kinematics& k, Matrix7d& M) const;
  /// q̈ = M⁻¹ (τ − C q̇ − g). Allocation-free.
  void forwardDynamics(const Kinematics& k, const Vector7d& qd, const Vector7d& tau_Nm,
                       Vector7d& qdd) const;

  /// X_W[0] = DH frame 0 (fixed), X_W[i] = link i's frame.
  void linkFrames(const Kinematics& k, std::array<Eigen::Isometry3d, 8>& X_W) const;
  /// Racket frame in W (origin at the racket centre, z = the face normal).
  Eigen::Isometry3d racketPose(const Kinematics& k) const;
  /// Racket centre, normal, velocity and angular velocity at joint rates qd.
  RacketState racketState(const Kinematics& k, const Vector7d& qd) const;

  /// ½ q̇ᵀ M q̇ [J].
  double kineticEnergy(const Kinematics& k, const Vector7d& qd) const;
  /// Σ m_i g z_ci [J] (zero at z_W = 0).
  double potentialEnergy(const Kinematics& k) const;

  double totalMass_kg() const { return total_mass_; }
  /// Link i's mass [kg], COM [m] and central inertia [kg m²] in its own frame (link 7 with
  /// the racket).
  double mass_kg(int i) const { return m_[i]; }
  const Eigen::Vector3d& com_m(int i) const { return com_[i]; }
  const Eigen::Matrix3d& centralInertia_kgm2(int i) const { return Ic_[i]; }

 private:
  Eigen::Isometry3d X_W0_;                       // ground → DH frame 0
  std::array<Eigen::Matrix3d, kLinks> R_off_;    // Rz(θ_offset)
  std::array<Eigen::Matrix3d, kLinks> R_alpha_;  // Rx(α)
  std::array<Eigen::Vector3d, kLinks> p_dh_;     // (a, 0, d)
  std::array<double, kLinks> m_{};
  std::array<Eigen::Vector3d, kLinks> com_;
  std::array<Eigen::Matrix3d, kLinks> Ic_;
  Eigen::Isometry3d X_7R_;                       // racket in the flange (link 7) frame
  Eigen::Vector3d gravity_W_;                    // (0, 0, −g)
  double total_mass_ = 0.0;
};

}  // namespace ttsim::arm
