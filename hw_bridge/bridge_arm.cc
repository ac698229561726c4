#include "hw_bridge/bridge_arm.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "arm.pb.h"
#include "models/arm/arm_params.h"
#include "models/arm/sim_arm.h"  // arm::toProto(StopRecord)

namespace ttsim::hwb {

using arm::ArmMode;
using arm::StopReason;

namespace {

// Between trials: wait at most this long (well inside the agent's 500 ms hold-to-idle rung)
// for every joint to slow below kRestSpeedRadps.
constexpr int kSettleTicks = 150;
constexpr double kRestSpeedRadps = 0.05;

// A fixed desired state (the per-tick setpoints of proto::ArmCommand TRACK), as SimulatedArm.
class SetpointTrajectory final : public arm::JointTrajectory {
 public:
  SetpointTrajectory(double t_s, const Vector7d& q, const Vector7d& qd)
      : t_(t_s), q_(q), qd_(qd) {}
  void evaluate(double, Vector7d& q, Vector7d& qd, Vector7d& qdd) const override {
    q = q_;
    qd = qd_;
    qdd.setZero();
  }
  double startTime_s() const override { return t_; }
  double endTime_s() const override { return t_; }

 private:
  double t_;
  Vector7d q_, qd_;
};

bool readVector(const google::protobuf::RepeatedField<double>& f, Vector7d& out) {
  if (f.size() == 0) {
    out.setZero();
    return true;
  }
  if (f.size() != kDof) return false;
  for (int i = 0; i < kDof; ++i) out[i] = f.Get(i);
  return out.allFinite();
}

std::uint32_t packStatus(const RobotSample& s) {
  return static_cast<std::uint32_t>(s.mode) | (static_cast<std::uint32_t>(s.fault) << 8) |
         ((s.clamp_flags & 0xffu) << 16);
}

// The recorded samples of one trial, fed back in order.
class ReplayLink final : public RobotLink {
 public:
  explicit ReplayLink(proto::HilRecord rec) : rec_(std::move(rec)) {}
  RobotSample begin() override {
    RobotSample s;
    if (!take(s)) throw std::runtime_error("hw_bridge replay: the recorded trial has no samples");
    return s;
  }
  WaitResult next(std::int64_t min_tick, RobotSample& out) override {
    if (rec_.has_link_fault_after() && i_ >= static_cast<int>(rec_.link_fault_after())) {
      return WaitResult::kFault;
    }
    if (!take(out)) {
      throw std::runtime_error("hw_bridge replay: the simulation asked for more robot samples (" +
                               std::to_string(i_ + 1) + ") than were recorded: it diverged");
    }
    if (out.tick < min_tick) {
      throw std::runtime_error("hw_bridge replay: recorded sample " + std::to_string(i_) +
                               " is for robot tick " + std::to_string(out.tick) +
                               ", the simulation needs >= " + std::to_string(min_tick));
    }
    return WaitResult::kSample;
  }
  void send(const Segment&, AgentMode) override {}
  std::string faultText() const override { return rec_.link_fault_text(); }
  std::uint32_t sessionId() const override { return rec_.session_id(); }

