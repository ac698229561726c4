#include "hw_bridge/host.h"

#include <algorithm>

#include "hw_bridge/wire.h"

namespace ttsim::hwb {
namespace {

void readVec(const google::protobuf::RepeatedField<double>& f, Vector7d& v) {
  if (f.size() != kDof) {
    v.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  for (int i = 0; i < kDof; ++i) v[i] = f.Get(i);
}

}  // namespace

HostSession::HostSession(Clock& clock, std::unique_ptr<StreamChannel> control, DatagramPort& udp,
                         HostConfig config)
    : clock_(clock), control_(std::move(control)), udp_(udp), config_(std::move(config)) {}

HostSession::~HostSession() = default;

ControlReply HostSession::request(ControlRequest r) {
  if (!control_) throw HostError("hw_bridge: no control channel");
  r.set_id(next_id_++);
  control_->send(frameControl(r));
  const TimeNs deadline = clock_.now() + config_.control_timeout_ns;
  std::string payload;
  for (;;) {
    const bool open = control_->poll(control_buf_);
    while (unframeControl(control_buf_, payload)) {
      ControlReply rep;
      if (rep.ParseFromString(payload) && rep.id() == r.id()) return rep;
    }
    if (!open) throw HostError("hw_bridge: the agent closed the control channel");
    if (clock_.now() >= deadline) {
      throw HostError("hw_bridge: no control reply within " +
                      std::to_string(config_.control_timeout_ns / 1'000'000) + " ms");
    }
    control_->wait(deadline);
  }
}

HelloReply HostSession::hello(std::uint16_t udp_port) {
  ControlRequest r;
  r.mutable_hello()->set_protocol_version(kProtocolVersion);
  r.mutable_hello()->set_client(config_.client);
  r.mutable_hello()->set_udp_port(udp_port);
  ControlReply rep = request(r);
  if (!rep.ok()) throw HostError("hw_bridge: HELLO refused: " + rep.error());
  if (rep.hello().protocol_version() != kProtocolVersion) {
    throw HostError("hw_bridge: agent speaks protocol " +
                    std::to_string(rep.hello().protocol_version()) + ", expected " +
                    std::to_string(kProtocolVersion));
  }
  hello_ = rep.hello();
  faulted_ = false;
  fault_text_.clear();
  have_state_ = false;
  last_seq_ = 0;
  last_state_recv_ns_ = clock_.now();
  return hello_;
}

void HostSession::arm() {
  const TimeNs deadline = clock_.now() + config_.arm_timeout_ns;
  std::string last_error = "no reply";
  // Heartbeats answer STATEs until the agent's start guard and link-quality window allow ARM.
  TimeNs next_try = clock_.now() +
                    static_cast<TimeNs>(hello_.start_guard_ticks()) * kNsPerSecond /
                        std::max<std::uint32_t>(hello_.rate_hz(), 1);
  while (clock_.now() < deadline) {
    RobotSample s;
    if (waitState(last_.tick + 1, s) == WaitResult::kFault) {
      throw HostError("hw_bridge: link lost while arming: " + fault_text_);
    }
    sendHeartbeat();
    if (clock_.now() < next_try) continue;
    ControlRequest r;
    r.mutable_arm();
    ControlReply rep = request(r);
    if (rep.ok()) return;
    last_error = rep.error();
    next_try = clock_.now() + 20'000'000;
  }
  throw HostError("hw_bridge: ARM not granted within " +
                  std::to_string(config_.arm_timeout_ns / 1'000'000) + " ms: " + last_error);
}

void HostSession::hold() {
  ControlRequest r;
  r.mutable_hold();
  ControlReply rep = request(r);
  if (!rep.ok()) throw HostError("hw_bridge: HOLD refused: " + rep.error());
}

void HostSession::resume() {
  ControlRequest r;
  r.mutable_resume();
  ControlReply rep = request(r);
  if (!rep.ok()) throw HostError("hw_bridge: RESUME refused: " + rep.error());
}

Status HostSession::status() {
  ControlRequest r;
  r.mutable_get_status();
  return request(r).status();
}

void HostSession::setLimits(const Limits& limits) {
  ControlRequest r;
  *r.mutable_set_limits() = limits;
  ControlReply rep = request(r);
  if (!rep.ok()) throw HostError("hw_bridge: SET_LIMITS refused: " + rep.error());
}

void HostSession::bye() {
  if (!control_) return;
  ControlRequest r;
  r.mutable_bye();
  try {
    request(r);
  } catch (const HostError&) {
  }
}

void HostSession::fault(const std::string& why) {
  if (!faulted_) ++counters_.faults;
  faulted_ = true;
  fault_text_ = why;
}

bool HostSession::drain() {
  std::string bytes;
  Datagram d;
  bool got = false;
  while (udp_.recv(bytes)) {
    const DecodeStatus st = decodeDatagram(bytes, d);
    if (st != DecodeStatus::kOk || d.header().type() != MSG_STATE) {
      countDrop(st == DecodeStatus::kOk ? DecodeStatus::kBadType : st, counters_.drops);
      continue;
    }
    if (d.header().session_id() != hello_.session_id()) {
      counters_.drops.set_bad_session(counters_.drops.bad_session() + 1);
      continue;
    }
    if (have_state_ && d.header().seq() <= last_seq_) {
      counters_.drops.set_stale(counters_.drops.stale() + 1);
      continue;
    }
    const TimeNs now = clock_.now();
    RobotSample s;
    s.tick = static_cast<std::int64_t>(d.header().seq());
    const State& st_msg = d.state();
    readVec(st_msg.q_rad(), s.q);
    readVec(st_msg.qd_radps(), s.qd);
    readVec(st_msg.tau_cmd_nm(), s.tau);
    readVec(st_msg.q_des_applied_rad(), s.q_des);
    s.mode = st_msg.mode();
    s.fault = st_msg.fault_code();
    s.clamp_flags = st_msg.clamp_flags();
    s.cmd_success_rate = st_msg.cmd_success_rate();
    s.cmd_age_ticks = st_msg.cmd_age_ticks();
    s.applied_cmd_age_ticks = st_msg.applied_cmd_age_ticks();
    s.recv_ns = now;
    s.send_ns = d.header().send_time_ns();
    // A round trip only when this STATE echoes a host datagram not echoed before (while the
    // host is silent the agent keeps echoing the last one).
    if (d.header().echo_time_ns() > 0 && d.header().echo_time_ns() != last_echo_ns_) {
      s.rtt_ns = now - d.header().echo_time_ns();
    }
    last_echo_ns_ = d.header().echo_time_ns();
    if (have_state_ && s.tick > last_.tick + 1) {
      const auto gap = static_cast<std::uint64_t>(s.tick - last_.tick - 1);
      counters_.gaps += gap;
      counters_.max_gap = std::max(counters_.max_gap, gap);
    }
    const double off = static_cast<double>(now - s.send_ns);
    offset_ns_ = have_offset_ ? offset_ns_ + (off - offset_ns_) / 64.0 : off;
    have_offset_ = true;
    last_ = s;
    last_seq_ = d.header().seq();
    last_state_send_ns_ = s.send_ns;
    last_state_recv_ns_ = now;
    have_state_ = true;
    ++counters_.states;
    got = true;
  }
  return got;
}

WaitResult HostSession::waitState(std::int64_t min_tick, RobotSample& out) {
  if (faulted_) return WaitResult::kFault;
  bool degraded = false;
  for (;;) {
    drain();
    if (have_state_ && last_.tick >= min_tick) {
      out = last_;
      return WaitResult::kSample;
    }
    if (control_) {
      const bool open = control_->poll(control_buf_);
      if (!open) {
        fault("the agent closed the control channel");
        return WaitResult::kFault;
      }
    }
    const TimeNs now = clock_.now();
    const TimeNs silent = now - last_state_recv_ns_;
    if (silent >= config_.fault_after_ns) {
      // The host itself may have been descheduled since the drain above: look once more
      // before calling the robot silent.
      if (drain() && last_.tick >= min_tick) {
        out = last_;
        return WaitResult::kSample;
      }
      if (have_state_ && clock_.now() - last_state_recv_ns_ < config_.fault_after_ns) continue;
      fault("no STATE for " + std::to_string(silent / 1'000'000) + " ms");
      return WaitResult::kFault;
    }
    if (!degraded && silent >= config_.degraded_after_ns) {
      degraded = true;
      ++counters_.degraded;
    }
    const TimeNs next = last_state_recv_ns_ + (degraded ? config_.fault_after_ns : config_.degraded_after_ns);
    udp_.wait(std::min(next, now + 1'000'000));
  }
}

void HostSession::header(Datagram& d, MsgType type) {
  Header* h = d.mutable_header();
  h->set_protocol_version(kProtocolVersion);
  h->set_type(type);
  h->set_session_id(hello_.session_id());
  h->set_seq(++seq_);
  h->set_ack_seq(last_seq_);
  h->set_send_time_ns(clock_.now());
  h->set_echo_time_ns(last_state_send_ns_);
}

void HostSession::sendCommand(const Segment& seg, AgentMode mode_expected, std::uint32_t expire_ticks) {
  Datagram d;
  header(d, MSG_CMD);
  Command* c = d.mutable_cmd();
  segmentToProto(seg, *c);
  c->set_reflected_state_seq(static_cast<std::uint64_t>(last_.tick));
  c->set_mode_expected(mode_expected);
  c->set_expire_ticks(expire_ticks);
  udp_.send(encodeDatagram(d));
  ++counters_.cmds_sent;
}

void HostSession::sendHeartbeat() {
  Datagram d;
  header(d, MSG_HEARTBEAT);
  udp_.send(encodeDatagram(d));
  ++counters_.heartbeats_sent;
}

}  // namespace ttsim::hwb
