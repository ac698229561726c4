// The host side of the link: the session handshake and the cyclic receive/send rules, used
// by the hw_bridge arm (bridge_arm.h). Blocking calls wait on the given Clock and transports,
// so the same code runs paced on sockets and stepped on a LockstepClock.
//
// Receive: drain the port, keep only the newest STATE of this session (highest seq), count
// stale, duplicate, wrong-session, corrupt, bad-version and bad-type datagrams. No STATE for
// degraded_after → DEGRADED (counted), for fault_after → FAULT: the commanding phase ends and
// a new HELLO is needed (hil_style.md A.10 "Host side").
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "engine/pacer.h"
#include "hw_bridge/shield.h"
#include "hw_bridge/transport.h"

namespace ttsim::hwb {

/// A session that cannot be set up or continued (refused, timed out, version mismatch).
class HostError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct HostConfig {
  TimeNs control_timeout_ns = 2 * kNsPerSecond;
  TimeNs degraded_after_ns = 10'000'000;   ///< 5 ticks without STATE
  TimeNs fault_after_ns = 50'000'000;      ///< 25 ticks without STATE
  TimeNs arm_timeout_ns = 3 * kNsPerSecond;
  std::string client = "ttsim hw_bridge";
};

/// One robot sample as the host received it.
struct RobotSample {
  std::int64_t tick = 0;         ///< robot tick (STATE seq)
  Vector7d q = Vector7d::Zero(), qd = Vector7d::Zero(), tau = Vector7d::Zero();
  Vector7d q_des = Vector7d::Zero();
  AgentMode mode = AGENT_IDLE;
  FaultCode fault = FAULT_NONE;
  std::uint32_t clamp_flags = 0;
  double cmd_success_rate = 0.0;
  std::uint32_t cmd_age_ticks = 0;         ///< ticks since the agent's last fresh CMD
  std::uint32_t applied_cmd_age_ticks = 0; ///< that CMD's age (tick - its reflected STATE)
  TimeNs recv_ns = 0;            ///< host clock
  TimeNs send_ns = 0;            ///< agent clock
  TimeNs rtt_ns = -1;            ///< from the echoed send time, if any
};

enum class WaitResult { kSample, kFault };

struct HostCounters {
  DropCounters drops;
  std::uint64_t states = 0, degraded = 0, faults = 0, cmds_sent = 0, heartbeats_sent = 0;
  std::uint64_t gaps = 0;        ///< STATE ticks skipped between accepted samples
  std::uint64_t max_gap = 0;
};

class HostSession {
 public:
  HostSession(Clock& clock, std::unique_ptr<StreamChannel> control, DatagramPort& udp,
              HostConfig config = {});
  ~HostSession();

  /// HELLO: version check, session id, limits. `udp_port` is where STATE should go.
  /// @throws HostError if refused, closed or timed out.
  HelloReply hello(std::uint16_t udp_port);
  /// Keep the link measured with heartbeats and ARM as soon as the agent allows it.
  /// @throws HostError on timeout (the last refusal's reason) or a closed channel.
  void arm();
  void hold();
  void resume();
  Status status();
  /// @throws HostError with the agent's reason if it refuses.
  void setLimits(const Limits& limits);
  void bye();
  /// Any request; throws HostError on timeout or a closed channel (not on ok = false).
  ControlReply request(ControlRequest r);

  /// Wait for the newest STATE with tick >= min_tick. kFault after fault_after without any
  /// STATE, or when the control channel closed.
  WaitResult waitState(std::int64_t min_tick, RobotSample& out);
  /// The last sample accepted.
  const RobotSample& last() const { return last_; }
  bool faulted() const { return faulted_; }
  std::string faultText() const { return fault_text_; }

  /// Send a CMD answering the last STATE (reflected seq, echo time filled in here).
  void sendCommand(const Segment& seg, AgentMode mode_expected, std::uint32_t expire_ticks = 0);
  void sendHeartbeat();

  const HostCounters& counters() const { return counters_; }
  const HelloReply& session() const { return hello_; }
  /// Filtered offset host clock − agent clock [ns] (EWMA over received STATEs, 1/64).
  double clockOffset_ns() const { return offset_ns_; }
  Clock& clock() { return clock_; }

 private:
  void fault(const std::string& why);
  bool drain();
  void header(Datagram& d, MsgType type);

  Clock& clock_;
  std::unique_ptr<StreamChannel> control_;
  std::string control_buf_;
  DatagramPort& udp_;
  HostConfig config_;
  HelloReply hello_;
  std::uint64_t next_id_ = 1;
  std::uint64_t seq_ = 0;
  bool have_state_ = false;
  RobotSample last_;
  std::uint64_t last_seq_ = 0;
  TimeNs last_state_send_ns_ = 0;
  TimeNs last_state_recv_ns_ = 0;
  TimeNs last_echo_ns_ = 0;
  bool faulted_ = false;
  std::string fault_text_;
  bool have_offset_ = false;
  double offset_ns_ = 0.0;
  HostCounters counters_;
};

}  // namespace ttsim::hwb