 private:
  bool take(RobotSample& s) {
    if (i_ >= rec_.tick_size()) return false;
    s = RobotSample{};
    s.tick = rec_.base_tick() + rec_.tick(i_);
    for (int j = 0; j < kDof; ++j) {
      s.q[j] = rec_.q(i_ * kDof + j);
      s.qd[j] = rec_.qd(i_ * kDof + j);
      s.tau[j] = rec_.tau(i_ * kDof + j);
    }
    const std::uint32_t st = rec_.status(i_);
    s.mode = static_cast<AgentMode>(st & 0xffu);
    s.fault = static_cast<FaultCode>((st >> 8) & 0xffu);
    s.clamp_flags = (st >> 16) & 0xffu;
    ++i_;
    return true;
  }
  proto::HilRecord rec_;
  int i_ = 0;
};

}  // namespace

// ---------------------------------------------------------------- stats
void HilSessionStats::addHandler(const std::string& key, TimeNs wall_ns, TimeNs period_ns) {
  auto it = handlers.find(key);
  if (it == handlers.end()) it = handlers.emplace(key, DurationStats()).first;
  it->second.add(wall_ns);
  if (wall_ns > period_ns) ++handlers_over_period[key];
}

std::string HilSessionStats::str() const {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(1);
  auto us = [](TimeNs t) { return static_cast<double>(t) / 1e3; };
  os << "hw_bridge session: " << samples << " robot samples, " << sessions << " session(s)\n"
     << "  STATE arrival jitter  p50 " << us(arrival_jitter.quantile(0.5)) << " us  p99 "
     << us(arrival_jitter.quantile(0.99)) << " us  max " << us(arrival_jitter.max()) << " us\n"
     << "  host response         p50 " << us(response.quantile(0.5)) << " us  p99 "
     << us(response.quantile(0.99)) << " us  max " << us(response.max()) << " us\n"
     << "  round trip            p50 " << us(rtt.quantile(0.5)) << " us  p99 "
     << us(rtt.quantile(0.99)) << " us  max " << us(rtt.max()) << " us\n"
     << "  host cycles over one period " << missed_deadlines << " (robot side: extrapolated ticks "
     << robot_extrapolated_ticks << ", command timeouts " << robot_cmd_timeouts
     << ", longest ride on one command " << max_cmd_age_ticks << " ticks)\n"
     << "  skipped robot ticks " << skipped_ticks
     << ", episode stops " << episode_stops << ", link faults " << link_faults << "\n"
     << "  agent cmd success rate (min over samples) " << min_cmd_success_rate << "\n"
     << "  host drops: stale " << host.drops.stale() << ", corrupt " << host.drops.corrupt()
     << ", bad session " << host.drops.bad_session() << ", degraded " << host.degraded << "\n";
  for (const auto& [name, d] : handlers) {
    const auto over = handlers_over_period.find(name);
    os << "  handler " << name << ": n " << d.count() << "  p50 " << us(d.quantile(0.5))
       << " us  p99 " << us(d.quantile(0.99)) << " us  max " << us(d.max()) << " us  over 2 ms "
       << (over == handlers_over_period.end() ? 0 : over->second) << "\n";
  }
  for (const auto& t : stop_texts) os << "  stop: " << t << "\n";
  return os.str();
}

std::string HilSessionStats::json() const {
  auto us = [](TimeNs t) { return static_cast<double>(t) / 1e3; };
  char buf[2048];
  std::snprintf(
      buf, sizeof buf,
      "{\n  \"samples\": %llu,\n  \"sessions\": %llu,\n"
      "  \"arrival_jitter_us\": {\"p50\": %.1f, \"p99\": %.1f, \"max\": %.1f},\n"
      "  \"response_us\": {\"p50\": %.1f, \"p99\": %.1f, \"max\": %.1f},\n"
      "  \"rtt_us\": {\"p50\": %.1f, \"p99\": %.1f, \"max\": %.1f},\n"
      "  \"missed_deadlines\": %llu,\n  \"skipped_ticks\": %llu,\n  \"episode_stops\": %llu,\n"
      "  \"link_faults\": %llu,\n  \"min_cmd_success_rate\": %.4f,\n"
      "  \"host_drops\": {\"stale\": %llu, \"corrupt\": %llu, \"bad_session\": %llu, "
      "\"degraded\": %llu}\n}\n",
      static_cast<unsigned long long>(samples), static_cast<unsigned long long>(sessions),
      us(arrival_jitter.quantile(0.5)), us(arrival_jitter.quantile(0.99)), us(arrival_jitter.max()),
      us(response.quantile(0.5)), us(response.quantile(0.99)), us(response.max()),
      us(rtt.quantile(0.5)), us(rtt.quantile(0.99)), us(rtt.max()),
      static_cast<unsigned long long>(missed_deadlines),
      static_cast<unsigned long long>(skipped_ticks), static_cast<unsigned long long>(episode_stops),
      static_cast<unsigned long long>(link_faults), min_cmd_success_rate,
      static_cast<unsigned long long>(host.drops.stale()),
      static_cast<unsigned long long>(host.drops.corrupt()),
      static_cast<unsigned long long>(host.drops.bad_session()),
      static_cast<unsigned long long>(host.degraded));
  std::string out(buf);
  // The robot side and the handlers, appended before the closing brace.
  out.erase(out.rfind('}'));
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  std::snprintf(buf, sizeof buf,
                ",\n  \"robot_extrapolated_ticks\": %llu,\n  \"robot_cmd_timeouts\": %llu,\n"
                "  \"max_cmd_age_ticks\": %u,\n  \"handlers_us\": {",
                static_cast<unsigned long long>(robot_extrapolated_ticks),
                static_cast<unsigned long long>(robot_cmd_timeouts), max_cmd_age_ticks);
  out += buf;
  bool first = true;
  for (const auto& [name, d] : handlers) {
    const auto over = handlers_over_period.find(name);
    std::snprintf(buf, sizeof buf,
                  "%s\n    \"%s\": {\"n\": %llu, \"p50\": %.1f, \"p99\": %.1f, \"max\": %.1f, "
                  "\"over_period\": %llu}",
                  first ? "" : ",", name.c_str(), static_cast<unsigned long long>(d.count()),
                  us(d.quantile(0.5)), us(d.quantile(0.99)), us(d.max()),
                  static_cast<unsigned long long>(over == handlers_over_period.end() ? 0 : over->second));
    out += buf;
    first = false;
  }
  out += "\n  }\n}\n";
  return out;
}

// ---------------------------------------------------------------- live link
LiveLink::LiveLink(std::function<std::unique_ptr<HostSession>()> open, HilSessionStats* stats)
    : open_(std::move(open)), stats_(stats) {}

RobotSample LiveLink::begin() {
  auto fresh = [this] {
    session_.reset();
    session_ = open_();
    if (stats_) ++stats_->sessions;
    session_->arm();
  };
  if (!session_ || session_->faulted()) {
    fresh();
  } else {
    // Ask rather than trust the last STATE: between trials the agent may have gone IDLE.
    try {
      const AgentMode m = session_->status().mode();
      if (m == AGENT_HOLD) {
        session_->resume();
      } else if (m == AGENT_CONNECTED) {
        session_->arm();
      } else if (m != AGENT_ARMED && m != AGENT_ACTIVE) {
        fresh();
      }
    } catch (const HostError&) {
      fresh();  // the old session is gone: one new HELLO (its errors propagate)
    }
  }
  RobotSample s;
  if (session_->waitState(session_->last().tick + 1, s) != WaitResult::kSample) {
    throw HostError("hw_bridge: no STATE at the start of the trial: " + session_->faultText());
  }
  last_recv_ns_ = s.recv_ns;
  last_tick_ = s.tick;
  return s;
}

WaitResult LiveLink::next(std::int64_t min_tick, RobotSample& out) {
  const WaitResult r = session_->waitState(min_tick, out);
  if (r != WaitResult::kSample) {
    if (stats_) {
      ++stats_->link_faults;
      stats_->host = session_->counters();
    }
    return r;
  }
  if (stats_) {
    ++stats_->samples;
    const TimeNs period = kNsPerSecond / std::max<std::uint32_t>(session_->session().rate_hz(), 1);
    if (last_recv_ns_ >= 0 && out.tick == last_tick_ + 1) {
      stats_->arrival_jitter.add(std::abs(out.recv_ns - last_recv_ns_ - period));
    }
    if (out.tick > last_tick_ + 1) stats_->skipped_ticks += static_cast<std::uint64_t>(out.tick - last_tick_ - 1);
    if (out.rtt_ns >= 0) stats_->rtt.add(out.rtt_ns);
    if (out.mode == AGENT_ACTIVE) {
      stats_->min_cmd_success_rate = std::min(stats_->min_cmd_success_rate, out.cmd_success_rate);
      stats_->max_cmd_age_ticks = std::max(stats_->max_cmd_age_ticks, out.cmd_age_ticks);
    }
    if (out.clamp_flags & CLAMP_EXTRAPOLATED) ++stats_->robot_extrapolated_ticks;
    if (out.mode == AGENT_HOLD && out.fault == FAULT_CMD_TIMEOUT && last_mode_ != AGENT_HOLD) {
      ++stats_->robot_cmd_timeouts;
    }
    stats_->host = session_->counters();
  }
  last_recv_ns_ = out.recv_ns;
  last_tick_ = out.tick;
  last_mode_ = out.mode;
  return r;
}

void LiveLink::send(const Segment& seg, AgentMode mode_expected) {
  session_->sendCommand(seg, mode_expected);
  if (stats_) {
    const TimeNs now = session_->clock().now();
    const TimeNs resp = now - session_->last().recv_ns;
    stats_->response.add(resp);
    const TimeNs period = kNsPerSecond / std::max<std::uint32_t>(session_->session().rate_hz(), 1);
    if (resp > period) ++stats_->missed_deadlines;
  }
}

std::string LiveLink::faultText() const { return session_ ? session_->faultText() : "no session"; }
std::uint32_t LiveLink::sessionId() const { return session_ ? session_->session().session_id() : 0; }

namespace {
// Sockets and a clock kept alive with the session they serve.
struct SocketSession {
  MonotonicClock clock;
  std::unique_ptr<UdpPort> udp;
};
}  // namespace

LinkFactory socketLinkFactory(const std::string& agent_host, std::uint16_t control_port,
                              const std::string& bind_host, HostConfig host_config,
                              HilSessionStats* stats, const Limits* tighten) {
  const bool do_tighten = tighten != nullptr;
  const Limits limits = tighten ? *tighten : Limits();
  return [=]() -> std::unique_ptr<RobotLink> {
    auto keep = std::make_shared<SocketSession>();
    auto open = [=]() {
      keep->udp = std::make_unique<UdpPort>(bind_host, 0);
      auto tcp = TcpChannel::connect(agent_host, control_port, host_config.control_timeout_ns);
      auto session = std::make_unique<HostSession>(keep->clock, std::move(tcp), *keep->udp, host_config);
      const HelloReply h = session->hello(keep->udp->localPort());
      keep->udp->connectTo(agent_host, static_cast<std::uint16_t>(h.udp_port()));
      if (do_tighten) session->setLimits(limits);
      return session;
    };
    // The link owns `keep` through the lambda it stores.
    return std::make_unique<LiveLink>(open, stats);
  };
}

// ---------------------------------------------------------------- the arm
BridgeArm::BridgeArm(std::string name, BridgeArmConfig config, LinkFactory live,
                     std::shared_ptr<HilSessionStats> stats)
    : ContinuousModel(std::move(name)),
      config_((arm::validateArmParams(config.params), std::move(config))),
      live_factory_(std::move(live)),
      stats_(stats ? std::move(stats) : std::make_shared<HilSessionStats>()),
      shield_(config_.limits, config_.shield),
      chain_(config_.params),
      grid_(static_cast<std::uint64_t>(config_.params.control_rate_hz()), 1, 0) {
  if (config_.segment_points < 1 || config_.segment_points > static_cast<unsigned>(kMaxPoints)) {
    throw std::invalid_argument("BridgeArm: segment_points = " + std::to_string(config_.segment_points) +
                                ": expected 1..8");
  }
  const auto& p = config_.params;
  for (int i = 0; i < kDof; ++i) q_rest_[i] = p.rest_q_rad(i);
  p_7R_ = {p.racket().center_in_flange_m().x(), p.racket().center_in_flange_m().y(),
           p.racket().center_in_flange_m().z()};
  n_7R_ = Eigen::Vector3d(p.racket().normal_in_flange().x(), p.racket().normal_in_flange().y(),
                          p.racket().normal_in_flange().z()).normalized();
}

BridgeArm::~BridgeArm() = default;

void BridgeArm::declare(Wiring& wiring) {
  if (config_.command_topic.empty()) return;
  wiring.subscribe<proto::ArmCommand>(
      config_.command_topic, 0,
      std::function<void(EngineContext&, const proto::ArmCommand&)>(
          [this](EngineContext& ctx, const proto::ArmCommand& c) {
            Vector7d q, qd, qdd, tau;
            switch (c.mode()) {
              case proto::ArmCommand::HOLD:
                commandHold();
                return;
              case proto::ArmCommand::TRACK:
                if (c.q_rad_size() == kDof && readVector(c.q_rad(), q) &&
                    readVector(c.qd_radps(), qd) && readVector(c.qdd_radps2(), qdd)) {
                  commandTrajectory(std::make_shared<SetpointTrajectory>(ctx.nowSeconds(), q, qd));
                  return;
                }
                break;
              case proto::ArmCommand::TORQUE:
                if (c.torque_nm_size() == kDof && readVector(c.torque_nm(), tau)) {
                  commandTorque(tau);
                  return;
                }
                break;
              default:
                break;
            }
            stops_.push_back({ctx.nowSeconds(), StopReason::kBadCommand,
                              "arm command refused by the bridge: mode " +
                                  std::to_string(c.mode()) + " needs 7 finite values per vector"});
          }));
}

void BridgeArm::prepareReplay(const proto::TrialRecord& recorded) {
  if (!recorded.has_hil()) {
    throw std::runtime_error("hw_bridge replay: trial " + std::to_string(recorded.index()) +
                             " has no recorded robot samples");
  }
  replay_ = std::make_unique<ReplayLink>(recorded.hil());
}

void BridgeArm::takeSample(const RobotSample& s) {
  rec_.add_tick(s.tick - base_tick_);
  for (int j = 0; j < kDof; ++j) {
    rec_.add_q(s.q[j]);
    rec_.add_qd(s.qd[j]);
    rec_.add_tau(s.tau[j]);
  }
  rec_.add_status(packStatus(s));
  // The step: [previous time, this sample's time], Hermite between the end states.
  tp_ns_ = t0_ns_;
  qp_ = q0_;
  qdp_ = qd0_;
  t0_ns_ = t_ns_;
  q0_ = q1_;
  qd0_ = qd1_;
  k_ = s.tick - base_tick_;
  t_ns_ = grid_.time(k_);
  t1_ns_ = t_ns_;
  q1_ = s.q;
  qd1_ = s.qd;
  last_ = s;
  for (int i = 0; i < kDof; ++i) {
    const auto& j = config_.params.joint(i);
    max_limit_excess_rad_ =
        std::max(max_limit_excess_rad_, std::max(j.q_min_rad() - s.q[i], s.q[i] - j.q_max_rad()));
  }
  // The episode is over if the agent left the commanding modes on its own.
  const bool commanding = s.mode == AGENT_ACTIVE || s.mode == AGENT_ARMED;
  if (!commanding && !end_requested_) {
    std::ostringstream os;
    os << "robot left the commanding modes: " << AgentMode_Name(s.mode) << " ("
       << FaultCode_Name(s.fault) << ") at robot tick " << s.tick;
    stop(StopReason::kBadCommand, os.str());
    end_requested_ = true;
  } else if (s.mode == AGENT_ACTIVE) {
    expected_ = AGENT_ACTIVE;
  }
}

void BridgeArm::onTrialStart(EngineContext& ctx) {
  rec_.Clear();
  stops_.clear();
  link_dead_ = false;
  end_requested_ = false;
  commands_ = host_clamps_ = host_rejects_ = skipped_control_ = 0;
  max_limit_excess_rad_ = -std::numeric_limits<double>::infinity();
  pending_.clear();
  trajectory_.reset();
  have_prev_point_ = false;
  if (replay_) {
    link_ = replay_.get();
  } else {
    if (!live_) {
      if (!live_factory_) throw std::runtime_error("hw_bridge: no robot link configured");
      live_ = live_factory_();
    }
    link_ = live_.get();
  }
  const RobotSample s0 = link_->begin();
  rec_.set_session_id(link_->sessionId());
  base_tick_ = s0.tick;
  rec_.set_base_tick(base_tick_);
  t_ns_ = tp_ns_ = t0_ns_ = 0;
  q1_ = s0.q;
  qd1_ = s0.qd;
  takeSample(s0);
  tp_ns_ = t0_ns_ = t1_ns_ = 0;
  qp_ = q0_ = q1_;
  qdp_ = qd0_ = qd1_;
  expected_ = s0.mode == AGENT_ACTIVE ? AGENT_ACTIVE : AGENT_ARMED;
  mode_ = ArmMode::kHold;
  faults_ = arm::kFaultNone;
  hold_q_ = s0.q;
  ctx.schedulePeriodic(grid_.rateNum(), grid_.rateDen(), 0, Phase::kActuate,
                       [this](EngineContext& c) { controlTick(c); });
}

void BridgeArm::onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) {
  for (const auto& s : stops_) *record.add_arm_stop() = arm::toProto(s);
  *record.mutable_hil() = rec_;
  ctx.reportMetric("stops", static_cast<double>(stops_.size()));
  ctx.reportMetric("first_stop_reason",
                   stops_.empty() ? 0.0 : static_cast<double>(stops_.front().reason));
  ctx.reportMetric("hil_samples", static_cast<double>(rec_.tick_size()));
  ctx.reportMetric("hil_host_clamps", static_cast<double>(host_clamps_));
  ctx.reportMetric("hil_host_rejects", static_cast<double>(host_rejects_));
  ctx.reportMetric("hil_skipped_control_ticks", static_cast<double>(skipped_control_));
  ctx.reportMetric("hil_link_fault", link_dead_ ? 1.0 : 0.0);
  ctx.reportMetric("max_joint_limit_excess_rad", max_limit_excess_rad_);
  if (stats_ && !stops_.empty() && !replay_) {
    ++stats_->episode_stops;
    if (stats_->stop_texts.size() < 10) {
      stats_->stop_texts.push_back("trial " + std::to_string(ctx.trial()) + " t = " +
                                   std::to_string(stops_.front().t_s) + " s: " + stops_.front().text);
    }
  }
  // Between trials the arm holds explicitly (the agent brakes it to a stop) and the next
  // trial starts once it is at rest: a trial may end mid-stroke, and the real arm cannot
  // be reset like the simulated one. The wait is not part of any trial: nothing recorded.
  if (!replay_ && live_ && !link_dead_) {
    auto* l = static_cast<LiveLink*>(live_.get());
    if (l->session() && l->session()->last().mode == AGENT_ACTIVE) {
      try {
        l->session()->hold();
        RobotSample s;
        for (int i = 0; i < kSettleTicks; ++i) {
          if (l->session()->waitState(l->session()->last().tick + 1, s) != WaitResult::kSample) break;
          if (s.qd.cwiseAbs().maxCoeff() < kRestSpeedRadps) break;
        }
      } catch (const HostError&) {
      }
    }
  }
  replay_.reset();
  link_ = nullptr;
}

