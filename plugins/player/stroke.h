// The analytic player's hitting plan and its joint-space stroke (Mülling, Kober & Peters 2011;
// IJRR 2013 §3.1): the hitting point on the virtual hitting plane, the racket normal and
// velocity there (return_planner.h), their joint-space image by inverse kinematics and the
// racket Jacobian, and the stages preparing → hitting → follow-through → return to rest as
// fifth-order polynomials.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "models/arm/trajectory.h"
#include "player.pb.h"
#include "plugins/kinematics/wam_kinematics.h"
#include "plugins/player/return_planner.h"

namespace ttsim::player {

using Vector7d = kinematics::Vector7d;

/// The task the planner serves: where returns should land and what they must clear (W).
struct CourtModel {
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();  ///< ball centre at the landing [m]
  double net_y_m = 0.0;
  double net_top_z_m = 0.0;                            ///< top of the net [m]
};

struct HitPlan {
  bool ok = false;
  std::string reason;              ///< why not, when !ok
  double t_hit_s = 0.0;
  double flight_time_s = 0.0;      ///< of the planned return
  Eigen::Vector3d p_ball_W = Eigen::Vector3d::Zero();   ///< ball centre at the hit
  Eigen::Vector3d v_in_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_out_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_racket_W = Eigen::Vector3d::Zero(); ///< racket centre at the hit
  RacketAim racket;
  Vector7d q_hit = Vector7d::Zero();
  Vector7d qd_hit = Vector7d::Zero();
};

/// The return flights one aim() solved, per candidate flight time: the next aim() for the
/// same ball starts its shooting from them. Between two estimates the prediction moves by
/// millimetres. The flight does not depend on where it starts, p(T) = p₀ + F(v₀), so moving
/// the hitting point by Δ moves the landing by exactly Δ: the next start is the previous
/// answer corrected by one chord step, −J⁻¹Δ, and one or two plain flights confirm it
/// (instead of three or four flights with the sensitivity). The answers agree within the
/// shooting's 1e-6 m tolerance either way; keep one memo per ball (reset it at each trial) so
/// a plan depends only on that ball's estimates.
struct AimMemo {
  Eigen::Vector3d p_ball_W = Eigen::Vector3d::Zero();   ///< the hitting point they were for
  std::vector<Eigen::Vector3d> v_out;      ///< the converged velocity, or NaN
  std::vector<Eigen::Matrix3d> jacobian;   ///< ∂p(T)/∂v₀ there (chord steps), or NaN
};

class HitPlanner {
 public:
  /// @throws std::invalid_argument for inconsistent stage or flight-time settings.
  HitPlanner(const proto::AnalyticPlayerConfig& config, const kinematics::WamKinematicParams& kin,
             const CourtModel& court, const Vector7d& qd_max_radps, const Vector7d& rest_q_rad);

  /// Clearance of a configuration from obstacles [m] (larger is better).
  using Clearance = std::function<double(const Vector7d& q)>;

  /// Plan a hit of the ball at (p_ball, v_in) at t_hit, seeding the IK with q_seed.
  /// `speed_scale` multiplies the racket speed (the teacher's variability; 1 = as planned).
  /// With `clearance`, a seed whose solution is closer than `wanted_m` to an obstacle is
  /// followed by further seeds (the rest posture with the shoulder and upper-arm rotations
  /// turned ±0.5 rad), and the converged solution with the largest clearance is taken: of
  /// the two redundant DoF of a racket position and normal, the elbow's swivel decides
  /// whether the upper arm hangs towards the table.
  /// `ik_memo` (optional): IK runs shared by calls that plan the same ball with the same
  /// speed_scale from different seeds (kinematics::IkRunMemo); the plan is the same with or
  /// without it.
  HitPlan plan(double t_hit_s, const Eigen::Vector3d& p_ball_W, const Eigen::Vector3d& v_in_W,
               const Vector7d& q_seed, double speed_scale = 1.0, const Clearance& clearance = {},
               double wanted_m = 0.0, kinematics::IkRunMemo* ik_memo = nullptr) const;

