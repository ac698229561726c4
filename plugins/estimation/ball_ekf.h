// Robot-side ball estimation: an extended Kalman filter on position and velocity fed by
// triangulated camera frames, and a predictor that rolls the estimate through the table
// bounce to the virtual hitting plane. Uses only CameraFrame messages and its own model
// (BallEstimatorConfig); never the true ball.
//
// Theory:
//   process model  ṗ = v,  v̇ = g − k‖v‖v  (optimpoly extkalman; spin neglected as in the
//                  paper), table bounce v⁺ = diag(c_t, c_t, −e) v⁻ when the ball reaches the
//                  table top over the table; integrated with RK4.
//   EKF            x = [p, v], F = ∂f/∂x by central differences of the propagation (h=1e-4,
//                  as optimpoly), Q = q [[Δt³/3 I, Δt²/2 I], [Δt²/2 I, Δt I]] (white
//                  acceleration, Bar-Shalom et al. 2001 §6.2), z = H x + n, H = [I 0],
//                  R = σ² I, Joseph-form update.
//   gating         reject a frame if νᵀ S⁻¹ ν > χ²₃(99.9 %) (ν innovation, S its covariance).
//   predictor      unscented transform (Julier & Uhlmann 1997) of [p, v, t] at the plane
//                  crossing, 2n+1 sigma points through the same propagation.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "ball.pb.h"
#include "estimation.pb.h"

namespace ttsim::estimation {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix7d = Eigen::Matrix<double, 7, 7>;

/// The estimator's own ball model (not the truth's).
class BallDynamics {
 public:
  explicit BallDynamics(const proto::BallEstimatorConfig& config);
  /// Propagate x = [p, v] (W, m and m/s) from t to t + dt (dt >= 0) with the bounce.
  Vector6d propagate(const Vector6d& x, double dt_s) const;
  /// Propagate until p_y reaches `y_plane` moving towards +y; returns false if not reached
  /// within max_time_s or the ball falls below the table top beyond the table. On success
  /// x is the state at the crossing and t_s the elapsed time. Without drag (drag_k_per_m 0)
  /// in closed form: parabolas between the exact table contacts, the crossing where the
  /// linear y meets the plane (RK4 integrates the parabola exactly, so the steps would only
  /// approximate the contact and crossing times the closed form solves).
  bool propagateToPlane(Vector6d& x, double y_plane_m, double max_time_s, double& t_s) const;
  const proto::BallEstimatorConfig& config() const { return c_; }

 private:
  Vector6d step(const Vector6d& x, double h) const;
  bool propagateToPlaneDragFree(Vector6d& x, double y_plane_m, double max_time_s, double& t_s) const;
  Vector6d bounceIfNeeded(const Vector6d& before, const Vector6d& after, double h) const;
  proto::BallEstimatorConfig c_;
};

/// The estimate at one time.
struct BallEstimate {
  bool valid = false;
  double t_s = 0.0;
  Vector6d x = Vector6d::Zero();     ///< [p_W (m), v_W (m/s)]
  Matrix6d P = Matrix6d::Zero();
};

class BallEkf {
 public:
  enum class Result { kInitialising, kAccepted, kRejected, kReset, kInvalidFrame };

  /// @throws std::invalid_argument for a non-positive noise, gate or step.
  explicit BallEkf(const proto::BallEstimatorConfig& config);

  /// Feed one frame (in exposure-time order; equal times allowed). Invalid frames only
  /// count. Never throws on data.
  Result update(const proto::CameraFrame& frame);
  /// Forget the ball.
  void reset();

  /// The filtered estimate at the last accepted frame (valid once initialised).
  const BallEstimate& estimate() const { return est_; }
  /// The estimate propagated to t_s >= estimate().t_s (covariance with process noise).
  BallEstimate predictTo(double t_s) const;

  std::uint64_t accepted() const { return accepted_; }
  std::uint64_t rejected() const { return rejected_; }
  std::uint64_t resets() const { return resets_; }
  const BallDynamics& dynamics() const { return dyn_; }

 private:
  void predictInPlace(BallEstimate& e, double t_s) const;
  bool initialise();

  BallDynamics dyn_;
  BallEstimate est_;
  std::vector<std::pair<double, Eigen::Vector3d>> init_;   // frames gathered for the fit
  double t_last_seen_ = -1e300;
  std::uint32_t consecutive_rejects_ = 0;
  std::uint64_t accepted_ = 0, rejected_ = 0, resets_ = 0;
};

/// Predicted ball at the virtual hitting plane.
struct HitPrediction {
  bool valid = false;
  double t_s = 0.0;                          ///< absolute time of the crossing
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();   ///< hitting point (p_y = plane)
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();   ///< ball velocity there
  Matrix7d cov = Matrix7d::Zero();           ///< covariance of [p, v, t]
};

/// Roll `estimate` forward through the bounce to the plane y = config.hit_plane_y_m.
/// Invalid if the estimate is invalid or the mean does not reach the plane within 2 s.
HitPrediction predictHit(const BallDynamics& dynamics, const BallEstimate& estimate);

}  // namespace ttsim::estimation
