// A manual-time loopback rig for the bridge tests: host session and agent over in-memory
// transports with a seeded FaultProxy in each direction, driven by a LockstepClock (the
// agent ticks every 2 ms as the clock advances; nothing sleeps).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "engine/rng.h"
#include "hw_bridge/agent.h"
#include "hw_bridge/fault_proxy.h"
#include "hw_bridge/host.h"
#include "hw_bridge/wire.h"
#include "models/arm/arm_params.h"

namespace ttsim::hwb::test {

inline constexpr TimeNs kTick = 2'000'000;

inline Vector7d restQ() {
  Vector7d q;
  for (int i = 0; i < kDof; ++i) q[i] = arm::wam7wParams().rest_q_rad(i);
  return q;
}

/// A plant wrapper that checks what reaches it: every desired value finite, inside the joint
/// limits and inside the shield's window (limit − stopping margin), at most qd_max fast (the
/// shield's job), whatever the network did.
class CheckingPlant final : public AgentPlant {
 public:
  explicit CheckingPlant(std::unique_ptr<AgentPlant> inner)
      : inner_(std::move(inner)), limits_(JointLimits::fromParams(arm::wam7wParams())) {}
  std::string name() const override { return inner_->name(); }
  Vector7d q() const override { return inner_->q(); }
  Vector7d qd() const override { return inner_->qd(); }
  Vector7d torque() const override { return inner_->torque(); }
  void track(const Vector7d& q, const Vector7d& qd, const Vector7d& qdd,
             const Vector7d& tau) override {
    check(q);
    if (!qd.allFinite() || !tau.allFinite()) ++nonfinite;
    for (int i = 0; i < kDof; ++i) {
      if (std::abs(qd[i]) > limits_.qd_max_radps[i]) ++too_fast;
    }
    if (!qdd.allFinite()) ++nonfinite;
    inner_->track(q, qd, qdd, tau);
  }
  void hold(const Vector7d& q) override {
    check(q);
    inner_->hold(q);
  }
  void torque(const Vector7d& tau) override {
    if (!tau.allFinite()) ++nonfinite;
    inner_->torque(tau);
  }
  void step() override { inner_->step(); }
  int nonfinite = 0;
  int beyond_limits = 0;
  int outside_window = 0;  ///< desired positions past limit − max(1°, qd_max·dt)
  int too_fast = 0;        ///< desired velocities above qd_max

 private:
  void check(const Vector7d& q) {
    if (!q.allFinite()) ++nonfinite;
    for (int i = 0; i < kDof; ++i) {
      if (q[i] < limits_.q_min_rad[i] || q[i] > limits_.q_max_rad[i]) ++beyond_limits;
      const double m = std::max(ShieldConfig{}.margin_min_rad,
                                limits_.qd_max_radps[i] * ShieldConfig{}.dt_s);
      if (q[i] < limits_.q_min_rad[i] + m || q[i] > limits_.q_max_rad[i] - m) ++outside_window;
    }
  }
  std::unique_ptr<AgentPlant> inner_;
  JointLimits limits_;
};

struct Rig {
  explicit Rig(std::unique_ptr<AgentPlant> inner = nullptr, AgentConfig cfg = defaultConfig())
      : up(ImpairmentConfig{}, RngStream(7, "rig", "up", 0)),
        down(ImpairmentConfig{}, RngStream(7, "rig", "down", 0)),
        to_agent(clock, &up), to_host(clock, &down),
        agent_port(to_host, to_agent), host_port(to_agent, to_host),
        stream(std::make_unique<MemoryStream>(clock)),
        plant(inner ? std::move(inner) : std::make_unique<MirrorPlant>(restQ())),
        agent(cfg, plant, agent_port) {
    task = clock.every(0, kTick, [this](TimeNs t) { agent.tick(t); });
  }

  static AgentConfig defaultConfig() {
    AgentConfig c;
    c.limits = JointLimits::fromParams(arm::wam7wParams());
    return c;
  }

  /// HELLO over a fresh control stream.
  HostSession& connect(HostConfig hc = {}) {
    stream = std::make_unique<MemoryStream>(clock);
    agent.attachControl(stream->endB());
    host = std::make_unique<HostSession>(clock, stream->endA(), host_port, hc);
    host->hello(0);
    return *host;
  }
  /// HELLO, ARM, and the first CMD at the measured posture: the agent is ACTIVE.
  HostSession& activate() {
    connect();
    host->arm();
    RobotSample s;
    EXPECT_EQ(host->waitState(host->last().tick + 1, s), WaitResult::kSample);
    host->sendCommand(holdAt(s.q, s.tick + 1), AGENT_ARMED);
    for (int i = 0; i < 3; ++i) step(s.q);
    EXPECT_EQ(agent.mode(), AGENT_ACTIVE);
    return *host;
  }
  /// A one-point hold segment.
  static Segment holdAt(const Vector7d& q, std::int64_t tick) {
    Segment seg;
    seg.n = 1;
    seg.t0_tick = tick;
    seg.q[0] = q;
    seg.qd[0].setZero();
    return seg;
  }
  /// One host cycle: wait for the next STATE and answer it with a setpoint at `q`.
  WaitResult step(const Vector7d& q) {
    RobotSample s;
    const WaitResult r = host->waitState(host->last().tick + 1, s);
    if (r == WaitResult::kSample) {
      host->sendCommand(holdAt(q, s.tick + 1), s.mode == AGENT_ARMED ? AGENT_ARMED : AGENT_ACTIVE);
    }
    return r;
  }
  /// Advance manual time by `ns` with the host silent.
  void silent(TimeNs ns) { clock.sleepUntil(clock.now() + ns); }
  CheckingPlant& checking() { return plant; }

  LockstepClock clock;
  FaultProxy up, down;
  MemoryPipe to_agent, to_host;
  MemoryPort agent_port, host_port;
  std::unique_ptr<MemoryStream> stream;
  CheckingPlant plant;
  WamAgent agent;
  std::size_t task = 0;
  std::unique_ptr<HostSession> host;
};

}  // namespace ttsim::hwb::test
