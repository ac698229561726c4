// The Barrett WAM + racket: the truth the world runs on, with two dynamics backends of one
// model (PlantOptions::backend): the Simbody multibody system described here, and the Eigen
// rigid-body chain of rigid_body.h (Newton–Euler, composite-rigid-body mass matrix, Cholesky;
// the same frames, masses, racket, base, gravity, step, friction and transmission, agreeing
// with Simbody to round-off: tests/models/arm/rigid_body_test.cc). The Eigen backend steps
// only kSemiExplicitEulerDirect and is several times cheaper (bench/arm).
//
// Seven Pin mobilizers in a chain whose body frames are libbarrett's DH link frames, so the
// COMs and central inertias of wam7w.pbtxt apply as given (Simbody wants the inertia about
// the body origin: it is shifted here, engine.md §2.2). The racket (a uniform disc) is
// merged into link 7's mass properties. The base hangs from the ceiling: ground → frame 0
// is the base rotation (quaternion) then base_to_shoulder_m along the rotated z.
//
// Torques are held between control ticks (zero-order hold, as the WAM's CAN bus applies
// them) through Force::DiscreteForces, and the state is advanced one control period at a
// time by the stepper chosen in PlantOptions (measured in bench/arm: the default, semi-
// explicit Euler at the 2 ms control step written directly on the State, costs one forward
// dynamics per period and tracks strokes as well as RK-Merson, RK3 or SemiExplicitEuler2).
// The joints have no mechanical stops in the model: the limits are kept by the controller's
// safety checks (sim_arm.h), as on the real arm's software limits.
// Optional joint friction: τ_f = −b q̇ − c tanh(q̇ / ε) (Force::Custom, inside the step).
// Optional cable transmission (transmission.h): the motors' reflected rotor inertia M_r joins
// the links' mass matrix, (M(q) + M_r) q̈ = τ − C q̇ − g; the motor-side torque saturation is
// the controller's (controller.h). Only with kSemiExplicitEulerDirect (see PlantOptions).
//
// Only models/arm/*.cc include Simbody.h; this header does not.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "arm.pb.h"
#include "models/arm/arm_interface.h"

namespace ttsim::arm {

/// Simbody integrators to advance one 2 ms control period.
enum class IntegratorKind : std::uint8_t {
  kSemiExplicitEuler = 0,   ///< fixed step (PlantOptions::fixed_step_s), no error control
  kSemiExplicitEuler2 = 1,  ///< error-controlled, accuracy
  kRungeKutta3 = 2,
  kRungeKuttaMerson = 3,
  kRungeKuttaFeldberg = 4,
  kVerlet = 5,
  /// The semi-explicit Euler step (u₁ = u₀ + h q̈(q₀, u₀); q₁ = q₀ + h u₁, as Simbody's
  /// SemiExplicitEulerIntegrator) written directly on the State: one realize(Acceleration)
  /// per step, no Integrator object, no reinitialize at torque changes.
  kSemiExplicitEulerDirect = 6,
};
const char* integratorName(IntegratorKind kind);

/// Who computes the dynamics. Both implement the same model (the same chain, masses, COMs,
/// inertias, racket and base; cross-checked in tests/models/arm/rigid_body_test.cc).
enum class DynamicsBackend : std::uint8_t {
  /// Simbody (this file's multibody system), with every IntegratorKind.
  kSimbody = 0,
  /// RigidBodyChain (rigid_body.h): Newton–Euler, composite-rigid-body mass matrix and a 7×7
  /// Cholesky at fixed size, no Simbody and no heap in the step. Only with
  /// kSemiExplicitEulerDirect (the same step, friction and transmission as Simbody's).
  kEigen = 1,
};
const char* backendName(DynamicsBackend backend);

struct PlantOptions {
  DynamicsBackend backend = DynamicsBackend::kEigen;
  IntegratorKind integrator = IntegratorKind::kSemiExplicitEulerDirect;
  double accuracy = 1e-3;        ///< for the error-controlled integrators
  double fixed_step_s = 0.002;   ///< SemiExplicitEuler(Direct)'s step; must divide the period
  /// Joint friction from the parameters. Not with kSemiExplicitEuler: explicit friction at
  /// 2 ms is unstable (the wrist's h·b/M > 2); kSemiExplicitEulerDirect makes its viscous
  /// part implicit, the error-controlled integrators resolve it.
  bool friction = false;
  double friction_smoothing_radps = 0.01;  ///< ε of the Coulomb tanh
  /// The cable transmission's reflected rotor inertia M_r = J2MPᵀ diag(J_m) J2MP in the
  /// dynamics (forward, inverse and the integrated step). Needs kSemiExplicitEulerDirect: it
  /// solves (I + M⁻¹ M_r) q̈ = M⁻¹ (τ − C q̇ − g) inside its step, which Simbody's Integrator
  /// classes cannot (their forces cannot depend on q̈). Off: the model is bit-identical to the
  /// one without the option.
  bool cable_transmission = false;
};

/// Integration statistics (for benchmarks and the cycle report).
struct PlantStats {
  std::int64_t periods = 0;        ///< control periods integrated
  std::int64_t skipped = 0;        ///< periods skipped at rest
  std::int64_t steps = 0;          ///< integrator steps
  std::int64_t realizations = 0;   ///< forward-dynamics evaluations
};

class WamPlant {
 public:
  /// @throws std::invalid_argument on a bad option (fixed step not dividing the period,
  ///         friction with kSemiExplicitEuler, kEigen with an integrator other than
  ///         kSemiExplicitEulerDirect).
  /// `params` must be validated (arm_params.h).
  WamPlant(const proto::ArmParams& params, const PlantOptions& options = {});
  ~WamPlant();
  WamPlant(const WamPlant&) = delete;
  WamPlant& operator=(const WamPlant&) = delete;