Advance BridgeArm::advanceTo(TimeNs frontier_ns) {
  while (t_ns_ < frontier_ns) {
    if (!link_dead_) {
      RobotSample s;
      const std::int64_t want = base_tick_ + grid_.firstIndexAtOrAfter(t_ns_ + 1);
      if (link_->next(want, s) == WaitResult::kSample) {
        takeSample(s);
        continue;
      }
      link_dead_ = true;
      rec_.set_link_fault_after(static_cast<std::uint32_t>(rec_.tick_size()));
      rec_.set_link_fault_text(link_->faultText());
      stop(StopReason::kBadCommand, "robot link lost: " + link_->faultText());
      end_requested_ = true;
    }
    // No robot any more: the arm model's input is frozen at the last sample, at rest.
    tp_ns_ = t0_ns_;
    qp_ = q0_;
    qdp_ = qd0_;
    t0_ns_ = t_ns_;
    q0_ = q1_;
    qd0_ = qd1_;
    qd1_.setZero();
    k_ = grid_.firstIndexAtOrAfter(frontier_ns);
    t_ns_ = t1_ns_ = grid_.time(k_);
  }
  return {};
}

void BridgeArm::hashState(Sha256& h) const {
  h.updateI64(t_ns_);
  for (int i = 0; i < kDof; ++i) {
    h.updateDouble(q1_[i]);
    h.updateDouble(qd1_[i]);
  }
  h.updateU64(static_cast<std::uint64_t>(mode_));
}

