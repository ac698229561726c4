// The robot side of the bridge: what would run beside libbarrett in the WAM's 500 Hz loop
// (hil_style.md A.10), and what wam_emulator runs over a plant. One call to tick() is one
// robot tick; it never blocks, so the same object runs paced by a real-time loop or stepped
// by a LockstepClock in tests.
//
// Per tick k:
//   1. control plane: HELLO, ARM, HOLD, RESUME, SET_LIMITS (tighten only), GET_STATUS,
//      FAULT_RESET, BYE; a closed channel holds the arm and starts the idle timer;
//   2. drain the datagram port, keep the newest valid datagram of this session (seq above
//      the last accepted); count stale, wrong-session, corrupt, bad-version, bad-type;
//   3. a fresh CMD passes the start guard, the mode, age and shield checks, or is rejected
//      (non-finite, position beyond the clamp tolerance, velocity → HOLD);
//   4. timeout ladder: inside the segment track it; past its end extrapolate with a
//      decaying velocity; more than hold_after_ticks without a fresh CMD → HOLD at the
//      measured posture; HOLD (or ARMED) without an accepted CMD for idle_after_ticks → IDLE
//      (the session ends; a new HELLO is needed);
//   5. send STATE(k): measured q, qd, torque, the desired actually applied, mode, counters;
//   6. the plant applies the desired state and runs one period.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hw_bridge/shield.h"
#include "hw_bridge/transport.h"

namespace ttsim::hwb {

/// What the agent drives: the real arm, the Simbody WAM, or a mirror.
class AgentPlant {
 public:
  virtual ~AgentPlant() = default;
  virtual std::string name() const = 0;
  virtual Vector7d q() const = 0;
  virtual Vector7d qd() const = 0;
  virtual Vector7d torque() const = 0;
  /// Track the desired state (position, velocity, and the acceleration the plant's
  /// feed-forward needs to follow it) with `tau_ff` added (PD + feed-forward + gravity).
  virtual void track(const Vector7d& q_des, const Vector7d& qd_des, const Vector7d& qdd_des,
                     const Vector7d& tau_ff) = 0;
  /// Hold `q_hold` at zero velocity.
  virtual void hold(const Vector7d& q_hold) = 0;
  /// Apply `tau` (saturated by the plant).
  virtual void torque(const Vector7d& tau) = 0;
  /// One control period.
  virtual void step() = 0;
};

/// state = command (ros2_control GenericSystem): for protocol tests.
class MirrorPlant final : public AgentPlant {
 public:
  explicit MirrorPlant(const Vector7d& q0) : q_(q0), target_(q0) {}
  std::string name() const override { return "mirror"; }
  Vector7d q() const override { return q_; }
  Vector7d qd() const override { return qd_; }
  Vector7d torque() const override { return tau_; }
  void track(const Vector7d& q_des, const Vector7d& qd_des, const Vector7d&,
             const Vector7d& tau_ff) override {
    target_ = q_des;
    target_qd_ = qd_des;
    tau_ = tau_ff;
  }
  void hold(const Vector7d& q_hold) override {
    target_ = q_hold;
    target_qd_.setZero();
    tau_.setZero();
  }
  void torque(const Vector7d& tau) override {
    target_ = q_;
    target_qd_.setZero();
    tau_ = tau;
  }
  void step() override {
    q_ = target_;
    qd_ = target_qd_;
  }

 private:
  Vector7d q_, qd_ = Vector7d::Zero(), tau_ = Vector7d::Zero();
  Vector7d target_, target_qd_ = Vector7d::Zero();
};

struct AgentConfig {
  std::uint32_t rate_hz = 500;
  std::uint32_t hold_after_ticks = 10;       ///< 20 ms without a fresh CMD → HOLD
  std::uint32_t idle_after_ticks = 250;      ///< 500 ms in HOLD → IDLE
  std::uint32_t start_guard_ticks = 125;     ///< no ARM within 250 ms of HELLO
  std::uint32_t max_cmd_age_ticks = 10;      ///< CMD computed from a STATE older than this: stale
  std::uint32_t quality_window_ticks = 100;  ///< link quality over the last 200 ms
  double arm_quality = 0.99;                 ///< ARM needs this link quality
  double resume_tolerance_rad = 0.02;        ///< first CMD after ARM/RESUME within this of q_ref
  double extrapolation_decay = 0.8;          ///< velocity factor per tick past a segment's end
  JointLimits limits;
  ShieldConfig shield;
  std::uint32_t session_seed = 1;            ///< session ids are derived from it and a counter
};

/// One mode change, with the tick it happened at.
struct AgentTransition {
  std::int64_t tick;
  AgentMode from, to;
  FaultCode fault;
};

class WamAgent {
 public:
  /// @throws std::invalid_argument on a zero rate or thresholds.
  WamAgent(AgentConfig config, AgentPlant& plant, DatagramPort& udp);