  /// plan() in its two parts, for a caller that tries several seeds for one ball: aim() is
  /// the return flight and the racket's velocity, normal and position at the hit (it depends
  /// on neither the seed nor the clearance; `reason` is set if no return clears the net), and
  /// reach() the hitting posture for an aimed plan (IK, joint velocities; sets `ok` or
  /// `reason`). plan(…) == reach(aim(…), …), bit for bit.
  /// `memo` (optional, used only with drag): the previous aim's flights for this ball.
  HitPlan aim(double t_hit_s, const Eigen::Vector3d& p_ball_W, const Eigen::Vector3d& v_in_W,
              double speed_scale = 1.0, AimMemo* memo = nullptr) const;
  /// Every candidate flight time's aim that clears the net, slowest racket first (aim() is
  /// the first, or the "no return flight clears the net" plan if there is none): the
  /// alternatives a player falls back on when no stroke to the first can be executed.
  std::vector<HitPlan> aimAll(double t_hit_s, const Eigen::Vector3d& p_ball_W,
                              const Eigen::Vector3d& v_in_W, double speed_scale = 1.0,
                              AimMemo* memo = nullptr) const;
  /// A re-plan keeps the committed stroke's return: moves the aim with flight time
  /// `flight_time_s` (if it still clears the net) to the front of aimAll()'s list, the rest in
  /// their order. Returns whether it was there.
  static bool keepFlightTime(std::vector<HitPlan>& aims, double flight_time_s);
  /// The plan aim() returns when aimAll() finds nothing: the ball, and the reason.
  static HitPlan noReturnFlight(double t_hit_s, const Eigen::Vector3d& p_ball_W,
                                const Eigen::Vector3d& v_in_W);
  /// `ik_restarts` >= 0 overrides the IK's restarts after its seed (0: the seed alone).
  void reach(HitPlan& aimed, const Vector7d& q_seed, const Clearance& clearance = {},
             double wanted_m = 0.0, kinematics::IkRunMemo* ik_memo = nullptr,
             int ik_restarts = -1) const;

  const kinematics::WamKinematics& kinematics() const { return kin_; }
  const proto::AnalyticPlayerConfig& config() const { return cfg_; }
  const FlightModel& flight() const { return flight_; }
  const CourtModel& court() const { return court_; }

 private:
  proto::AnalyticPlayerConfig cfg_;
  kinematics::WamKinematics kin_;
  CourtModel court_;
  FlightModel flight_;
  Vector7d qd_max_, rest_;
};

/// Consecutive quintic segments; before the first its start state, after the last its end
/// (at rest). Segment i+1 starts where segment i ends, in time and state.
class StrokeTrajectory final : public arm::JointTrajectory {
 public:
  explicit StrokeTrajectory(std::vector<arm::QuinticTrajectory> segments);
  void evaluate(double t_s, Vector7d& q, Vector7d& qd, Vector7d& qdd) const override;
  double startTime_s() const override { return segments_.front().startTime_s(); }
  double endTime_s() const override { return segments_.back().endTime_s(); }
  const std::vector<arm::QuinticTrajectory>& segments() const { return segments_; }

 private:
  std::vector<arm::QuinticTrajectory> segments_;
};

/// Stage durations of one stroke (the teacher varies them).
struct StageTimes {
  double swing_s = 0.3;
  double follow_through_s = 0.25;
  double return_s = 0.9;
  double backswing_fraction = 0.5;
};

/// The whole stroke from the desired state (q0, qd0, qdd0) at t0 to the hit and back to
/// rest: a preparing stage to the backswing posture when there is time for it (at least
/// 0.1 s before the swing), else the swing from the current state. Null with `why` set if
/// there is not enough time (under 0.08 s) or the stroke would leave the joint limits (minus
/// margin) or exceed velocity_margin · q̇_max (sampled every 5 ms), or if `clear` (when
/// given) rejects a configuration on it (sampled every 10 ms; it returns false and says why).
using ClearanceCheck = std::function<bool(const Vector7d& q, std::string* why)>;
std::shared_ptr<const StrokeTrajectory> planStroke(
    const HitPlan& hit, double t0_s, const Vector7d& q0, const Vector7d& qd0,
    const Vector7d& qdd0, const StageTimes& stages, const Vector7d& rest_q,
    const kinematics::WamKinematics& kin, const Vector7d& qd_max, double velocity_margin,
    double limit_margin_rad, std::string* why, const ClearanceCheck& clear = {});

/// planStroke's stroke without its feasibility checks (the same segments, bit for bit): null
/// with `why` set only if there is not enough time (under 0.08 s before the hit). For callers
/// that check the stroke themselves, e.g. stroke_finish.h's planStrokeOrBrake.
std::shared_ptr<const StrokeTrajectory> buildStroke(
    const HitPlan& hit, double t0_s, const Vector7d& q0, const Vector7d& qd0,
    const Vector7d& qdd0, const StageTimes& stages, const Vector7d& rest_q,
    const kinematics::WamKinematics& kin, double limit_margin_rad, std::string* why);

}  // namespace ttsim::player
