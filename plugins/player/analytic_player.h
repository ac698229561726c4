// The analytic (biomimetic) player as an agent plugin (Mülling, Kober & Peters 2011; IJRR
// 2013 §3.1). It reads ball predictions (the EKF's "ball/estimate", or the world's oracle),
// plans the hit on the virtual hitting plane (stroke.h) and drives the arm it finds in the
// world's services through the stages
//   awaiting → preparing → hitting → follow-through → return to rest,
// re-planning the remaining polynomial from the current desired state whenever the
// prediction moves, until replan_cutoff_s before the hit. Balls it cannot reach (IK, joint
// limits, velocity limits, no return that clears the net) are ignored: the arm stays at rest.
//
// Teacher mode (config.teacher): per-trial human-like variability in the stage durations, the
// backswing and the racket speed, from the engine's "teacher" stream; with
// record_demonstration the stroke goes into the trial record (proto::StrokeDemonstration).
//
// Metrics (prefixed with the instance name): planned, unreachable, replans, lead_s (time from the
// first plan to the hit), velocity_reward (exp(−‖q̇_des − q̇‖) at the planned hit,
// IJRR 2013 §3.3.2), hit_error_m (racket centre to its planned position at the hit).
#pragma once

#include <memory>
#include <string>

#include "engine/plugin_registry.h"
#include "estimation.pb.h"
#include "messages.pb.h"
#include "models/arm/arm_interface.h"
#include "plugins/player/robot_table.h"
#include "plugins/player/stroke.h"

namespace ttsim::player {

class AnalyticPlayer final : public Component {
 public:
  /// @throws std::invalid_argument for an inconsistent config (HitPlanner).
  AnalyticPlayer(std::string name, const proto::AnalyticPlayerConfig& config,
                 arm::ArmInterface& arm, const proto::Scenario& scenario);

  void declare(Wiring& wiring) override;
  void onTrialStart(EngineContext& ctx) override;
  void onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) override;

  const HitPlanner& planner() const { return planner_; }

 private:
  // `awaited`: a prediction that arrived before the planning horizon, looked at again.
  void onEstimate(EngineContext& ctx, const proto::BallEstimateMsg& m, bool awaited);
  double nextTick_s(double t_s) const;

  proto::AnalyticPlayerConfig cfg_;
  arm::ArmInterface& arm_;
  HitPlanner planner_;
  Vector7d rest_, qd_max_;
  RobotTableModel table_;  // strokes that would come too close to the table are not started
  double clearance_m_ = 0.0;
  double period_s_ = 0.002;
  std::int64_t rate_hz_ = 500;

  // Per trial.
  StageTimes stages_;
  double speed_scale_ = 1.0, timing_offset_s_ = 0.0;
  std::shared_ptr<const StrokeTrajectory> stroke_;
  HitPlan plan_;
  AimMemo aim_memo_;   // this ball's return flights, the next estimate's starts
  bool planned_ = false, gave_up_ = false;
  // The last prediction found out of the IK's reach (before any plan): a later one within
  // the re-planning tolerances of it is not solved again.
  bool ik_failed_ = false;
  Eigen::Vector3d failed_p_W_ = Eigen::Vector3d::Zero();
  double failed_t_hit_s_ = 0.0;
  int replans_ = 0;
  std::string unreachable_;
  double first_plan_s_ = 0.0;
  Eigen::Matrix<double, 6, 1> first_state_ = Eigen::Matrix<double, 6, 1>::Zero();
  bool contact_ = false;
  double contact_t_s_ = 0.0;
  double racket_error_m_ = -1.0, velocity_reward_ = 0.0;
  TimerId eval_timer_ = 0, await_timer_ = 0;
  proto::StrokeDemonstration demo_;
};

/// Register "analytic_player". @throws std::logic_error if already registered.
void registerPlayerPlugins(PluginRegistry& registry);

}  // namespace ttsim::player
