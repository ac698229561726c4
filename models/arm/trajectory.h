// Joint trajectories the arm tracks: quintic point-to-point strokes, and the safety
// stop-and-return (brake to zero velocity, then a quintic back to rest). Eigen only.
#pragma once

#include "models/arm/arm_interface.h"

namespace ttsim::arm {

/// Per-joint quintic from (q0, qd0, qdd0) at t0 to (q1, qd1, qdd1) at t0 + duration.
/// Before t0 it returns the start state as given; after the end, q1 with zero velocity and
/// acceleration (the stroke is over, the arm holds).
class QuinticTrajectory : public JointTrajectory {
 public:
  /// @throws std::invalid_argument if duration_s <= 0 or any input is not finite.
  QuinticTrajectory(double t0_s, double duration_s, const Vector7d& q0, const Vector7d& qd0,
                    const Vector7d& qdd0, const Vector7d& q1, const Vector7d& qd1,
                    const Vector7d& qdd1);
  /// Rest to rest (zero boundary velocities and accelerations).
  QuinticTrajectory(double t0_s, double duration_s, const Vector7d& q0, const Vector7d& q1);

  void evaluate(double t_s, Vector7d& q, Vector7d& qd, Vector7d& qdd) const override;
  double startTime_s() const override { return t0_; }
  double endTime_s() const override { return t0_ + T_; }

 private:
  double t0_, T_;
  Eigen::Matrix<double, 7, 6> c_;  // q(τ) = Σ c_k τ^k, τ = t − t0
  Vector7d q1_;
  Vector7d q0_, qd0_, qdd0_;
};

/// Brake from (q0, qd0) to zero velocity with a constant deceleration no joint exceeds
/// (|qdd| ≤ decel_max), then a rest-to-rest quintic to `q_rest` over `return_s`.
class StopAndReturnTrajectory : public JointTrajectory {
 public:
  /// @throws std::invalid_argument on non-finite inputs or non-positive durations/limits.
  StopAndReturnTrajectory(double t0_s, const Vector7d& q0, const Vector7d& qd0,
                          const Vector7d& decel_max_radps2, const Vector7d& q_rest,
                          double return_s);
  void evaluate(double t_s, Vector7d& q, Vector7d& qd, Vector7d& qdd) const override;
  double startTime_s() const override { return t0_; }
  double endTime_s() const override { return back_.endTime_s(); }
  double brakeDuration_s() const { return tb_; }

 private:
  static double brakeTime(const Vector7d& qd0, const Vector7d& decel);
  double t0_, tb_;
  Vector7d q0_, qd0_, q_stop_;
  QuinticTrajectory back_;
};

}  // namespace ttsim::arm
