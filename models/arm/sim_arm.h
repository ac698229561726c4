// The simulated WAM as an engine model (ttsim::ContinuousModel) and as an ArmInterface.
//
// Timing (DESIGN.md "Co-simulation step"): at every 500 Hz control tick t_k (periodic source,
// Phase::kActuate) the arm latches a torque computed from its state at t_k (zero-order
// hold). advanceTo(frontier) then integrates whole control periods: since the torque over
// [t_k, t_k+1] is fixed at t_k, the arm is a lookahead model and always stops exactly on the
// control grid (the engine never asks beyond the next tick). The ball, advanced after the
// arm, reads the racket over the last step with racketAt(t).
//
// Safety at each tick (paper §3.1):
//   * a commanded trajectory whose hitting configuration violates the joint limits is
//     rejected (kPlannedJointLimit);
//   * if the desired state at the next tick violates a position or velocity limit, the
//     movement stops and the arm holds where it is (kNextJointLimit → kStopped);
//   * if a link or the racket is closer to the table than table_stop_distance_m, at the
//     measured configuration or at the desired one `guard_preview_s` ahead, the stroke
//     stops: the arm brakes at its acceleration limits and returns to rest
//     (kTableProximity → kReturnToRest).
// Rest: when the arm holds with q̇ exactly 0 at exactly its hold position, the held torque is
// exactly the gravity torque (the PD terms vanish), so the true motion is rest; the period
// is skipped without integrating (skip_at_rest).
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "arm.pb.h"
#include "engine/simulation.h"
#include "models/arm/arm_interface.h"
#include "models/arm/controller.h"
#include "models/arm/table_guard.h"
#include "models/arm/wam_plant.h"

namespace ttsim::arm {

/// A stop as the trial record carries it (proto::ArmStop).
proto::ArmStop toProto(const StopRecord& stop);

struct SimArmConfig {
  /// Validated arm parameters (default: the embedded wam7w.pbtxt).
  proto::ArmParams params;
  /// plant.cable_transmission also turns on the controller's motor-side saturation.
  PlantOptions plant;
  FeedForwardAt feed_forward = FeedForwardAt::kMeasuredState;
  /// Cancel the parameters' joint friction in the feed-forward (with plant.friction on, the
  /// controller then knows the friction exactly; off, the PD alone fights it).
  bool compensate_friction = false;
  TableBox table;
  bool table_guard = true;
  /// Also check the desired configuration this far ahead in a tracked trajectory [s].
  double guard_preview_s = 0.1;
  bool skip_at_rest = true;
  /// Initial joint configuration of every trial; NaN entries mean the rest posture.
  Vector7d initial_q_rad = Vector7d::Constant(std::numeric_limits<double>::quiet_NaN());
  /// Topic of proto::ArmCommand messages; empty = do not subscribe.
  std::string command_topic = "arm/command";

  /// The defaults with the embedded parameters.
  static SimArmConfig defaults();
};

/// Counters of the control loop (reported into the trial record as metrics).
struct ArmLoopStats {
  std::int64_t ticks = 0;
  std::int64_t saturated_ticks = 0;
  std::int64_t missed_ticks = 0;
  std::int64_t guard_exact_checks = 0;   ///< ticks where FCL ran
};

class SimulatedArm final : public ContinuousModel, public ArmInterface {
 public:
  /// @throws ArmParamsError if config.params are invalid, std::invalid_argument on bad options.
  SimulatedArm(std::string name, SimArmConfig config);
  ~SimulatedArm() override;

  // --- ttsim::ContinuousModel ---
  void declare(Wiring& wiring) override;
  void onTrialStart(EngineContext& ctx) override;
  void onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) override;
  Advance advanceTo(TimeNs frontier_ns) override;
  void hashState(Sha256& h) const override;

