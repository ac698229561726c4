// The arm as the rest of the system sees it: the simulated WAM (models/arm/sim_arm.h) and
// the hardware bridge implement this same interface. No Simbody here.
//
// Frames and units: joint vectors have 7 entries, base to wrist, in rad, rad/s, rad/s², N·m;
// Cartesian quantities are in the world frame W (at the robot's mounting base, z up, −y
// towards the opponent), in m and m/s. Times are engine seconds (ns at the engine boundary).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace ttsim::arm {

using Vector7d = Eigen::Matrix<double, 7, 1>;

/// What the arm is doing.
enum class ArmMode : std::uint8_t {
  kHold = 0,          ///< holding a fixed position (zero velocity)
  kTrack = 1,         ///< tracking a desired joint trajectory (computed torque)
  kTorque = 2,        ///< applying commanded torques (saturated, nothing else)
  kStopped = 3,       ///< a joint-limit stop: holding where the stop happened
  kReturnToRest = 4,  ///< after a table-proximity stop: braking, then back to rest
};
const char* armModeName(ArmMode mode);

/// Why a movement was stopped or a command refused (paper §3.1). Mirrors
/// proto::ArmStopReason value for value.
enum class StopReason : std::uint8_t {
  kNone = 0,
  kPlannedJointLimit = 1,  ///< a planned hitting configuration outside the limits: rejected
  kNextJointLimit = 2,     ///< the next desired state violates a limit: movement stopped
  kTableProximity = 3,     ///< a link or the racket came too close to the table
  kBadCommand = 4,         ///< a non-finite command
};
const char* stopReasonName(StopReason reason);

/// One stop, with a human-readable account (which joint or link, the value, the limit).
struct StopRecord {
  double t_s = 0.0;
  StopReason reason = StopReason::kNone;
  std::string text;
};

/// Fault bits of ArmState::faults.
enum ArmFault : std::uint32_t {
  kFaultNone = 0,
  kFaultTorqueSaturated = 1u << 0,  ///< some joint's torque was clipped at the last tick
  kFaultStopped = 1u << 1,          ///< a safety stop is in effect
  kFaultMissedTick = 1u << 2,       ///< integrated past a control tick without a new torque
};

/// A desired joint trajectory, evaluated at any time. Before its start it returns its
/// start state; after its end, its final position with zero velocity and acceleration.
class JointTrajectory {
 public:
  virtual ~JointTrajectory() = default;
  /// Desired state at `t_s` [s] (q in rad, qd in rad/s, qdd in rad/s²). Must not allocate.
  virtual void evaluate(double t_s, Vector7d& q, Vector7d& qd, Vector7d& qdd) const = 0;
  virtual double startTime_s() const = 0;
  virtual double endTime_s() const = 0;
};

/// The state the arm reports at a control tick.
struct ArmState {
  double t_s = 0.0;
  Vector7d q_rad = Vector7d::Zero();
  Vector7d qd_radps = Vector7d::Zero();
  Vector7d torque_Nm = Vector7d::Zero();  ///< applied (after saturation), held since t_s
  ArmMode mode = ArmMode::kHold;
  std::uint32_t faults = kFaultNone;      ///< ArmFault bits
};

/// The racket centre at one instant, in W.
struct RacketState {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();   ///< racket centre
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitZ();    ///< unit normal of the hitting face
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero(); ///< velocity of the racket centre
  Eigen::Vector3d w_W_radps = Eigen::Vector3d::Zero(); ///< angular velocity of the racket
};

/// A command given between control ticks, which an arm applies at its next tick: the
/// simulated arm and the hardware bridge keep the same one.
class PendingCommand {
 public:
  void track(std::shared_ptr<const JointTrajectory> trajectory) {
    set(ArmMode::kTrack);
    trajectory_ = std::move(trajectory);
  }
  void hold() { set(ArmMode::kHold); }
  void applyTorque(const Vector7d& torque_Nm) {
    set(ArmMode::kTorque);
    torque_Nm_ = torque_Nm;
  }
  void returnToRest() { set(ArmMode::kReturnToRest); }
  /// Forgets the command (and releases its trajectory).
  void clear() {
    pending_ = false;
    trajectory_.reset();
  }

  bool pending() const { return pending_; }
  ArmMode mode() const { return mode_; }
  const std::shared_ptr<const JointTrajectory>& trajectory() const { return trajectory_; }
  const Vector7d& torque_Nm() const { return torque_Nm_; }

 private:
  void set(ArmMode mode) {
    pending_ = true;
    mode_ = mode;
  }
  bool pending_ = false;
  ArmMode mode_ = ArmMode::kHold;
  std::shared_ptr<const JointTrajectory> trajectory_;
  Vector7d torque_Nm_ = Vector7d::Zero();
};

/// The check both arms make before they accept a trajectory: its configuration at `t_hit_s`
/// (at its end if t_hit_s is NaN), the planned hitting configuration, must be finite and inside
/// [q_min, q_max]. If it is not, `why` gets "planned hitting configuration at t = … s
/// rejected<by>:" and every joint outside (with its name if `joint_names` is given).
bool plannedHitInside(const JointTrajectory& trajectory, double t_hit_s,
                      const Vector7d& q_min, const Vector7d& q_max,
                      const std::vector<std::string>* joint_names, const char* by,
                      std::string* why);

/// The arm, simulated or real. Commands take effect at the next 500 Hz control tick.
class ArmInterface {
 public:
  virtual ~ArmInterface() = default;

  /// Track `trajectory` from the next tick on (computed torque). Its configuration at
  /// `t_hit_s` (at its end time if t_hit_s is NaN) is the planned hitting configuration: if
  /// that is outside the joint limits the command is rejected (StopReason::kPlannedJointLimit
  /// is recorded), the arm keeps doing what it did, and false is returned.
  /// @throws std::invalid_argument if `trajectory` is null.
  virtual bool commandTrajectory(std::shared_ptr<const JointTrajectory> trajectory,
                                 double t_hit_s) = 0;
  /// Hold the current position from the next tick on.
  virtual void commandHold() = 0;
  /// Apply these torques from the next tick on (still saturated per joint).
  /// Non-finite entries are refused (StopReason::kBadCommand) and the arm holds.
  virtual void commandTorque(const Eigen::Ref<const Vector7d>& torque_Nm) = 0;

  /// State at the last control tick (or at the end of the last integrated step).
  virtual ArmState state() const = 0;
  /// Every stop so far in this trial, oldest first.
  virtual const std::vector<StopRecord>& stops() const = 0;

  /// The last integrated step [t0, t1] in seconds. Before any step, t0 == t1.
  virtual double stepStart_s() const = 0;
  virtual double stepEnd_s() const = 0;
  /// Start of the window racketAt answers for: the last two steps, so a ball whose own step
  /// began before the arm's latest step can still evaluate the racket over it.
  virtual double racketWindowStart_s() const = 0;
  /// Racket centre, normal, velocity and angular velocity at `t_s` inside [racketWindowStart, t1] (C¹ in t:
  /// a cubic Hermite in joint space between each step's end states, then forward
  /// kinematics). For the ball's contact root function.
  /// @throws std::out_of_range if t_s is outside that window by more than 1 ns.
  virtual RacketState racketAt(double t_s) const = 0;
};

}  // namespace ttsim::arm
