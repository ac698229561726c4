#include "hw_bridge/agent.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hw_bridge/wire.h"

namespace ttsim::hwb {
namespace {

void addVec(google::protobuf::RepeatedField<double>* f, const Vector7d& v) {
  for (int i = 0; i < kDof; ++i) f->Add(v[i]);
}

double ringMean(const std::vector<std::uint8_t>& ring, std::int64_t filled) {
  const auto n = static_cast<std::int64_t>(ring.size());
  const std::int64_t m = std::min(filled, n);
  if (m <= 0) return 0.0;
  std::int64_t s = 0;
  for (std::int64_t i = 0; i < m; ++i) s += ring[static_cast<std::size_t>(i)];
  return static_cast<double>(s) / static_cast<double>(m);
}

}  // namespace

WamAgent::WamAgent(AgentConfig config, AgentPlant& plant, DatagramPort& udp)
    : config_(std::move(config)), plant_(plant), udp_(udp),
      shield_(config_.limits, config_.shield),
      cmd_ring_(100, 0), link_ring_(std::max<std::uint32_t>(config_.quality_window_ticks, 1), 0) {
  if (config_.rate_hz == 0 || config_.hold_after_ticks == 0 || config_.idle_after_ticks == 0) {
    throw std::invalid_argument("WamAgent: rate and ladder thresholds must be positive");
  }
  q_des_ = q_held_ = shield_.intoWindow(plant_.q());
}

void WamAgent::attachControl(std::unique_ptr<StreamChannel> channel) {
  if (control_) control_->close();
  control_ = std::move(channel);
  control_buf_.clear();
  control_open_ = control_ != nullptr;
}

void WamAgent::setMode(AgentMode m, FaultCode f) {
  if (m == mode_ && f == fault_) return;
  transitions_.push_back({k_, mode_, m, f});
  mode_ = m;
  fault_ = f;
}

void WamAgent::enterHold(FaultCode why) {
  if (mode_ == AGENT_HOLD) return;
  if (mode_ == AGENT_IDLE || mode_ == AGENT_FAULT) return;
  ++hold_entries_;
  q_held_ = shield_.intoWindow(plant_.q());
  if (mode_ == AGENT_ACTIVE && have_prev_ && !segment_.torque_mode &&
      qd_des_.cwiseAbs().maxCoeff() > 0.0) {
    // A controlled stop from the current desired state; q_held_ is where it will land.
    braking_ = true;
    Vector7d q_stop = q_des_;
    for (int i = 0; i < kDof; ++i) {
      const double a = shield_.limits().qdd_max_radps2[i];
      if (std::isfinite(a)) q_stop[i] += qd_des_[i] * std::abs(qd_des_[i]) / (2 * a);
    }
    q_held_ = shield_.intoWindow(q_stop);
  }
  hold_since_tick_ = k_;
  have_segment_ = false;
  setMode(AGENT_HOLD, why);
}

void WamAgent::endSession(FaultCode why) {
  if (!braking_) q_held_ = shield_.intoWindow(plant_.q());
  session_id_ = 0;
  have_segment_ = false;
  orphaned_ = false;
  setMode(AGENT_IDLE, why);
}

double WamAgent::cmdSuccessRate() const {
  return mode_ == AGENT_ACTIVE ? ringMean(cmd_ring_, k_ - active_since_tick_ + 1) : 0.0;
}
double WamAgent::linkQuality() const { return ringMean(link_ring_, k_ - session_start_tick_); }

Status WamAgent::status() const {
  Status s;
  s.set_mode(mode_);
  s.set_fault_code(fault_);
  s.set_robot_tick(k_);
  *s.mutable_drops() = drops_;
  s.set_link_quality(linkQuality());
  *s.mutable_limits() = shield_.limits().toProto();
  s.set_hold_entries(hold_entries_);
  s.set_states_sent(states_sent_);
  s.set_cmds_applied(cmds_applied_);
  s.set_nonfinite_rejects(nonfinite_);
  s.set_extrapolated_ticks(extrapolated_);
  s.set_clamp_events(clamp_events_);
  return s;
}

// ---------------------------------------------------------------- control plane
ControlReply WamAgent::handle(const ControlRequest& r) {
  ControlReply rep;
  rep.set_id(r.id());
  auto fail = [&](const std::string& e) {
    rep.set_ok(false);
    rep.set_error(e);
    return rep;
  };
  rep.set_ok(true);
  switch (r.req_case()) {
    case ControlRequest::kHello: {
      if (r.hello().protocol_version() != kProtocolVersion) {
        return fail("protocol version " + std::to_string(r.hello().protocol_version()) +
                    ": this agent speaks " + std::to_string(kProtocolVersion));
      }
      if (mode_ == AGENT_FAULT) return fail("agent in FAULT: send FAULT_RESET first");
      // A new session: ids from a seed and a counter (never 0), so a stale host is dropped.
      ++session_counter_;
      std::uint32_t id = (config_.session_seed * 2654435761u) ^ (session_counter_ * 40503u);
      if (id == 0 || id == session_id_) id += 1;
      session_id_ = id;
      session_start_tick_ = k_;
      orphaned_ = false;
      have_segment_ = false;
      last_host_seq_ = 0;
      std::fill(link_ring_.begin(), link_ring_.end(), 0);
      std::fill(cmd_ring_.begin(), cmd_ring_.end(), 0);
      q_held_ = shield_.intoWindow(plant_.q());
      hold_since_tick_ = k_;
      setMode(AGENT_CONNECTED, FAULT_NONE);
      if (on_hello) on_hello(static_cast<std::uint16_t>(r.hello().udp_port()));
      HelloReply* h = rep.mutable_hello();
      h->set_ok(true);
      h->set_protocol_version(kProtocolVersion);
      h->set_session_id(session_id_);
      h->set_udp_port(udp_port);
      h->set_robot_tick(k_);
      *h->mutable_limits() = shield_.limits().toProto();
      h->set_rate_hz(config_.rate_hz);
      h->set_plant(plant_.name());
      h->set_hold_after_ticks(config_.hold_after_ticks);
      h->set_idle_after_ticks(config_.idle_after_ticks);
      h->set_start_guard_ticks(config_.start_guard_ticks);
      h->set_dq_filter(plant_.name() == "mirror" ? "commanded qd" : "exact (simulated)");
      return rep;
    }
    case ControlRequest::kArm: {
      if (mode_ != AGENT_CONNECTED) {
        return fail(std::string("ARM in mode ") + AgentMode_Name(mode_) + ": expected CONNECTED");
      }
      if (k_ - session_start_tick_ < config_.start_guard_ticks) {
        return fail("start guard: ARM " + std::to_string(k_ - session_start_tick_) +
                    " ticks after HELLO, expected >= " + std::to_string(config_.start_guard_ticks));
      }
      if (k_ - session_start_tick_ < static_cast<std::int64_t>(link_ring_.size()) ||
          linkQuality() < config_.arm_quality) {
        return fail("link quality " + std::to_string(linkQuality()) + " below " +
                    std::to_string(config_.arm_quality));
      }
      q_ref_ = shield_.intoWindow(plant_.q());
      q_ref_tick_ = k_;
      hold_since_tick_ = k_;
      q_held_ = q_ref_;
      setMode(AGENT_ARMED, FAULT_NONE);
      return rep;
    }
    case ControlRequest::kHold:
      if (mode_ != AGENT_ACTIVE && mode_ != AGENT_ARMED) {
        return fail(std::string("HOLD in mode ") + AgentMode_Name(mode_));
      }
      if (mode_ == AGENT_ARMED) {
        setMode(AGENT_HOLD, FAULT_HOST_REQUEST);
      } else {
        enterHold(FAULT_HOST_REQUEST);
      }
      return rep;
    case ControlRequest::kResume:
      if (mode_ != AGENT_HOLD) return fail(std::string("RESUME in mode ") + AgentMode_Name(mode_));
      q_ref_ = q_held_;
      q_ref_tick_ = k_;
      setMode(AGENT_ARMED, FAULT_NONE);
      return rep;
    case ControlRequest::kSetLimits: {
      std::string err;
      if (!shield_.mutableLimits().tighten(r.set_limits(), err)) return fail(err);
      *rep.mutable_status() = status();
      return rep;
    }
    case ControlRequest::kGetStatus:
      *rep.mutable_status() = status();
      return rep;
    case ControlRequest::kFaultReset:
      if (mode_ != AGENT_FAULT) return fail("FAULT_RESET: not in FAULT");
      q_held_ = shield_.intoWindow(plant_.q());
      hold_since_tick_ = k_;
      setMode(session_id_ ? AGENT_HOLD : AGENT_IDLE, FAULT_NONE);
      return rep;
    case ControlRequest::kBye:
      endSession(FAULT_NONE);
      return rep;
    default:
      return fail("empty control request");
  }
}

void WamAgent::handleControl() {
  if (!control_) return;
  const bool open = control_->poll(control_buf_);
  std::string payload;
  try {
    while (unframeControl(control_buf_, payload)) {
      ControlRequest r;
      ControlReply rep;
      if (!r.ParseFromString(payload)) {
        rep.set_ok(false);
        rep.set_error("unparsable control request");
      } else {
        rep = handle(r);
      }
      control_->send(frameControl(rep));
    }
  } catch (const std::exception&) {
    control_->close();  // an oversized frame: the peer does not speak this protocol
  }
  if (!open && control_open_) {
    // The host is gone (libfranka tcpThrowIfConnectionClosed): hold, then idle.
    control_open_ = false;
    if (session_id_ != 0) {
      orphaned_ = true;
      orphan_tick_ = k_;
      if (mode_ == AGENT_ACTIVE || mode_ == AGENT_ARMED) enterHold(FAULT_CONTROL_CLOSED);
    }
  }
}

// ---------------------------------------------------------------- cyclic input
void WamAgent::drainDatagrams(bool& fresh_cmd, bool& fresh_any) {
  std::string bytes;
  Datagram d, best;
  bool have_best = false;
  while (udp_.recv(bytes)) {
    const DecodeStatus st = decodeDatagram(bytes, d);
    if (st != DecodeStatus::kOk || d.header().type() == MSG_STATE) {
      countDrop(st == DecodeStatus::kOk ? DecodeStatus::kBadType : st, drops_);
      continue;
    }
    if (session_id_ == 0 || d.header().session_id() != session_id_) {
      drops_.set_bad_session(drops_.bad_session() + 1);
      continue;
    }
    const std::uint64_t newest = have_best ? best.header().seq() : last_host_seq_;
    if (d.header().seq() <= newest) {
      drops_.set_stale(drops_.stale() + 1);
      continue;
    }
    if (have_best) drops_.set_stale(drops_.stale() + 1);  // superseded in this drain
    best.Swap(&d);
    have_best = true;
  }
  if (!have_best) return;
  last_host_seq_ = best.header().seq();
  last_host_send_ns_ = best.header().send_time_ns();
  fresh_any = true;
  if (best.header().type() == MSG_CMD) {
    const std::uint64_t before = cmds_applied_;
    acceptCommand(best);
    fresh_cmd = cmds_applied_ > before;
  }
}

void WamAgent::acceptCommand(const Datagram& d) {
  const Command& c = d.cmd();
  auto reject = [&](bool hold, FaultCode why) {
    drops_.set_rejected(drops_.rejected() + 1);
    if (hold) enterHold(why);
  };
  // Start guard: commands before ARM (or before the guard elapsed) are a stale or confused
  // controller (drake --start_command_guard): fault.
  if (mode_ == AGENT_CONNECTED) {
    drops_.set_rejected(drops_.rejected() + 1);
    q_held_ = shield_.intoWindow(plant_.q());
    setMode(AGENT_FAULT, FAULT_START_GUARD);
    return;
  }
  if (mode_ != AGENT_ARMED && mode_ != AGENT_ACTIVE) return reject(false, FAULT_NONE);
  if (c.mode_expected() != mode_) return reject(false, FAULT_NONE);
  Segment seg;
  std::string err;
  if (!segmentFromProto(c, seg, err)) return reject(true, FAULT_CMD_REJECTED);
  const ShieldResult sr = shield_.checkSegment(seg);
  if (!sr.ok) {
    if (sr.nonfinite) ++nonfinite_;
    return reject(true, FAULT_CMD_REJECTED);
  }
  // Age: a command computed from an old STATE is stale; so is a segment already over.
  const std::int64_t age = k_ - static_cast<std::int64_t>(c.reflected_state_seq());
  if (age < 0 || age > static_cast<std::int64_t>(config_.max_cmd_age_ticks) ||
      (seg.n > 1 && seg.endTick() < k_)) {
    return reject(false, FAULT_NONE);
  }
  const double dt = 1.0 / config_.rate_hz;
  Vector7d q_now, qd_now;
  seg.evaluate(k_, dt, q_now, qd_now);
  if (mode_ == AGENT_ARMED) {
    // Leaving ARMED (after ARM or RESUME) only with a command that starts where the arm is.
    if (!seg.torque_mode && !((q_now - q_ref_).cwiseAbs().maxCoeff() <= config_.resume_tolerance_rad)) {
      return reject(false, FAULT_NONE);
    }
    have_prev_ = false;
    active_since_tick_ = k_;
    std::fill(cmd_ring_.begin(), cmd_ring_.end(), 0);
    setMode(AGENT_ACTIVE, FAULT_NONE);
  }
  if (sr.clamp_flags) ++clamp_events_;
  segment_clamped_ = (sr.clamp_flags & CLAMP_POSITION) != 0;
  braking_ = false;
  clamp_flags_ |= sr.clamp_flags;
  segment_ = seg;
  have_segment_ = true;
  last_cmd_seq_applied_ = d.header().seq();
  applied_cmd_age_ = static_cast<std::uint32_t>(age);
  last_fresh_cmd_tick_ = k_;
  expire_ticks_ = c.expire_ticks() ? std::min(c.expire_ticks(), config_.hold_after_ticks)
                                   : config_.hold_after_ticks;
  ++cmds_applied_;
}

// ---------------------------------------------------------------- the ladder
void WamAgent::computeDesired() {
  const double dt = 1.0 / config_.rate_hz;
  tau_ff_.setZero();
  if (mode_ == AGENT_ACTIVE) {
    if (k_ - last_fresh_cmd_tick_ > static_cast<std::int64_t>(expire_ticks_)) {
      enterHold(FAULT_CMD_TIMEOUT);
    } else if (have_segment_) {
      Vector7d q, qd, qdd;
      if (segment_.evaluate(k_, dt, q, qd, qdd)) {
        q_des_ = q;
        qd_des_ = qd;
        // Clamped points no longer match their velocities: no acceleration from them.
        if (segment_clamped_) qdd.setZero();
        // The segment's acceleration is the plant's feed-forward (without it a stiff,
        // lightly damped joint servo lags the reference and then overshoots it).
        qdd_des_ = qdd.cwiseMax(-shield_.limits().qdd_max_radps2).cwiseMin(shield_.limits().qdd_max_radps2);
      } else {
        // Past the segment: constant velocity decaying to zero (FCI's model of a lost packet).
        const Vector7d base_q = have_prev_ ? q_des_ : q;
        qd_des_ = (have_prev_ ? qd_des_ : qd) * config_.extrapolation_decay;
        q_des_ = base_q + qd_des_ * dt;
        qdd_des_.setZero();
        clamp_flags_ |= CLAMP_EXTRAPOLATED;
        ++extrapolated_;
      }
      tau_ff_ = segment_.tau_ff;
      std::string reason;
      if (!segment_.torque_mode) {
        // A step is an error only if it is far from both the previous reference and the
        // measured posture (a move to where the arm is, e.g. a hold, is always allowed).
        const bool step_ok =
            (have_prev_ && shield_.stepOk(q_des_prev_, q_des_, k_ - q_des_prev_tick_, nullptr)) ||
            shield_.stepOk(plant_.q(), q_des_, 1, &reason);
        if (have_prev_) shield_.brakeBeforeEdges(q_des_prev_, q_des_, qd_des_, qdd_des_, clamp_flags_);
        const Vector7d q_unclamped = q_des_;
        if (!shield_.clampState(q_des_, qd_des_, clamp_flags_, &reason) || !step_ok) {
          drops_.set_rejected(drops_.rejected() + 1);
          if (have_prev_) {  // the stop starts from the last accepted desired state
            q_des_ = q_des_prev_;
            qd_des_ = qd_des_prev_;
          }
          enterHold(FAULT_CMD_REJECTED);
        }
        for (int i = 0; i < kDof; ++i) {
          if (q_des_[i] != q_unclamped[i]) qdd_des_[i] = 0.0;
        }
      }
    }
  }
  if (mode_ == AGENT_HOLD || mode_ == AGENT_ARMED) {
    if (k_ - hold_since_tick_ > static_cast<std::int64_t>(config_.idle_after_ticks)) {
      endSession(FAULT_HOLD_EXPIRED);
    }
  }
  if (orphaned_ && session_id_ != 0 &&
      k_ - orphan_tick_ > static_cast<std::int64_t>(config_.idle_after_ticks)) {
    endSession(FAULT_CONTROL_CLOSED);
  }
  if (mode_ != AGENT_ACTIVE && braking_) {
    brakeStep(dt);
    tau_ff_.setZero();
    have_prev_ = false;
  } else if (mode_ != AGENT_ACTIVE) {
    q_des_ = (mode_ == AGENT_ARMED) ? q_ref_ : q_held_;
    qd_des_.setZero();
    qdd_des_.setZero();
    tau_ff_.setZero();
    have_prev_ = false;
  } else {
    q_des_prev_ = q_des_;
    qd_des_prev_ = qd_des_;
    q_des_prev_tick_ = k_;
    have_prev_ = true;
  }
}

void WamAgent::brakeStep(double dt) {
  bool moving = false;
  for (int i = 0; i < kDof; ++i) {
    const double a = shield_.limits().qdd_max_radps2[i];
    const double v = qd_des_[i];
    const double dv = std::isfinite(a) ? std::min(std::abs(v), a * dt) : std::abs(v);
    const double v_next = v - std::copysign(dv, v);
    qdd_des_[i] = (v_next - v) / dt;
    q_des_[i] += 0.5 * (v + v_next) * dt;
    qd_des_[i] = v_next;
    if (q_des_[i] < shield_.lo(i) || q_des_[i] > shield_.hi(i)) {
      q_des_[i] = std::clamp(q_des_[i], shield_.lo(i), shield_.hi(i));
      qd_des_[i] = 0.0;
      qdd_des_[i] = 0.0;
      clamp_flags_ |= CLAMP_POSITION;
    }
    moving = moving || qd_des_[i] != 0.0;
  }
  if (!moving) {
    braking_ = false;
    q_held_ = q_des_;
    if (mode_ == AGENT_ARMED) q_ref_ = q_des_;
    qdd_des_.setZero();
  }
}

void WamAgent::sendState(TimeNs now_ns) {
  if (session_id_ == 0) return;
  Datagram d;
  Header* h = d.mutable_header();
  h->set_protocol_version(kProtocolVersion);
  h->set_type(MSG_STATE);
  h->set_session_id(session_id_);
  h->set_seq(static_cast<std::uint64_t>(k_));
  h->set_ack_seq(last_host_seq_);
  h->set_send_time_ns(now_ns);
  h->set_echo_time_ns(last_host_send_ns_);
  State* s = d.mutable_state();
  addVec(s->mutable_q_rad(), plant_.q());
  addVec(s->mutable_qd_radps(), plant_.qd());
  addVec(s->mutable_tau_cmd_nm(), plant_.torque());
  addVec(s->mutable_q_des_applied_rad(), q_des_);
  addVec(s->mutable_qd_des_applied_radps(), qd_des_);
  if (mode_ == AGENT_HOLD) addVec(s->mutable_q_held_rad(), q_held_);
  s->set_mode(mode_);
  s->set_fault_code(fault_);
  s->set_clamp_flags(clamp_flags_);
  s->set_last_cmd_seq_applied(last_cmd_seq_applied_);
  s->set_cmd_age_ticks(static_cast<std::uint32_t>(std::max<std::int64_t>(0, k_ - last_fresh_cmd_tick_)));
  s->set_cmd_success_rate(cmdSuccessRate());
  s->set_applied_cmd_age_ticks(applied_cmd_age_);
  *s->mutable_drops() = drops_;
  s->set_loop_max_cycle_us(loop_max_cycle_us_);
  s->set_loop_missed_releases(loop_missed_);
  udp_.send(encodeDatagram(d));
  ++states_sent_;
}

void WamAgent::tick(TimeNs now_ns) {
  now_ = now_ns;
  clamp_flags_ = 0;
  handleControl();
  bool fresh_cmd = false, fresh_any = false;
  drainDatagrams(fresh_cmd, fresh_any);
  const auto slot = static_cast<std::size_t>(k_ - session_start_tick_);
  link_ring_[slot % link_ring_.size()] = fresh_any ? 1 : 0;
  if (mode_ == AGENT_ACTIVE) {
    cmd_ring_[static_cast<std::size_t>(k_ - active_since_tick_) % cmd_ring_.size()] = fresh_cmd ? 1 : 0;
  }
  computeDesired();
  sendState(now_ns);
  // The plant applies this tick's desired state for one period.
  if (mode_ == AGENT_ACTIVE && have_segment_ && segment_.torque_mode) {
    plant_.torque(tau_ff_);
  } else if (mode_ == AGENT_ACTIVE || braking_) {
    plant_.track(q_des_, qd_des_, qdd_des_, tau_ff_);
  } else {
    plant_.hold(mode_ == AGENT_ARMED ? q_ref_ : q_held_);
  }
  plant_.step();
  ++k_;
}

}  // namespace ttsim::hwb