  /// A host connected on the control plane (replaces any previous channel).
  void attachControl(std::unique_ptr<StreamChannel> channel);
  /// Called at HELLO with the host's UDP port, so the emulator can connect its socket.
  std::function<void(std::uint16_t host_udp_port)> on_hello;
  /// The port the agent's UDP socket listens on (reported in HelloReply).
  std::uint16_t udp_port = 0;

  /// One robot tick at `now_ns` (the agent's monotonic clock).
  void tick(TimeNs now_ns);

  AgentMode mode() const { return mode_; }
  FaultCode fault() const { return fault_; }
  std::int64_t robotTick() const { return k_; }
  std::uint32_t sessionId() const { return session_id_; }
  Status status() const;
  const std::vector<AgentTransition>& transitions() const { return transitions_; }
  const Vector7d& heldQ() const { return q_held_; }
  const Vector7d& desiredQ() const { return q_des_; }
  const Vector7d& desiredQd() const { return qd_des_; }
  const Vector7d& desiredQdd() const { return qdd_des_; }
  double cmdSuccessRate() const;
  double linkQuality() const;
  const AgentConfig& config() const { return config_; }
  /// Loop statistics the real-time driver reports into STATE.
  void setLoopStats(std::uint32_t max_cycle_us, std::uint32_t missed) {
    loop_max_cycle_us_ = max_cycle_us;
    loop_missed_ = missed;
  }

 private:
  void setMode(AgentMode m, FaultCode f);
  void enterHold(FaultCode why);
  void endSession(FaultCode why);
  void handleControl();
  ControlReply handle(const ControlRequest& r);
  void drainDatagrams(bool& fresh_cmd, bool& fresh_any);
  void acceptCommand(const Datagram& d);
  void computeDesired();
  /// One tick of a controlled stop: the desired velocity ramps to zero at qdd_max.
  void brakeStep(double dt);
  void sendState(TimeNs now_ns);

  AgentConfig config_;
  AgentPlant& plant_;
  DatagramPort& udp_;
  SafetyShield shield_;
  std::unique_ptr<StreamChannel> control_;
  std::string control_buf_;
  bool control_open_ = false;

  std::int64_t k_ = 0;
  TimeNs now_ = 0;
  AgentMode mode_ = AGENT_IDLE;
  FaultCode fault_ = FAULT_NONE;
  std::uint32_t session_id_ = 0, session_counter_ = 0;
  std::int64_t session_start_tick_ = 0;
  std::int64_t active_since_tick_ = 0;     // the cmd success rate counts ACTIVE ticks only
  std::int64_t hold_since_tick_ = 0;        // entering HOLD/ARMED
  bool orphaned_ = false;                    // the control channel closed during the session
  std::int64_t orphan_tick_ = 0;

  // Cyclic input.
  std::uint64_t last_host_seq_ = 0;
  TimeNs last_host_send_ns_ = 0;
  std::uint64_t state_seq_ = 0;
  bool have_segment_ = false;
  Segment segment_;
  std::uint64_t last_cmd_seq_applied_ = 0;
  std::uint32_t applied_cmd_age_ = 0;
  std::int64_t last_fresh_cmd_tick_ = 0;
  std::uint32_t expire_ticks_ = 0;
  Vector7d q_ref_ = Vector7d::Zero();       // first-CMD reference after ARM/RESUME
  std::int64_t q_ref_tick_ = 0;

  // Output of this tick.
  Vector7d q_des_ = Vector7d::Zero(), qd_des_ = Vector7d::Zero(), qdd_des_ = Vector7d::Zero(),
           tau_ff_ = Vector7d::Zero();
  Vector7d q_held_ = Vector7d::Zero();
  Vector7d q_des_prev_ = Vector7d::Zero(), qd_des_prev_ = Vector7d::Zero();
  std::int64_t q_des_prev_tick_ = 0;
  bool have_prev_ = false;
  std::uint32_t clamp_flags_ = 0;
  // A hold entered while the desired state moves is a controlled stop: from (q_des, qd_des)
  // the velocity ramps to zero at qdd_max, then the arm holds where that lands (q_held_).
  // Holding a moving arm at its measured posture would ask the servo for an instant stop:
  // it overshoots, and the lightly damped wrist is thrown past its limits.
  bool braking_ = false;
  bool segment_clamped_ = false;  // the shield clamped a point of segment_: no feed-forward

  // Counters.
  DropCounters drops_;
  std::vector<std::uint8_t> cmd_ring_, link_ring_;
  std::uint64_t states_sent_ = 0, cmds_applied_ = 0, nonfinite_ = 0, hold_entries_ = 0,
                extrapolated_ = 0, clamp_events_ = 0;
  std::uint32_t loop_max_cycle_us_ = 0, loop_missed_ = 0;
  std::vector<AgentTransition> transitions_;
};

}  // namespace ttsim::hwb
