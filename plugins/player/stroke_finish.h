// Braking after the hit instead of refusing a stroke (Mülling et al., IJRR 2013 §3.1: the
// robot stops a movement that would come too close to the table).
//
// planStroke (stroke.h) refuses a whole stroke for any fault on it: a joint limit, a velocity
// limit or the table clearance, anywhere from its start to the end of the return to rest. A
// fault that comes only after the hit costs nothing the stroke is for: the racket has met the
// ball. Such a stroke is played here up to a cut shortly after the hit (the racket keeps its
// hitting velocity through the contact), then every joint brakes at a constant deceleration,
// all stopping together within a fraction of their acceleration limits, and the arm holds
// there. The braked stroke is checked again; a stroke faulty before the cut is still refused.
//
// The same braking as the MoMP agent's finish_at_rest (plugins/momp_agent), written once for
// any JointTrajectory: the CrKR agent, its teacher and the analytic player use it on
// planStroke's quintics.
#pragma once

#include <memory>
#include <string>

#include "models/arm/trajectory.h"
#include "plugins/player/stroke.h"

namespace ttsim::player {

/// The first sample of a stroke that planStroke's checks reject.
struct StrokeFault {
  bool found = false;
  double t_s = 0.0;  ///< time of the faulty sample [s]
  std::string why;   ///< planStroke's reason, and for a table fault the time from the hit
};

/// planStroke's checks on any trajectory, sample by sample from t0_s to its end every 5 ms:
/// every joint inside its limits and below velocity_margin · q̇_max, and `clear` (when given)
/// every 10 ms. Returns the first fault (found = false if none). The same samples, order and
/// reasons as planStroke, so planStroke(…) is refused exactly when
/// firstStrokeFault(*buildStroke(…), …) finds a fault.
/// \param[in] qd_max_radps  velocity limits (size 7) [rad/s]
StrokeFault firstStrokeFault(const arm::JointTrajectory& stroke, double t0_s, double t_hit_s,
                             const kinematics::WamKinematics& kin, const Vector7d& qd_max_radps,
                             double velocity_margin, const ClearanceCheck& clear = {});

/// A stroke followed up to cut_s, then braked: from the stroke's (q_c, q̇_c) at cut_s every
/// joint decelerates constantly, q̈ = −q̇_c / t_b with t_b = max_i |q̇_c,i| / a_i, so all stop
/// together at cut_s + t_b and none exceeds its a_i; then it holds q_c + q̇_c t_b / 2.
/// Before cut_s it is the stroke, bit for bit.
class BrakedStroke final : public arm::JointTrajectory {
 public:
  /// \param[in] decel_max_radps2  a_i, the deceleration allowed per joint (size 7) [rad/s²]
  /// @throws std::invalid_argument if stroke is null, cut_s is not finite, or any a_i is not
  /// finite and > 0.
  BrakedStroke(std::shared_ptr<const arm::JointTrajectory> stroke, double cut_s,
               const Vector7d& decel_max_radps2);

  void evaluate(double t_s, Vector7d& q, Vector7d& qd, Vector7d& qdd) const override;
  double startTime_s() const override { return stroke_->startTime_s(); }
  double endTime_s() const override { return cut_s_ + tb_; }
  double cut_s() const { return cut_s_; }
  double brakeDuration_s() const { return tb_; }
  const Vector7d& stop_q() const { return q_stop_; }

 private:
  std::shared_ptr<const arm::JointTrajectory> stroke_;
  double cut_s_, tb_ = 0.0;
  Vector7d q_c_, qd_c_, q_stop_;
};

/// How a stroke with a fault after its hit finishes.
struct FinishOptions {
  double delay_s = 0.02;      ///< follow-through kept past the hit [s], >= 0
  double deceleration = 0.8;  ///< fraction of each joint's acceleration limit, in (0, 1]
};

/// The braked version of `stroke` for a first fault at fault_t_s: cut at t_hit_s + delay_s,
/// braking at deceleration · qdd_max. Null if the fault is not after the cut (a stroke faulty
/// before or at its hit, or within the delay, is not braked).
/// \param[in] qdd_max_radps2  acceleration limits (size 7) [rad/s²]
std::shared_ptr<const BrakedStroke> brakeAfterHit(
    std::shared_ptr<const arm::JointTrajectory> stroke, double t_hit_s, double fault_t_s,
    const Vector7d& qdd_max_radps2, const FinishOptions& options);

/// planStroke, except that a stroke whose first fault comes after t_hit + delay_s brakes
/// (brakeAfterHit) instead of being refused, if the braked stroke passes the same checks.
/// Null with `why` if refused: a fault before the cut, or the braked stroke's own fault
/// ("…; braking after the hit instead: …"). `braked` (when given) says whether the stroke
/// returned is a braked one. With no fault it returns planStroke's stroke.
std::shared_ptr<const arm::JointTrajectory> planStrokeOrBrake(
    const HitPlan& hit, double t0_s, const Vector7d& q0, const Vector7d& qd0, const Vector7d& qdd0,
    const StageTimes& stages, const Vector7d& rest_q, const kinematics::WamKinematics& kin,
    const Vector7d& qd_max, double velocity_margin, double limit_margin_rad,
    const Vector7d& qdd_max_radps2, const FinishOptions& options, std::string* why,
    bool* braked = nullptr, const ClearanceCheck& clear = {});

}  // namespace ttsim::player
