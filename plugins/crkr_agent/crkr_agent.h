// The CrKR agent "crkr_player" (Kober et al. 2012; Mülling et al., IJRR 2013 §3.2, Appendix C,
// Algorithm 1): it learns the 15 meta-parameters of a hitting movement — the joint positions and
// velocities at the hit (7 + 7) and the timing (the hit's time after the ball crosses the net)
// — as a function of the ball's state above the net, and plays them on the world's arm with the
// analytic player's stroke generator (plugins/player/stroke.h planStroke: the quintic preparing,
// hitting, follow-through and return stages with its joint-limit and table checks).
//
// One trial (Algorithm 1 with CrKR as the policy):
//   1. At the first ball estimate with a valid hitting-plane prediction, s = (p, v) of the ball
//      where it crosses the net plane (the estimate flown to y = net with the robot's own flight
//      model, gravity and drag; backwards if the estimate is already past the net).
//   2. δ ~ N(δ̄(s), Σ(s)) from the engine stream rng("crkr") (keyed by the trial, so resuming
//      needs no counter); in the demonstration phase the teacher's δ instead: the analytic
//      player's HitPlanner at the predicted crossing of the hitting plane.
//   3. HitPlan{q_hit = δ[0:7], q̇_hit = δ[7:14], t_hit = t_net + δ[14]} → planStroke from the
//      arm's current state; a refused stroke is charged refused_distance_m.
//   4. At the first control tick after t_hit: d = ‖racket centre(t_hit) − ball(t_hit)‖, the
//      racket from ArmInterface::racketAt, the ball the latest prediction flown to t_hit (with
//      the oracle this is the true ball's own model without the racket: the ball the racket had
//      to meet). A hit is a RACKET contact on "ball/contact".
//   5. In phases with learning: Crkr::add(s, δ, cost(d)) — one Cholesky row, O(n²).
//
// Initial policy: the demonstration phase (the first study phase, by name) — the analytic
// player as the teacher inside the same run, so a study is one `ttsim run` and its snapshot
// holds everything. When the first trial of another phase starts, CrKR is rebuilt once with the
// demonstrations' mean δ as its prior mean δ₀ (far from data the mean decays to δ₀, not to 0).
//
// Snapshot (saveState/loadState): proto::LearningAgentState{crkr, trials}; a CrkrState whose
// prior mean is non-zero is one already rebuilt from the demonstrations (a demonstration's mean
// joint configuration is never exactly zero).
//
// Metrics (prefixed with the instance name): hit (1/0), cost, ball_racket_distance_m, executed,
// variance (σ²(s) of the draw), samples.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>

#include "crkr_agent.pb.h"
#include "engine/plugin_registry.h"
#include "estimation.pb.h"
#include "messages.pb.h"
#include "models/arm/arm_interface.h"
#include "plugins/learning/crkr.h"
#include "plugins/player/robot_table.h"
#include "plugins/player/stroke.h"

namespace ttsim::crkr_agent {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Vector7d = Eigen::Matrix<double, 7, 1>;

/// Sizes of s (the ball's position and velocity above the net) and δ (q_hit 7, q̇_hit 7, the
/// hit's time after the net crossing).
constexpr int kStateDim = 6, kDeltaDim = 15;

/// The cost of a trial from its ball–racket distance: (max(d, floor) / scale)².
double trialCost(const proto::CrkrAgentConfig& config, double distance_m);

/// Fly (p, v) under gravity and quadratic drag by dt (either sign; RK4, steps of at most
/// step_s). No table.
void flyBy(const player::FlightModel& model, Eigen::Vector3d& p, Eigen::Vector3d& v, double dt_s);

/// The state where the flight from (p, v) at t crosses y = plane_y (forwards or backwards,
/// within 2 s); false if it does not.
bool crossPlaneY(const player::FlightModel& model, Eigen::Vector3d p, Eigen::Vector3d v, double t_s,
                 double plane_y_m, Vector6d& s, double& t_cross_s);

/// Validated config with defaults filled. @throws std::invalid_argument naming the field.
proto::CrkrAgentConfig validatedConfig(const proto::CrkrAgentConfig& config);

/// CrKR's model settings from a validated config: λ, the kernel's length scales over s (6),
/// δ₀ = prior_mean (size 15) and the exploration shape (diag(e²), or with
/// exploration_demonstration_fraction f > 0 and a non-empty demo_covariance (15 × 15)
/// f² Cov + diag(e²)).
learning::CrkrConfig crkrModelConfig(const proto::CrkrAgentConfig& config,
                                     const Eigen::VectorXd& prior_mean,
                                     const Eigen::MatrixXd& demo_covariance);

/// The model rebuilt from the demonstrations `demos` (its samples, in order) with their mean δ
/// as δ₀ — the initial policy "obtained by training the algorithm with the demonstrations"
/// (§2.2) — plus the optional affine prior (prior_linear_ridge) and the kernel metric fitted
/// to the hitting points (kernel_hit_length_scale, with `kinematics` for the racket's position).
/// @throws std::logic_error if `demos` has no samples.
std::unique_ptr<learning::Crkr> withDemonstrationPrior(const proto::CrkrAgentConfig& config,
                                                       const learning::Crkr& demos,
                                                       const kinematics::WamKinematics& kinematics);

class CrkrAgent final : public Component {
 public:
  /// @throws std::invalid_argument for a bad config (the field, its value, what was expected).
  CrkrAgent(std::string name, const proto::CrkrAgentConfig& config, arm::ArmInterface& arm,
            const proto::Scenario& scenario);
  ~CrkrAgent() override;

