// The racket as the ball sees it: a rigid disc whose pose over the current step comes from
// whoever moves it (the arm model, or a scripted racket in tests).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>

namespace ttsim::ball {

/// Kinematic state of the racket disc at one instant, all in W.
struct RacketState {
  Eigen::Vector3d p_W_center = Eigen::Vector3d::Zero();  ///< disc centre [m]
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitY();        ///< unit normal of the face
  Eigen::Vector3d v_W_center = Eigen::Vector3d::Zero();  ///< centre velocity [m/s]
  Eigen::Vector3d w_W = Eigen::Vector3d::Zero();         ///< angular velocity [rad/s]

  /// Velocity of the material point of the racket at `p_W` [m/s].
  Eigen::Vector3d pointVelocity(const Eigen::Vector3d& p_W) const {
    return v_W_center + w_W.cross(p_W - p_W_center);
  }
};

/// Implemented by the arm. The ball calls racketAt(t) for any t in [t_ball, horizon] while
/// it integrates (inside CVODE's root function), so implementations must be cheap, pure
/// (no side effects, same answer for the same t) and continuous in t.
class RacketSource {
 public:
  virtual ~RacketSource() = default;
  /// The latest time [s] up to which racketAt() is valid (e.g. the arm's next control
  /// tick, to which it has already advanced). +inf if unbounded.
  virtual double horizonSeconds() const = 0;
  /// Racket state at `t_s`. Precondition: t_s <= horizonSeconds() and t_s not earlier
  /// than the start of the ball's current step.
  virtual RacketState racketAt(double t_s) const = 0;
};

/// A racket moving at constant linear velocity and constant angular velocity from a pose
/// at t0: p(t) = p0 + v (t − t0), n(t) = R(w (t − t0)) n0. For tests and benchmarks.
class ScriptedRacket final : public RacketSource {
 public:
  ScriptedRacket(double t0_s, const Eigen::Vector3d& p0_W, const Eigen::Vector3d& n0_W,
                 const Eigen::Vector3d& v_W, const Eigen::Vector3d& w_W = Eigen::Vector3d::Zero())
      : t0_s_(t0_s), p0_W_(p0_W), n0_W_(n0_W.normalized()), v_W_(v_W), w_W_(w_W) {}

  /// Limit the horizon, as an arm that has only advanced to its next tick would.
  void setHorizon(double horizon_s) { horizon_s_ = horizon_s; }
  double horizonSeconds() const override { return horizon_s_; }

  RacketState racketAt(double t_s) const override {
    const double dt = t_s - t0_s_;
    RacketState s;
    s.p_W_center = p0_W_ + dt * v_W_;
    const double angle = w_W_.norm() * dt;
    s.n_W = angle > 0.0 ? Eigen::AngleAxisd(angle, w_W_.normalized()) * n0_W_ : n0_W_;
    s.v_W_center = v_W_;
    s.w_W = w_W_;
    return s;
  }

 private:
  double t0_s_;
  Eigen::Vector3d p0_W_, n0_W_, v_W_, w_W_;
  double horizon_s_ = std::numeric_limits<double>::infinity();
};

/// Disc geometry: signed distance of a point to a solid disc (a short cylinder), its
/// closest point and outward normal. `radius_m` R, `thickness_m` h (faces at ±h/2).
struct RacketDisc {
  double radius_m = 0.08;
  double thickness_m = 0.01;

  /// Continuous signed distance [m] from `p_W` to the disc of pose `s`.
  double signedDistance(const RacketState& s, const Eigen::Vector3d& p_W) const;
  /// Closest point on the solid disc to `p_W`, and the unit normal pointing from it to p
  /// (for a point inside, the nearer face's normal).
  void closest(const RacketState& s, const Eigen::Vector3d& p_W, Eigen::Vector3d& q_W,
               Eigen::Vector3d& n_W) const;
};

}  // namespace ttsim::ball