void BridgeArm::stop(StopReason reason, const std::string& text) {
  stops_.push_back({nsToSeconds(t_ns_), reason, text});
  faults_ |= arm::kFaultStopped;
}

// ---------------------------------------------------------------- commands
bool BridgeArm::commandTrajectory(std::shared_ptr<const arm::JointTrajectory> trajectory,
                                  double t_hit_s) {
  if (!trajectory) throw std::invalid_argument("BridgeArm::commandTrajectory: null trajectory");
  std::string why;
  if (!arm::plannedHitInside(*trajectory, t_hit_s, shield_.limits().q_min_rad,
                             shield_.limits().q_max_rad, nullptr, " by the bridge", &why)) {
    stops_.push_back({nsToSeconds(t_ns_), StopReason::kPlannedJointLimit, why});
    return false;
  }
  pending_.track(std::move(trajectory));
  return true;
}

void BridgeArm::commandHold() { pending_.hold(); }

void BridgeArm::commandTorque(const Eigen::Ref<const Vector7d>& torque) {
  if (!torque.allFinite()) {
    stops_.push_back({nsToSeconds(t_ns_), StopReason::kBadCommand,
                      "torque command refused by the bridge: not finite; holding"});
    commandHold();
    return;
  }
  pending_.applyTorque(torque);
}

