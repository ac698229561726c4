// The hw_bridge arm: the real WAM (or wam_emulator) in place of the Simbody arm, as the same
// ttsim::ContinuousModel + arm::ArmInterface the world binds (models/world/world.h).
//
// Timing — the robot's ticks clock the link. Engine time 0 of a trial is robot tick b (the
// first STATE after the trial starts); engine tick k is robot tick b + k. advanceTo(frontier)
// blocks until the robot's STATE for the first tick at/after frontier has arrived (newest
// wins: if the robot skipped ticks the arm's time jumps with it), so the ball can ask
// racketAt over that step. At each 500 Hz control tick (Phase::kActuate) the bridge turns the
// current command into a short segment (n points, one tick apart, cubic Hermite), runs the
// host-side safety shield on it and sends it.
//
// Replay — every sample that entered the simulation is recorded into the trial record
// (proto::HilRecord: ticks, q, qd, torque, agent status, a link fault). `ttsim replay` hands
// the recorded record to prepareReplay() before the trial runs again, and the bridge then
// reads its samples instead of the network: the digest is reproduced bit for bit. Nothing
// wall-clock (RTT, jitter, drops) enters the record; those go to HilSessionStats.
//
// Episode rules (hil_style.md A.10 "Host side"): the agent leaving ACTIVE (HOLD, IDLE,
// FAULT) or the link failing (no STATE for fault_after, control channel closed) ends the
// trial at the next control tick with a recorded stop; the next trial resumes (RESUME, first
// command at the held posture) or opens a new session.
#pragma once

#include <functional>
#include <map>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "engine/pacer.h"
#include "engine/simulation.h"
#include "hw_bridge/host.h"
#include "log.pb.h"
#include "models/arm/arm_interface.h"
#include "models/arm/table_guard.h"

namespace ttsim::hwb {

/// Wall-clock figures of a live session (never part of a digest).
struct HilSessionStats {
  DurationStats arrival_jitter;   ///< |inter-arrival − period| of accepted STATEs
  DurationStats response;         ///< STATE received → its CMD sent
  DurationStats rtt;              ///< from the echoed send time
  std::uint64_t samples = 0;
  /// Host cycles: a CMD sent later than one period after its STATE. The robot rides these
  /// out on the previous segment (8 ticks); it sees a deadline only when the segment runs
  /// out (robot_extrapolated_ticks) or the ladder holds (robot_cmd_timeouts).
  std::uint64_t missed_deadlines = 0;
  std::uint64_t robot_extrapolated_ticks = 0;  ///< STATEs the agent extrapolated past a segment
  std::uint64_t robot_cmd_timeouts = 0;        ///< HOLDs for FAULT_CMD_TIMEOUT
  std::uint32_t max_cmd_age_ticks = 0;         ///< longest the agent rode one CMD (ACTIVE)
  /// Wall time of the engine's handlers per component ("player delivery", ...), from
  /// Simulation::setHandlerTimer: what runs between a STATE and its CMD.
  std::map<std::string, DurationStats> handlers;
  std::map<std::string, std::uint64_t> handlers_over_period;
  /// Add one handler's wall time (keyed "component kind").
  void addHandler(const std::string& key, TimeNs wall_ns, TimeNs period_ns);
  std::uint64_t skipped_ticks = 0;     ///< robot ticks with no STATE before the next one
  std::uint64_t episode_stops = 0;
  std::uint64_t link_faults = 0;
  std::uint64_t sessions = 0;
  double min_cmd_success_rate = 1.0;
  HostCounters host;
  std::vector<std::string> stop_texts;  ///< the first 10 episode stops, for the report
  std::string str() const;   ///< one human-readable block
  std::string json() const;  ///< the same as a JSON object
};

/// A link to the robot: a live session, or the recorded samples of a trial.
class RobotLink {
 public:
  virtual ~RobotLink() = default;
  /// Make the robot ready for a trial (HELLO/ARM or RESUME as needed) and return its first
  /// sample. @throws HostError if no session can be set up.
  virtual RobotSample begin() = 0;
  virtual WaitResult next(std::int64_t min_tick, RobotSample& out) = 0;
  virtual void send(const Segment& seg, AgentMode mode_expected) = 0;
  virtual std::string faultText() const = 0;
  virtual std::uint32_t sessionId() const = 0;
};

/// Opens live links (sockets, or memory transports in tests).
using LinkFactory = std::function<std::unique_ptr<RobotLink>()>;

/// A live link over a HostSession: owns the session and reconnects when it is lost.
class LiveLink final : public RobotLink {
 public:
  /// `open` makes a new session (new transports) each time the previous one failed.
  LiveLink(std::function<std::unique_ptr<HostSession>()> open, HilSessionStats* stats);
  RobotSample begin() override;
  WaitResult next(std::int64_t min_tick, RobotSample& out) override;
  void send(const Segment& seg, AgentMode mode_expected) override;
  std::string faultText() const override;
  std::uint32_t sessionId() const override;
  HostSession* session() { return session_.get(); }

