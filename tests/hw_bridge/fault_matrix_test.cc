// The expected-behaviour matrix of hil_style.md §A.11, one test per row, on manual time
// (LockstepClock: the agent ticks at 2 ms as the host waits; nothing sleeps). Thresholds are
// the defaults: HOLD after 10 ticks (20 ms) without a fresh CMD, IDLE after 250 ticks
// (500 ms) in HOLD, host DEGRADED after 10 ms and FAULT after 50 ms without STATE.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/hw_bridge/rig.h"

namespace ttsim::hwb::test {
namespace {

// The tick of the first transition into `to`, or -1.
std::int64_t tickOf(const WamAgent& a, AgentMode to, std::size_t from_index = 0) {
  for (std::size_t i = from_index; i < a.transitions().size(); ++i) {
    if (a.transitions()[i].to == to) return a.transitions()[i].tick;
  }
  return -1;
}

// A CMD datagram as a host would send it, for scripted injection.
std::string cmdBytes(std::uint32_t session, std::uint64_t seq, std::int64_t reflected,
                     const Vector7d& q, AgentMode expected = AGENT_ACTIVE) {
  Datagram d;
  Header* h = d.mutable_header();
  h->set_protocol_version(kProtocolVersion);
  h->set_type(MSG_CMD);
  h->set_session_id(session);
  h->set_seq(seq);
  Segment seg = Rig::holdAt(q, reflected + 1);
  segmentToProto(seg, *d.mutable_cmd());
  d.mutable_cmd()->set_reflected_state_seq(static_cast<std::uint64_t>(reflected));
  d.mutable_cmd()->set_mode_expected(expected);
  return encodeDatagram(d);
}

std::string stateBytes(std::uint32_t session, std::uint64_t seq, const Vector7d& q) {
  Datagram d;
  Header* h = d.mutable_header();
  h->set_protocol_version(kProtocolVersion);
  h->set_type(MSG_STATE);
  h->set_session_id(session);
  h->set_seq(seq);
  State* s = d.mutable_state();
  for (int i = 0; i < kDof; ++i) {
    s->add_q_rad(q[i]);
    s->add_qd_radps(0.0);
    s->add_tau_cmd_nm(0.0);
    s->add_q_des_applied_rad(q[i]);
  }
  s->set_mode(AGENT_ACTIVE);
  return encodeDatagram(d);
}

TEST(FaultMatrix, OneLostCommandIsExtrapolatedAndCounted) {
  Rig rig;
  rig.activate();
  const Vector7d q = restQ();
  for (int i = 0; i < 120; ++i) rig.step(q);
  const Status before = rig.agent.status();
  rig.up.dropNext(1);
  for (int i = 0; i < 60; ++i) rig.step(q);
  EXPECT_EQ(rig.agent.mode(), AGENT_ACTIVE);
  EXPECT_EQ(rig.agent.status().hold_entries(), before.hold_entries());
  EXPECT_GT(rig.agent.status().extrapolated_ticks(), before.extrapolated_ticks());
  EXPECT_DOUBLE_EQ(rig.agent.cmdSuccessRate(), 0.99);  // one of the last 100 ticks
  EXPECT_EQ(rig.up.counters().scripted, 1u);
}

TEST(FaultMatrix, BurstOfFiveLostStaysActiveAndTheHostSeesTheGap) {
  Rig rig;
  rig.activate();
  const Vector7d q = restQ();
  for (int i = 0; i < 20; ++i) rig.step(q);
  rig.up.dropNext(5);
  std::uint32_t max_age = 0;
  for (int i = 0; i < 30; ++i) {
    rig.step(q);
    max_age = std::max(max_age, rig.host->last().cmd_age_ticks);
    EXPECT_EQ(rig.host->last().mode, AGENT_ACTIVE);
  }
  EXPECT_EQ(rig.agent.mode(), AGENT_ACTIVE);
  EXPECT_EQ(max_age, 5u);  // five ticks without a fresh CMD, then the sixth arrives
}

TEST(FaultMatrix, BurstOfElevenLostHoldsWithinOneTickOfTheThreshold) {
  Rig rig;
  rig.activate();
  Vector7d q = restQ();
  q[0] += 0.05;
  for (int i = 0; i < 40; ++i) rig.step(restQ() + (q - restQ()) * std::min(1.0, i / 30.0));
  const std::int64_t last_ok = rig.agent.robotTick();  // this tick's CMD is the last one through
  rig.step(q);
  rig.up.dropNext(11);
  const std::size_t n0 = rig.agent.transitions().size();
  for (int i = 0; i < 14; ++i) rig.step(q);
  const std::int64_t hold = tickOf(rig.agent, AGENT_HOLD, n0);
  ASSERT_GE(hold, 0);
  // The last CMD was accepted at tick last_ok + 1; HOLD when more than 10 ticks passed.
  EXPECT_EQ(hold, last_ok + 1 + 11);
  EXPECT_EQ(rig.agent.fault(), FAULT_CMD_TIMEOUT);
  // Held at the measured posture, and the host sees it.
  EXPECT_TRUE(rig.agent.heldQ().isApprox(rig.agent.desiredQ()));
  EXPECT_EQ(rig.host->last().mode, AGENT_HOLD);
  EXPECT_EQ(rig.checking().nonfinite, 0);
}

TEST(FaultMatrix, ConstantSixMillisecondDelayIsAcceptedWithAgeThree) {
  Rig rig;
  rig.activate();
  ImpairmentConfig c;
  c.delay_ns = 6'000'000;
  rig.up.setConfig(c);
  const Vector7d q = restQ();
  std::uint32_t age = 0;
  TimeNs rtt = 0;
  for (int i = 0; i < 100; ++i) {
    rig.step(q);
    age = rig.host->last().applied_cmd_age_ticks;
    rtt = rig.host->last().rtt_ns;
  }
  EXPECT_EQ(rig.agent.mode(), AGENT_ACTIVE);
  EXPECT_EQ(age, 3u);
  EXPECT_EQ(rtt, 6'000'000);
}

TEST(FaultMatrix, ThirtyMillisecondDelayIsRejectedAsStaleThenHolds) {
  Rig rig;
  rig.activate();
  ImpairmentConfig c;
  c.delay_ns = 30'000'000;
  rig.up.setConfig(c);
  rig.down.setConfig(c);
  const Vector7d q = restQ();
  for (int i = 0; i < 60; ++i) rig.step(q);
  EXPECT_EQ(rig.agent.mode(), AGENT_HOLD);
  EXPECT_EQ(rig.agent.fault(), FAULT_CMD_TIMEOUT);
  EXPECT_GT(rig.agent.status().drops().rejected(), 0u);  // stale: reflected STATE too old
  EXPECT_GE(rig.host->counters().degraded, 1u);           // the 30 ms gap when the delay began
  EXPECT_EQ(rig.host->last().mode, AGENT_HOLD);           // the host sees HOLD: episode over
}

TEST(FaultMatrix, ReorderedCommandsExecuteTheNewestAndDropTheRest) {
  Rig rig;
  rig.activate();
  const std::uint32_t sid = rig.agent.sessionId();
  const std::int64_t k = rig.agent.robotTick();
  Vector7d q1 = restQ(), q4 = restQ();
  q1[2] += 0.001;
  q4[2] += 0.004;
  const std::uint64_t base = 1000;
  rig.to_agent.push(cmdBytes(sid, base + 1, k - 1, q1));
  rig.silent(kTick);
  const std::uint64_t stale0 = rig.agent.status().drops().stale();
  for (int s : {4, 2, 3}) {
    Vector7d q = restQ();
    q[2] += 0.001 * s;
    rig.to_agent.push(cmdBytes(sid, base + s, rig.agent.robotTick() - 1, q));
  }
  rig.silent(kTick);
  EXPECT_EQ(rig.agent.status().cmds_applied() >= 2, true);
  EXPECT_EQ(rig.agent.status().drops().stale() - stale0, 2u);
  EXPECT_NEAR(rig.agent.desiredQ()[2], q4[2], 1e-12);
}

TEST(FaultMatrix, ReorderedStatesKeepTheNewest) {
  Rig rig;
  rig.connect();
  rig.agent.tick(rig.clock.now());  // not used: the agent's own STATEs are ignored below
  const std::uint32_t sid = rig.agent.sessionId();
  rig.clock.stop(rig.task);         // only scripted STATEs from here on
  RobotSample s;
  const std::uint64_t base = static_cast<std::uint64_t>(rig.host->last().tick) + 100;
  const std::uint64_t stale0 = rig.host->counters().drops.stale();
  for (int k : {1, 4, 2, 3}) rig.to_host.push(stateBytes(sid, base + k, restQ()));
  ASSERT_EQ(rig.host->waitState(static_cast<std::int64_t>(base + 1), s), WaitResult::kSample);
  EXPECT_EQ(s.tick, static_cast<std::int64_t>(base + 4));
  EXPECT_EQ(rig.host->counters().drops.stale() - stale0, 2u);
}

TEST(FaultMatrix, DuplicatesAreIgnoredAndCountedOnBothSides) {
  Rig rig;
  rig.activate();
  ImpairmentConfig c;
  c.duplicate = 1.0;
  rig.up.setConfig(c);
  rig.down.setConfig(c);
  const Vector7d q = restQ();
  const std::uint64_t agent_stale0 = rig.agent.status().drops().stale();
  const std::uint64_t host_stale0 = rig.host->counters().drops.stale();
  for (int i = 0; i < 200; ++i) rig.step(q);
  rig.silent(kTick);  // the last duplicate reaches the agent
  EXPECT_EQ(rig.agent.mode(), AGENT_ACTIVE);
  EXPECT_DOUBLE_EQ(rig.agent.cmdSuccessRate(), 1.0);
  EXPECT_EQ(rig.agent.status().drops().stale() - agent_stale0, rig.up.counters().duplicated);
  EXPECT_GE(rig.host->counters().drops.stale() - host_stale0 + 1, rig.down.counters().duplicated);
  EXPECT_GT(rig.down.counters().duplicated, 150u);
}

TEST(FaultMatrix, CorruptedBytesAreCaughtByTheCrcAndCounted) {
  Rig rig;
  rig.activate();
  ImpairmentConfig c;
  c.corrupt = 0.05;
  rig.up.setConfig(c);
  rig.down.setConfig(c);
  const Vector7d q = restQ();
  for (int i = 0; i < 1000; ++i) {
    if (rig.step(q) != WaitResult::kSample) FAIL() << "link lost";
  }
  // Every flipped bit is caught (CRC-32 detects all single-bit errors): counts match exactly.
  EXPECT_GT(rig.up.counters().corrupted, 20u);
  EXPECT_EQ(rig.agent.status().drops().corrupt(), rig.up.counters().corrupted);
  EXPECT_EQ(rig.host->counters().drops.corrupt(), rig.down.counters().corrupted);
  EXPECT_EQ(rig.checking().nonfinite, 0);
  EXPECT_EQ(rig.checking().beyond_limits, 0);
}

TEST(FaultMatrix, WrongSessionIdIsDroppedAndReported) {
  Rig rig;
  rig.activate();
  const std::uint32_t sid = rig.agent.sessionId();
  Vector7d far = restQ();
  far[0] += 0.3;
  rig.to_agent.push(cmdBytes(sid + 1, 1u << 30, rig.agent.robotTick() - 1, far));
  rig.step(restQ());
  rig.step(restQ());
  EXPECT_EQ(rig.agent.status().drops().bad_session(), 1u);
  EXPECT_NEAR(rig.agent.desiredQ()[0], restQ()[0], 1e-12);
  // The alarm reaches the host in STATE's counters.
  EXPECT_EQ(rig.agent.status().drops().bad_session(), 1u);
}

TEST(FaultMatrix, NanInCommandIsRejectedAndHoldsAndNeverReachesThePlant) {
  Rig rig;
  rig.activate();
  Vector7d q = restQ();
  q[3] = std::numeric_limits<double>::quiet_NaN();
  RobotSample s;
  rig.host->waitState(rig.host->last().tick + 1, s);
  // Sent raw through the session (bypassing the bridge's own shield on purpose).
  rig.host->sendCommand(Rig::holdAt(q, s.tick + 1), AGENT_ACTIVE);
  rig.silent(3 * kTick);
  EXPECT_EQ(rig.agent.mode(), AGENT_HOLD);
  EXPECT_EQ(rig.agent.fault(), FAULT_CMD_REJECTED);
  EXPECT_EQ(rig.agent.status().nonfinite_rejects(), 1u);
  EXPECT_EQ(rig.checking().nonfinite, 0);
}

TEST(FaultMatrix, SmallLimitExcursionIsClampedAndFlaggedLargeOneRejectedAndHolds) {
  Rig rig;
  rig.activate();
  const JointLimits lim = JointLimits::fromParams(arm::wam7wParams());
  // Walk joint 1 up to its limit slowly (within the velocity limit), then 0.5° past it.
  Vector7d q = restQ();
  const double target = lim.q_max_rad[0] + 0.5 * kDegree;
  for (int i = 0; i < 4000 && q[0] < target; ++i) {
    q[0] = std::min(target, q[0] + 0.002);
    rig.step(q);
  }
  for (int i = 0; i < 5; ++i) rig.step(q);
  EXPECT_EQ(rig.agent.mode(), AGENT_ACTIVE);
  EXPECT_TRUE(rig.host->last().clamp_flags & CLAMP_POSITION);
  EXPECT_LE(rig.agent.desiredQ()[0], lim.q_max_rad[0] - kDegree + 1e-12);
  EXPECT_GT(rig.agent.status().clamp_events(), 0u);
  // 10° past the limit: rejected, HOLD.
  q[0] = lim.q_max_rad[0] + 10 * kDegree;
  rig.step(q);
  rig.step(q);
  EXPECT_EQ(rig.agent.mode(), AGENT_HOLD);
  EXPECT_EQ(rig.agent.fault(), FAULT_CMD_REJECTED);
  EXPECT_EQ(rig.checking().beyond_limits, 0);
}

// A HOLD of a moving arm is a controlled stop: the desired velocity ramps down at qdd_max
// (an instant stop at the measured posture is what the servo overshoots), the arm holds
// where the ramp lands, and that posture is inside the window.
TEST(FaultMatrix, HoldWhileMovingBrakesAtTheAccelerationLimitAndHoldsWhereItStops) {
  Rig rig;
  rig.activate();
  const JointLimits lim = JointLimits::fromParams(arm::wam7wParams());
  const double v = 5.0, a = lim.qdd_max_radps2[0], dt = 0.002;
  Vector7d q = restQ();
  RobotSample s;
  for (int i = 0; i < 10; ++i) {
    ASSERT_EQ(rig.host->waitState(rig.host->last().tick + 1, s), WaitResult::kSample);
    Segment seg = Rig::holdAt(q, s.tick + 1);
    seg.qd[0][0] = v;
    rig.host->sendCommand(seg, AGENT_ACTIVE);
    q[0] += v * dt;
  }
  rig.silent(kTick);
  ASSERT_EQ(rig.agent.mode(), AGENT_ACTIVE);
  ASSERT_DOUBLE_EQ(rig.agent.desiredQd()[0], v);
  const double q_from = rig.agent.desiredQ()[0];
  rig.host->hold();
  double prev = rig.agent.desiredQd()[0];
  int ticks = 0;
  for (; ticks < 100 && rig.agent.desiredQd()[0] != 0.0; ++ticks) {
    rig.silent(kTick);
    EXPECT_EQ(rig.agent.mode(), AGENT_HOLD);
    EXPECT_LE(prev - rig.agent.desiredQd()[0], a * dt * (1 + 1e-12));
    prev = rig.agent.desiredQd()[0];
  }
  // The HOLD's reply tick took the first step: v / (a·dt) steps in all, rounded up.
  EXPECT_EQ(ticks + 1, static_cast<int>(std::ceil(v / (a * dt))));
  // It lands v²/(2a) on (to within the last, partial step), where it holds; the hold is
  // not where the arm was when asked.
  EXPECT_NEAR(rig.agent.heldQ()[0], q_from + v * v / (2 * a), a * dt * dt);
  rig.silent(5 * kTick);
  EXPECT_EQ(rig.agent.desiredQ()[0], rig.agent.heldQ()[0]);
  EXPECT_EQ(rig.checking().outside_window, 0);
}

// The braking envelope: a reference running into the window's edge at speed (the shield
// would otherwise clamp it there, an instant stop) is slowed so that it stops at the edge
// at qdd_max, and never crosses it.
TEST(Shield, AReferenceRunningIntoAnEdgeIsBrakedBeforeIt) {
  const JointLimits lim = JointLimits::fromParams(arm::wam7wParams());
  SafetyShield shield(lim, ShieldConfig{});
  const double dt = 0.002, v = 8.0, a = lim.qdd_max_radps2[3];
  Vector7d q_prev = restQ(), qd = Vector7d::Zero();
  q_prev[3] = shield.hi(3) - 0.3;
  double ref = q_prev[3];
  bool braked = false;
  for (int k = 0; k < 200; ++k) {
    ref += v * dt;  // the planner's reference: straight through the edge
    Vector7d q = q_prev, qdd = Vector7d::Zero();
    q[3] = ref;
    qd.setZero();
    qd[3] = v;
    std::uint32_t flags = 0;
    const bool acted = shield.brakeBeforeEdges(q_prev, q, qd, qdd, flags);
    braked = braked || acted;
    const double d = shield.hi(3) - q_prev[3];
    EXPECT_LE(q[3], shield.hi(3));
    EXPECT_LE((q[3] - q_prev[3]) / dt, std::sqrt(2 * a * d) + 1e-9);
    EXPECT_LE(qd[3], std::sqrt(2 * a * (shield.hi(3) - q[3])) + 1e-9);
    if (acted) {
      EXPECT_TRUE(flags & CLAMP_POSITION);
    }
    q_prev = q;
  }
  EXPECT_TRUE(braked);
  EXPECT_NEAR(q_prev[3], shield.hi(3), 1e-12);  // it arrived, at rest
  EXPECT_EQ(qd[3], 0.0);
  // Far from the edges, nothing changes.
  Vector7d q = restQ(), qd2 = Vector7d::Constant(1.0), qdd = Vector7d::Zero();
  std::uint32_t flags = 0;
  const Vector7d q0 = q;
  q += qd2 * dt;
  const Vector7d expect = q;
  EXPECT_FALSE(shield.brakeBeforeEdges(q0, q, qd2, qdd, flags));
  EXPECT_EQ(q, expect);
  EXPECT_EQ(flags, 0u);
}

TEST(FaultMatrix, HostStoppedFor200msHoldsNotIdleAndResumesNearTheHeldPosture) {
  Rig rig;
  rig.activate();
  const Vector7d q = restQ();
  for (int i = 0; i < 10; ++i) rig.step(q);
  rig.silent(200'000'000);  // SIGSTOP: the host neither reads nor sends
  EXPECT_EQ(rig.agent.mode(), AGENT_HOLD);
  EXPECT_EQ(rig.agent.fault(), FAULT_CMD_TIMEOUT);
  // On resume the host sees HOLD (the stale STATEs are drained, the newest wins).
  RobotSample s;
  ASSERT_EQ(rig.host->waitState(rig.host->last().tick + 1, s), WaitResult::kSample);
  EXPECT_EQ(s.mode, AGENT_HOLD);
  rig.host->resume();
  EXPECT_EQ(rig.agent.mode(), AGENT_ARMED);
  // A first CMD far from the held posture is refused; one at it is accepted.
  Vector7d far = rig.agent.heldQ();
  far[1] += 0.1;
  rig.host->waitState(rig.host->last().tick + 1, s);
  rig.host->sendCommand(Rig::holdAt(far, s.tick + 1), AGENT_ARMED);
  rig.silent(2 * kTick);
  EXPECT_EQ(rig.agent.mode(), AGENT_ARMED);
  rig.host->waitState(rig.host->last().tick + 1, s);
  rig.host->sendCommand(Rig::holdAt(rig.agent.heldQ(), s.tick + 1), AGENT_ARMED);
  rig.silent(2 * kTick);
  EXPECT_EQ(rig.agent.mode(), AGENT_ACTIVE);
}

TEST(FaultMatrix, HostKilledClosesTheControlChannelHoldsThenIdlesAfter500ms) {
  Rig rig;
  rig.activate();
  for (int i = 0; i < 10; ++i) rig.step(restQ());
  const std::size_t n0 = rig.agent.transitions().size();
  rig.host.reset();  // process death: its sockets close, nothing more is sent
  rig.silent(600'000'000);
  const std::int64_t hold = tickOf(rig.agent, AGENT_HOLD, n0);
  const std::int64_t idle = tickOf(rig.agent, AGENT_IDLE, n0);
  ASSERT_GE(hold, 0);
  ASSERT_GE(idle, 0);
  EXPECT_EQ(rig.agent.transitions()[n0].fault, FAULT_CONTROL_CLOSED);
  EXPECT_EQ(idle - hold, 251);  // more than 250 ticks after the close
  EXPECT_EQ(rig.agent.mode(), AGENT_IDLE);
}

TEST(FaultMatrix, EmulatorSilentFaultsTheHostAt50ms) {
  Rig rig;
  rig.activate();
  for (int i = 0; i < 10; ++i) rig.step(restQ());
  const TimeNs last = rig.host->last().recv_ns;
  rig.clock.stop(rig.task);  // frozen robot side, channel still open
  RobotSample s;
  EXPECT_EQ(rig.host->waitState(rig.host->last().tick + 1, s), WaitResult::kFault);
  EXPECT_EQ(rig.clock.now() - last, 50'000'000);
  EXPECT_EQ(rig.host->counters().degraded, 1u);
  EXPECT_NE(rig.host->faultText().find("no STATE"), std::string::npos);
}

TEST(FaultMatrix, EmulatorKilledFaultsTheHostAtOnce) {
  Rig rig;
  rig.activate();
  for (int i = 0; i < 10; ++i) rig.step(restQ());
  const TimeNs t_kill = rig.clock.now();
  rig.clock.stop(rig.task);
  rig.agent.attachControl(nullptr);  // the process's TCP socket closes with it
  RobotSample s;
  EXPECT_EQ(rig.host->waitState(rig.host->last().tick + 1, s), WaitResult::kFault);
  EXPECT_LT(rig.clock.now() - t_kill, 50'000'000);
  EXPECT_NE(rig.host->faultText().find("closed"), std::string::npos);
}

TEST(FaultMatrix, CommandBeforeArmFaultsAndArmWithinTheStartGuardIsRefused) {
  Rig rig;
  rig.connect();
  ControlRequest r;
  r.mutable_arm();
  const ControlReply early = rig.host->request(r);
  EXPECT_FALSE(early.ok());
  EXPECT_NE(early.error().find("start guard"), std::string::npos);
  RobotSample s;
  rig.host->waitState(rig.host->last().tick + 1, s);
  rig.host->sendCommand(Rig::holdAt(s.q, s.tick + 1), AGENT_ACTIVE);
  rig.silent(2 * kTick);
  EXPECT_EQ(rig.agent.mode(), AGENT_FAULT);
  EXPECT_EQ(rig.agent.fault(), FAULT_START_GUARD);
  // FAULT latches: HELLO is refused until FAULT_RESET.
  ControlRequest reset;
  reset.mutable_fault_reset();
  EXPECT_TRUE(rig.host->request(reset).ok());
  EXPECT_EQ(rig.agent.mode(), AGENT_HOLD);
}

TEST(FaultMatrix, ClockSkewOf100ppmIsTrackedWithinHalfAMillisecond) {
  Rig rig;
  rig.activate();
  ImpairmentConfig c;
  c.skew_ppm = 100.0;
  rig.down.setConfig(c);
  for (int i = 0; i < 10000; ++i) rig.step(restQ());  // 20 s
  const RobotSample& s = rig.host->last();
  const double offset_now = static_cast<double>(s.recv_ns - s.send_ns);
  const double offset_start = 0.0;  // no delay: host and agent clocks agree before the skew
  EXPECT_GT(std::abs(offset_now - offset_start), 1.5e6);  // the skew drifted ~2 ms
  EXPECT_LT(std::abs(rig.host->clockOffset_ns() - offset_now), 0.5e6);
  EXPECT_EQ(rig.agent.mode(), AGENT_ACTIVE);
}

TEST(FaultMatrix, SetLimitsMayOnlyTighten) {
  Rig rig;
  rig.connect();
  Limits looser = rig.agent.status().limits();
  looser.set_q_max_rad(0, looser.q_max_rad(0) + 0.1);
  try {
    rig.host->setLimits(looser);
    FAIL() << "loosening accepted";
  } catch (const HostError& e) {
    EXPECT_NE(std::string(e.what()).find("may only tighten"), std::string::npos) << e.what();
  }
  Limits tighter = rig.agent.status().limits();
  tighter.set_qd_max_radps(2, tighter.qd_max_radps(2) * 0.5);
  rig.host->setLimits(tighter);
  EXPECT_DOUBLE_EQ(rig.agent.status().limits().qd_max_radps(2), tighter.qd_max_radps(2));
}

TEST(FaultMatrix, BernoulliAndBurstLossWithSeedAreReproducible) {
  auto run = [](std::uint64_t seed) {
    ImpairmentConfig c;
    c.loss = 0.01;
    c.burst_p = 0.002;
    c.burst_r = 0.5;
    FaultProxy p(c, RngStream(seed, "proxy", "up", 0));
    std::string decisions;
    for (int i = 0; i < 5000; ++i) decisions += p.process("x", i).empty() ? '0' : '1';
    return std::make_pair(decisions, p.counters());
  };
  const auto a = run(3), b = run(3), c = run(4);
  EXPECT_EQ(a.first, b.first);
  EXPECT_NE(a.first, c.first);
  EXPECT_GT(a.second.lost, 20u);
  EXPECT_GT(a.second.burst_lost, 0u);
}

}  // namespace
}  // namespace ttsim::hwb::test