arm::ArmState BridgeArm::state() const {
  arm::ArmState s;
  s.t_s = nsToSeconds(t_ns_);
  s.q_rad = q1_;
  s.qd_radps = qd1_;
  s.torque_Nm = last_.tau;
  s.mode = mode_;
  s.faults = faults_;
  return s;
}

void BridgeArm::buildSegment(Segment& seg) {
  const double period = 1.0 / config_.params.control_rate_hz();
  const double t = nsToSeconds(t_ns_);
  seg.t0_tick = base_tick_ + k_ + 1;
  seg.dt_ticks = 1;
  seg.tau_ff.setZero();
  seg.torque_mode = false;
  switch (mode_) {
    case ArmMode::kTrack: {
      seg.n = static_cast<int>(config_.segment_points);
      Vector7d qdd;
      for (int j = 0; j < seg.n; ++j) {
        trajectory_->evaluate(t + (j + 1) * period, seg.q[j], seg.qd[j], qdd);
      }
      break;
    }
    case ArmMode::kTorque:
      seg.n = 1;
      seg.q[0] = q1_;
      seg.qd[0].setZero();
      seg.tau_ff = torque_cmd_;
      seg.torque_mode = true;
      break;
    default:
      seg.n = 1;
      seg.q[0] = hold_q_;
      seg.qd[0].setZero();
      break;
  }
}