 private:
  std::function<std::unique_ptr<HostSession>()> open_;
  std::unique_ptr<HostSession> session_;
  HilSessionStats* stats_;
  TimeNs last_recv_ns_ = -1;
  std::int64_t last_tick_ = 0;
  AgentMode last_mode_ = AGENT_IDLE;
};

/// Sockets to a wam_emulator (or the WAM's agent) at host:control_port.
/// After each HELLO, `tighten` (if given) is sent as SET_LIMITS.
LinkFactory socketLinkFactory(const std::string& agent_host, std::uint16_t control_port,
                              const std::string& bind_host, HostConfig host_config,
                              HilSessionStats* stats, const Limits* tighten = nullptr);

struct BridgeArmConfig {
  proto::ArmParams params;
  ShieldConfig shield;
  /// Limits the host enforces (and asks the agent to tighten to); default: the params'.
  JointLimits limits;
  bool tighten_agent_limits = false;
  std::uint32_t segment_points = 8;   ///< points per CMD, one tick apart
  std::string command_topic = "arm/command";
};

class BridgeArm final : public ContinuousModel, public arm::ArmInterface {
 public:
  /// @throws arm::ArmParamsError on bad params, std::invalid_argument on bad options.
  BridgeArm(std::string name, BridgeArmConfig config, LinkFactory live,
            std::shared_ptr<HilSessionStats> stats);
  ~BridgeArm() override;

  // --- ContinuousModel ---
  void declare(Wiring& wiring) override;
  void onTrialStart(EngineContext& ctx) override;
  void onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) override;
  Advance advanceTo(TimeNs frontier_ns) override;
  void hashState(Sha256& h) const override;
  void prepareReplay(const proto::TrialRecord& recorded) override;

  // --- ArmInterface ---
  bool commandTrajectory(std::shared_ptr<const arm::JointTrajectory> trajectory,
                         double t_hit_s = std::numeric_limits<double>::quiet_NaN()) override;
  void commandHold() override;
  void commandTorque(const Eigen::Ref<const Vector7d>& torque_Nm) override;
  arm::ArmState state() const override;
  const std::vector<arm::StopRecord>& stops() const override { return stops_; }
  double stepStart_s() const override { return nsToSeconds(t0_ns_); }
  double stepEnd_s() const override { return nsToSeconds(t1_ns_); }
  double racketWindowStart_s() const override { return nsToSeconds(tp_ns_); }
  arm::RacketState racketAt(double t_s) const override;

  /// Racket centre, normal and velocity at (q, qd) from the DH chain (no Simbody).
  arm::RacketState racketState(const Vector7d& q, const Vector7d& qd) const;
  const HilSessionStats& stats() const { return *stats_; }
  /// Engine ticks of this trial at which a segment was sent (live) or would have been.
  std::uint64_t commandsThisTrial() const { return commands_; }
  bool replaying() const { return replay_ != nullptr; }
  const proto::HilRecord& record() const { return rec_; }

 private:
  void controlTick(EngineContext& ctx);
  void takeSample(const RobotSample& s);
  void buildSegment(Segment& seg);
  void stop(arm::StopReason reason, const std::string& text);

  BridgeArmConfig config_;
  LinkFactory live_factory_;
  std::shared_ptr<HilSessionStats> stats_;
  std::unique_ptr<RobotLink> live_;
  std::unique_ptr<RobotLink> replay_;
  RobotLink* link_ = nullptr;
  SafetyShield shield_;
  arm::DhChain chain_;
  PeriodicGrid grid_;
  Vector7d q_rest_;
  Eigen::Vector3d p_7R_, n_7R_;

  // Per trial.
  proto::HilRecord rec_;
  std::int64_t base_tick_ = 0;
  TimeNs t_ns_ = 0;
  std::int64_t k_ = 0;
  bool link_dead_ = false;
  bool end_requested_ = false;
  RobotSample last_;
  AgentMode expected_ = AGENT_ARMED;
  arm::ArmMode mode_ = arm::ArmMode::kHold;
  std::uint32_t faults_ = arm::kFaultNone;
  Vector7d hold_q_ = Vector7d::Zero();
  Vector7d torque_cmd_ = Vector7d::Zero();
  std::shared_ptr<const arm::JointTrajectory> trajectory_;
  arm::PendingCommand pending_;  // applied at the next tick
  TimeNs tp_ns_ = 0, t0_ns_ = 0, t1_ns_ = 0;
  Vector7d qp_ = Vector7d::Zero(), qdp_ = Vector7d::Zero(), q0_ = Vector7d::Zero(),
           qd0_ = Vector7d::Zero(), q1_ = Vector7d::Zero(), qd1_ = Vector7d::Zero();
  bool have_prev_point_ = false;
  Vector7d prev_point_ = Vector7d::Zero();  // point 0 of the last segment sent
  std::int64_t prev_point_tick_ = 0;
  std::vector<arm::StopRecord> stops_;
  std::uint64_t commands_ = 0, host_clamps_ = 0, host_rejects_ = 0, skipped_control_ = 0;
  double max_limit_excess_rad_ = -std::numeric_limits<double>::infinity();
};

}  // namespace ttsim::hwb