  // --- ArmInterface ---
  bool commandTrajectory(std::shared_ptr<const JointTrajectory> trajectory,
                         double t_hit_s = std::numeric_limits<double>::quiet_NaN()) override;
  void commandHold() override;
  void commandTorque(const Eigen::Ref<const Vector7d>& torque_Nm) override;
  ArmState state() const override;
  const std::vector<StopRecord>& stops() const override { return stops_; }
  double stepStart_s() const override { return nsToSeconds(t0_ns_); }
  double stepEnd_s() const override { return nsToSeconds(t1_ns_); }
  double racketWindowStart_s() const override { return nsToSeconds(tp_ns_); }
  RacketState racketAt(double t_s) const override;
  /// Racket state at joint state (q, q̇) by the DH chain and the geometric Jacobian
  /// (what racketAt evaluates; equals WamPlant::racketState to round-off).
  RacketState racketFromJoints(const Vector7d& q, const Vector7d& qd) const;
  RacketState racketInWindow(double t_s) const;   // racketAt without the memo

  // --- Driving without an engine (tests, benchmarks) ---
  /// Start a trial at time 0 from `q0` at rest (no tick scheduled).
  void resetTrial(const Eigen::Ref<const Vector7d>& q0_rad);
  /// The control tick at the arm's current time (must be on the grid).
  void controlTick();
  /// Integrate to the next control tick.
  void advancePeriod();

  const WamPlant& plant() const { return *plant_; }
  const ArmLoopStats& loopStats() const { return loop_; }
  const TableGuard& tableGuard() const { return *guard_; }
  const SimArmConfig& config() const { return config_; }
  /// Desired joint state latched at the last tick (for tracking-error measurements).
  const Vector7d& desiredQ() const { return q_d_; }
  /// Smallest table distance seen at the ticks of this trial (lower bound above the guard's
  /// exact range).
  double minTableDistance_m() const { return min_table_distance_m_; }
  /// Within the joint position limits (minus margin)?
  bool withinLimits(const Vector7d& q_rad, double margin_rad = 0.0) const;

 private:
  void stop(StopReason reason, const std::string& text);
  void startReturnToRest(const std::string& text);
  double tableDistance(const Vector7d* q, int* which);
  bool nextStateViolates(const Vector7d& q, const Vector7d& qd, std::string& text) const;

  SimArmConfig config_;
  std::unique_ptr<WamPlant> plant_;
  ComputedTorqueController controller_;
  std::unique_ptr<TableGuard> guard_;
  DhChain chain_;
  PeriodicGrid grid_;
  Vector7d q_rest_, q_min_, q_max_, qd_max_, qdd_max_;
  std::vector<std::string> joint_names_;
  Eigen::Vector3d p_7R_ = Eigen::Vector3d::Zero(), n_7R_ = Eigen::Vector3d::UnitY();  // racket in the flange

  // Per-trial state.
  TimeNs t_ns_ = 0;                 // the arm's time: always on the control grid
  std::int64_t k_ = 0;              // index of t_ns_ on the grid
  bool latched_ = false;            // a torque was latched at t_ns_
  bool at_rest_ = false;            // the next period may be skipped
  ArmMode mode_ = ArmMode::kHold;
  std::uint32_t faults_ = kFaultNone;
  Vector7d hold_q_ = Vector7d::Zero();
  Vector7d q_d_ = Vector7d::Zero(), qd_d_ = Vector7d::Zero(), qdd_d_ = Vector7d::Zero();
  Vector7d torque_cmd_ = Vector7d::Zero();
  std::shared_ptr<const JointTrajectory> trajectory_;
  PendingCommand pending_;  // applied at the next tick
  // The last integrated step.
  TimeNs tp_ns_ = 0, t0_ns_ = 0, t1_ns_ = 0;   // previous step [tp, t0], last step [t0, t1]
  // racketAt's last answers within the current two steps (the ball asks for the same times
  // again: its root functions and its contact audit); cleared whenever the steps change.
  struct RacketMemo {
    double t_s = 0.0;
    RacketState racket;
  };
  mutable std::array<RacketMemo, 4> racket_memo_{};
  mutable int racket_memo_size_ = 0, racket_memo_next_ = 0;
  Vector7d qp_ = Vector7d::Zero(), qdp_ = Vector7d::Zero();  // state at tp
  Vector7d q0_ = Vector7d::Zero(), qd0_ = Vector7d::Zero(), q1_ = Vector7d::Zero(),
           qd1_ = Vector7d::Zero();
  std::vector<StopRecord> stops_;
  ArmLoopStats loop_;
  double min_table_distance_m_ = std::numeric_limits<double>::infinity();
};

}  // namespace ttsim::arm