void BridgeArm::controlTick(EngineContext& ctx) {
  if (end_requested_ || link_dead_) {
    ctx.endTrial();
    return;
  }
  const TimeNs now = ctx.now();
  if (t_ns_ < now) advanceTo(now);
  if (t_ns_ != now) {
    // The robot skipped ahead (lost STATEs): it is answered at its own tick instead.
    ++skipped_control_;
    return;
  }
  faults_ &= arm::kFaultStopped;
  // 1. A pending command takes effect at this tick.
  if (pending_.pending()) {
    mode_ = pending_.mode();
    if (mode_ == ArmMode::kHold) hold_q_ = q1_;
    if (mode_ == ArmMode::kTrack) trajectory_ = pending_.trajectory();
    if (mode_ == ArmMode::kTorque) torque_cmd_ = pending_.torque_Nm();
    faults_ &= ~arm::kFaultStopped;
    pending_.clear();
  }
  // 2. The segment, through the host-side shield first (the agent checks it again).
  Segment seg;
  buildSegment(seg);
  ShieldResult r = shield_.checkSegment(seg);
  // The reference must continue from the last one sent or start where the arm is (the agent
  // applies the same rule and would hold).
  if (r.ok && !seg.torque_mode) {
    const std::int64_t k_robot = base_tick_ + k_;
    std::string why;
    const bool continues =
        (have_prev_point_ && shield_.stepOk(prev_point_, seg.q[0], seg.t0_tick - prev_point_tick_, nullptr)) ||
        shield_.stepOk(q1_, seg.q[0], seg.t0_tick - k_robot, &why);
    if (!continues) {
      r.ok = false;
      r.reason = "the reference neither continues the last one nor starts at the arm: " + why;
    }
  }
  if (!r.ok) {
    ++host_rejects_;
    stop(r.nonfinite ? StopReason::kBadCommand : StopReason::kNextJointLimit,
         "bridge refused the command: " + r.reason + "; holding");
    mode_ = ArmMode::kStopped;
    trajectory_.reset();
    hold_q_ = q1_;
    buildSegment(seg);
    r = shield_.checkSegment(seg);
  }
  if (r.clamp_flags) ++host_clamps_;
  if (r.clamp_flags & CLAMP_TORQUE) faults_ |= arm::kFaultTorqueSaturated;
  ++commands_;
  if (!seg.torque_mode) {
    have_prev_point_ = true;
    prev_point_ = seg.q[0];
    prev_point_tick_ = seg.t0_tick;
  }
  link_->send(seg, expected_);
}

