#include "models/arm/trajectory.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ttsim::arm {

QuinticTrajectory::QuinticTrajectory(double t0, double T, const Vector7d& q0, const Vector7d& qd0,
                                     const Vector7d& qdd0, const Vector7d& q1,
                                     const Vector7d& qd1, const Vector7d& qdd1)
    : t0_(t0), T_(T), q1_(q1), q0_(q0), qd0_(qd0), qdd0_(qdd0) {
  if (!(T > 0.0) || !std::isfinite(T) || !std::isfinite(t0)) {
    throw std::invalid_argument("QuinticTrajectory: expected a finite duration_s > 0, got " +
                                std::to_string(T));
  }
  if (!q0.allFinite() || !qd0.allFinite() || !qdd0.allFinite() || !q1.allFinite() ||
      !qd1.allFinite() || !qdd1.allFinite()) {
    throw std::invalid_argument("QuinticTrajectory: boundary states must be finite");
  }
  // Standard quintic boundary-value solution.
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  const Vector7d h = q1 - q0;
  c_.col(0) = q0;
  c_.col(1) = qd0;
  c_.col(2) = 0.5 * qdd0;
  c_.col(3) = (20.0 * h - (8.0 * qd1 + 12.0 * qd0) * T - (3.0 * qdd0 - qdd1) * T2) / (2.0 * T3);
  c_.col(4) = (-30.0 * h + (14.0 * qd1 + 16.0 * qd0) * T + (3.0 * qdd0 - 2.0 * qdd1) * T2) /
              (2.0 * T4);
  c_.col(5) = (12.0 * h - 6.0 * (qd1 + qd0) * T + (qdd1 - qdd0) * T2) / (2.0 * T5);
}

QuinticTrajectory::QuinticTrajectory(double t0, double T, const Vector7d& q0, const Vector7d& q1)
    : QuinticTrajectory(t0, T, q0, Vector7d::Zero(), Vector7d::Zero(), q1, Vector7d::Zero(),
                        Vector7d::Zero()) {}

void QuinticTrajectory::evaluate(double t, Vector7d& q, Vector7d& qd, Vector7d& qdd) const {
  if (t <= t0_) {
    q = q0_;
    qd = qd0_;
    qdd = qdd0_;
    return;
  }
  if (t >= t0_ + T_) {
    q = q1_;
    qd.setZero();
    qdd.setZero();
    return;
  }
  const double s = t - t0_;
  // Horner for q, q̇, q̈.
  q = c_.col(5);
  qd = 5.0 * c_.col(5);
  qdd = 20.0 * c_.col(5);
  for (int k = 4; k >= 0; --k) q = q * s + c_.col(k);
  for (int k = 4; k >= 1; --k) qd = qd * s + static_cast<double>(k) * c_.col(k);
  for (int k = 4; k >= 2; --k) qdd = qdd * s + static_cast<double>(k * (k - 1)) * c_.col(k);
}

double StopAndReturnTrajectory::brakeTime(const Vector7d& qd0, const Vector7d& decel) {
  if (!qd0.allFinite() || !decel.allFinite() || !(decel.minCoeff() > 0.0)) {
    throw std::invalid_argument("StopAndReturnTrajectory: velocities and limits must be finite, "
                                "limits > 0");
  }
  // The slowest joint sets the time; at least one 2 ms control period.
  return std::max(0.002, (qd0.cwiseAbs().array() / decel.array()).maxCoeff());
}

StopAndReturnTrajectory::StopAndReturnTrajectory(double t0, const Vector7d& q0,
                                                 const Vector7d& qd0, const Vector7d& decel,
                                                 const Vector7d& q_rest, double return_s)
    : t0_(t0),
      tb_(brakeTime(qd0, decel)),
      q0_(q0),
      qd0_(qd0),
      q_stop_(q0 + 0.5 * tb_ * qd0),
      back_(t0 + tb_, return_s, q0 + 0.5 * tb_ * qd0, q_rest) {}

void StopAndReturnTrajectory::evaluate(double t, Vector7d& q, Vector7d& qd, Vector7d& qdd) const {
  if (t >= t0_ + tb_) {
    back_.evaluate(t, q, qd, qdd);
    return;
  }
  // Constant deceleration: q̇(τ) = q̇0 (1 − τ/tb).
  const double s = std::max(0.0, t - t0_);
  q = q0_ + qd0_ * (s - 0.5 * s * s / tb_);
  qd = qd0_ * (1.0 - s / tb_);
  qdd = -qd0_ / tb_;
}

}  // namespace ttsim::arm