  void declare(Wiring& wiring) override;
  void onTrialStart(EngineContext& ctx) override;
  void onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) override;
  std::string saveState() const override;
  void loadState(const std::string& bytes) override;

  const learning::Crkr& crkr() const { return *crkr_; }
  std::uint64_t trials() const { return trials_; }

 private:
  void onEstimate(EngineContext& ctx, const proto::BallEstimateMsg& m);
  bool clearOfTable(const Vector7d& q, std::string* why) const;
  // The teacher's plan for the current ball's hitting-plane prediction at this racket speed.
  player::HitPlan teacherPlan(double speed_scale) const;
  // planStroke (or planStrokeOrBrake with finish_at_rest) of h from q0 at rest at t0.
  std::shared_ptr<const arm::JointTrajectory> strokeFor(const player::HitPlan& h, double t0,
                                                        const Vector7d& q0, std::string* why,
                                                        bool* braked) const;
  // prior_teacher_plan: δ₀ of the current ball into d0 (size 15); false if no plan.
  bool teacherPrior(double t0, const Vector7d& q0, Eigen::VectorXd& d0) const;
  double tableDistance(const Vector7d& q) const;
  double nextTick_s(double t_s) const;
  Eigen::Vector3d ballAt(double t_s) const;
  void rebuildWithDemonstrationPrior();

  proto::CrkrAgentConfig cfg_;
  arm::ArmInterface& arm_;
  player::HitPlanner planner_;
  Vector7d rest_, qd_max_, qdd_max_;
  player::RobotTableModel table_;
  double clearance_m_ = 0.0, net_y_m_ = 0.0;
  double period_s_ = 0.002;
  std::int64_t rate_hz_ = 500;
  player::FlightModel flight_;

  // Cross-trial state.
  std::unique_ptr<learning::Crkr> crkr_;
  bool prior_from_demonstrations_ = false;
  std::uint64_t trials_ = 0;

  // Per trial.
  bool demonstrating_ = false, decided_ = false, executed_ = false, evaluated_ = false;
  bool contact_ = false;
  bool braked_ = false;  // the executed stroke brakes after the hit (finish_at_rest)
  std::string refused_;
  Vector6d s_ = Vector6d::Zero();
  Eigen::VectorXd delta_;
  Eigen::VectorXd shift_;  // δ₀(s) − m with prior_teacher_plan (CrKR holds δ − shift_), else 0
  double t_net_s_ = 0.0, t_hit_s_ = 0.0, variance_ = 0.0, distance_m_ = 0.0;
  // The latest prediction of the hitting-plane crossing (p, v, t).
  Eigen::Vector3d hit_p_ = Eigen::Vector3d::Zero(), hit_v_ = Eigen::Vector3d::Zero();
  double hit_t_s_ = 0.0;
  TimerId eval_timer_ = 0;
};

/// Register "crkr_player". @throws std::logic_error if already registered.
void registerCrkrAgentPlugins(PluginRegistry& registry);

}  // namespace ttsim::crkr_agent