// ---------------------------------------------------------------- racket
arm::RacketState BridgeArm::racketState(const Vector7d& q, const Vector7d& qd) const {
  std::array<Eigen::Isometry3d, 8> X;
  chain_.frames(q, X);
  arm::RacketState r;
  r.p_W_m = X[7] * p_7R_;
  r.n_W = X[7].linear() * n_7R_;
  // Geometric Jacobian: joint i turns about z of DH frame i-1 through its origin.
  r.v_W_mps.setZero();
  r.w_W_radps.setZero();
  for (int i = 0; i < kDof; ++i) {
    const Eigen::Vector3d z = X[i].linear().col(2);
    r.v_W_mps += qd[i] * z.cross(r.p_W_m - X[i].translation());
    r.w_W_radps += qd[i] * z;
  }
  return r;
}

arm::RacketState BridgeArm::racketAt(double t_s) const {
  const double tp = nsToSeconds(tp_ns_), t0 = nsToSeconds(t0_ns_), t1 = nsToSeconds(t1_ns_);
  if (t_s < tp - 1e-9 || t_s > t1 + 1e-9) {
    throw std::out_of_range("BridgeArm::racketAt: t = " + std::to_string(t_s) +
                            " s outside the last two steps [" + std::to_string(tp) + ", " +
                            std::to_string(t1) + "] s");
  }
  const bool previous = t_s < t0 && t0_ns_ > tp_ns_;
  const double a = previous ? tp : t0, b = previous ? t0 : t1;
  const Vector7d& qa = previous ? qp_ : q0_;
  const Vector7d& qda = previous ? qdp_ : qd0_;
  const Vector7d& qb = previous ? q0_ : q1_;
  const Vector7d& qdb = previous ? qd0_ : qd1_;
  if (b == a) return racketState(qb, qdb);
  const double h = b - a;
  const double s = std::min(1.0, std::max(0.0, (t_s - a) / h));
  const double s2 = s * s, s3 = s2 * s;
  const Vector7d q = (2 * s3 - 3 * s2 + 1) * qa + (s3 - 2 * s2 + s) * h * qda +
                     (-2 * s3 + 3 * s2) * qb + (s3 - s2) * h * qdb;
  const Vector7d qd = (6 * s2 - 6 * s) / h * qa + (3 * s2 - 4 * s + 1) * qda +
                      (-6 * s2 + 6 * s) / h * qb + (3 * s2 - 2 * s) * qdb;
  return racketState(q, qd);
}

}  // namespace ttsim::hwb