  const PlantOptions& options() const;
  double period_s() const;   ///< control period, 1 / control_rate_hz

  // --- The integrated state ---
  /// Set the state (time restarts at 0 on the plant's own clock) and reset the torque to 0.
  /// @throws std::invalid_argument if q or qd is not finite.
  void reset(const Eigen::Ref<const Vector7d>& q_rad, const Eigen::Ref<const Vector7d>& qd_radps);
  /// Torque held from now on [N·m] (zero-order hold).
  void setTorque(const Eigen::Ref<const Vector7d>& torque_Nm);
  /// Integrate one control period under the held torque. Our code allocates nothing here
  /// (the Eigen backend nothing at all); Simbody 3.7 does internally (measured: 2 per period with kSemiExplicitEulerDirect,
  /// ~55 with its Integrator classes, which also reinitialize at every torque change).
  void stepPeriod();
  /// Let one control period pass without integrating (the caller has proven the arm is at
  /// rest: q̇ = 0 and the held torque balances gravity). The state is unchanged.
  void skipPeriod();
  const Vector7d& q() const;
  const Vector7d& qd() const;
  const Vector7d& torque() const;
  const PlantStats& stats() const;

  /// τ = M(q) q̈ + C(q, q̇) q̇ + g(q) [+ M_r q̈ with the cable transmission] at the integrated
  /// state's (q, q̇). Cheaper than
  /// inverseDynamics(): it shares the integrated state's kinematics with the next step.
  void inverseDynamicsAtState(const Eigen::Ref<const Vector7d>& qdd, Vector7d& torque_Nm) const;
  /// Link frames at the integrated state (as linkFrames(q())), sharing its realization.
  void currentLinkFrames(std::array<Eigen::Isometry3d, 8>& X_W) const;

  // --- Model queries on a scratch state (do not touch the integrated state) ---
  /// τ = M(q) q̈ + C(q, q̇) q̇ + g(q) [+ M_r q̈]: the torque that produces q̈ (no friction).
  void inverseDynamics(const Eigen::Ref<const Vector7d>& q, const Eigen::Ref<const Vector7d>& qd,
                       const Eigen::Ref<const Vector7d>& qdd, Vector7d& torque_Nm) const;
  /// q̈ = (M [+ M_r])⁻¹ (τ + τ_friction − C q̇ − g).
  void forwardDynamics(const Eigen::Ref<const Vector7d>& q, const Eigen::Ref<const Vector7d>& qd,
                       const Eigen::Ref<const Vector7d>& torque_Nm, Vector7d& qdd) const;
  /// Racket frame in W (origin at the racket centre, z = normal), from Simbody.
  Eigen::Isometry3d racketPose(const Eigen::Ref<const Vector7d>& q) const;
  /// Racket centre, normal and velocity from Simbody.
  RacketState racketState(const Eigen::Ref<const Vector7d>& q,
                          const Eigen::Ref<const Vector7d>& qd) const;
  /// Body frames in W: X_W[0] = DH frame 0 (shoulder, fixed), X_W[i] = link i's frame.
  void linkFrames(const Eigen::Ref<const Vector7d>& q, std::array<Eigen::Isometry3d, 8>& X_W) const;
  /// Total moving mass including the racket [kg].
  double totalMass_kg() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ttsim::arm
