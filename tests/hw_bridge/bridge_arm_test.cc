// The bridge arm inside the engine, on manual time: it is clocked by the robot's samples,
// its commands reach the agent as segments, its episode rules end trials, and a recorded
// trial replays bit for bit from its samples alone (no robot, no network).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>

#include "engine/scenario.h"
#include "engine/simulation.h"
#include "engine/study.h"
#include "hw_bridge/bridge_arm.h"
#include "hw_bridge/emulator_plant.h"
#include "models/arm/trajectory.h"
#include "models/arm/wam_plant.h"
#include "tests/hw_bridge/rig.h"

namespace ttsim::hwb::test {
namespace {

// Commands a trajectory at t_start; optional hooks at given times (faults injected mid-trial).
class Commander final : public Component {
 public:
  Commander(arm::ArmInterface* arm, std::shared_ptr<const arm::JointTrajectory> traj, double t_s)
      : Component("commander"), arm_(arm), traj_(std::move(traj)), t_(t_s) {}
  void onTrialStart(EngineContext& ctx) override {
    if (traj_) ctx.scheduleAt(secondsToNs(t_), Phase::kDecide, [this](EngineContext&) {
      arm_->commandTrajectory(traj_, std::numeric_limits<double>::quiet_NaN());
    });
    for (auto& [t, fn] : hooks) ctx.scheduleAt(t, Phase::kDecide, [f = fn](EngineContext&) { f(); });
  }
  std::vector<std::pair<TimeNs, std::function<void()>>> hooks;

 private:
  arm::ArmInterface* arm_;
  std::shared_ptr<const arm::JointTrajectory> traj_;
  double t_;
};

// A trajectory that turns non-finite after t_bad (a broken planner).
class BrokenTrajectory final : public arm::JointTrajectory {
 public:
  BrokenTrajectory(Vector7d q, double t_bad) : q_(std::move(q)), t_bad_(t_bad) {}
  void evaluate(double t, Vector7d& q, Vector7d& qd, Vector7d& qdd) const override {
    q = q_;
    qd.setZero();
    qdd.setZero();
    if (t > t_bad_) q[4] = std::numeric_limits<double>::quiet_NaN();
  }
  double startTime_s() const override { return 0.0; }
  double endTime_s() const override { return 0.0; }  // the hitting configuration is fine

 private:
  Vector7d q_;
  double t_bad_;
};

LinkFactory rigFactory(Rig& rig, HilSessionStats* stats) {
  return [&rig, stats]() -> std::unique_ptr<RobotLink> {
    auto open = [&rig]() {
      rig.stream = std::make_unique<MemoryStream>(rig.clock);
      rig.agent.attachControl(rig.stream->endB());
      auto s = std::make_unique<HostSession>(rig.clock, rig.stream->endA(), rig.host_port);
      s->hello(0);
      return s;
    };
    return std::make_unique<LiveLink>(open, stats);
  };
}

BridgeArmConfig bridgeConfig() {
  BridgeArmConfig c;
  c.params = arm::wam7wParams();
  c.limits = JointLimits::fromParams(c.params);
  return c;
}

struct Engine {
  Engine(LinkFactory factory, std::shared_ptr<const arm::JointTrajectory> traj, double t_cmd,
         TimeNs timeout = 400'000'000) {
    SimulationConfig sc;
    sc.seed = 5;
    sc.trial_timeout_ns = timeout;
    sim = std::make_unique<Simulation>(sc);
    stats = std::make_shared<HilSessionStats>();
    bridge = &sim->add(std::make_unique<BridgeArm>("arm", bridgeConfig(), std::move(factory), stats));
    commander = &sim->add(std::make_unique<Commander>(bridge, std::move(traj), t_cmd));
  }
  proto::TrialRecord run(std::uint32_t index) {
    if (!assembled) sim->assemble();
    assembled = true;
    proto::TrialRecord r;
    sim->runTrial(index, r);
    return r;
  }
  std::unique_ptr<Simulation> sim;
  std::shared_ptr<HilSessionStats> stats;
  BridgeArm* bridge = nullptr;
  Commander* commander = nullptr;
  bool assembled = false;
};

double metric(const proto::TrialRecord& r, const std::string& name) {
  for (const auto& m : r.metric()) {
    if (m.name() == "arm." + name) return m.value();
  }
  return std::nan("");
}

std::shared_ptr<arm::QuinticTrajectory> stroke(double t0, double dur, double dq) {
  Vector7d q1 = restQ();
  q1[0] += dq;
  q1[3] -= dq;
  return std::make_shared<arm::QuinticTrajectory>(t0, dur, restQ(), q1);
}

// A replay engine: the same components, no live link at all.
proto::TrialRecord replay(const proto::TrialRecord& recorded,
                          std::shared_ptr<const arm::JointTrajectory> traj, double t_cmd,
                          std::vector<TimeNs> hook_times = {}, TimeNs timeout = 400'000'000) {
  Engine e(nullptr, std::move(traj), t_cmd, timeout);
  // The recorded run's hooks were timer events of its digest: the same timers, doing nothing.
  for (TimeNs t : hook_times) e.commander->hooks.push_back({t, [] {}});
  e.sim->assemble();
  e.assembled = true;
  for (const auto& c : e.sim->components()) c->prepareReplay(recorded);
  return e.run(recorded.index());
}

TEST(BridgeArm, MirrorFollowsTheStrokeTwoTicksLateAndReplaysBitForBit) {
  Rig rig;
  auto traj = stroke(0.02, 0.3, 0.4);
  Engine e(rigFactory(rig, nullptr), traj, 0.02);
  const proto::TrialRecord rec = e.run(0);
  const proto::HilRecord& h = rec.hil();
  ASSERT_EQ(h.tick_size(), 201);  // ticks 0..200 of a 0.4 s trial
  // Mirror plant: q(tick k) = the segment's point for tick k-1, i.e. the stroke at t_{k-1}.
  int checked = 0;
  for (int i = 0; i < h.tick_size(); ++i) {
    const double t = 0.002 * static_cast<double>(h.tick(i));
    if (t < 0.03 || t > 0.3) continue;
    Vector7d q, qd, qdd;
    traj->evaluate(t - 0.002, q, qd, qdd);
    for (int j = 0; j < kDof; ++j) ASSERT_NEAR(h.q(i * kDof + j), q[j], 1e-12) << "tick " << h.tick(i);
    ++checked;
  }
  EXPECT_GT(checked, 100);
  EXPECT_TRUE(rec.arm_stop().empty());
  EXPECT_EQ(rig.checking().nonfinite, 0);
  // Replay: the samples alone reproduce the digest.
  const proto::TrialRecord again = replay(rec, traj, 0.02);
  EXPECT_EQ(again.digest(), rec.digest());
  EXPECT_EQ(again.hil().SerializeAsString(), rec.hil().SerializeAsString());
}

TEST(BridgeArm, ConsecutiveTrialsHoldBetweenAndResume) {
  Rig rig;
  Engine e(rigFactory(rig, nullptr), stroke(0.02, 0.2, 0.2), 0.02, 300'000'000);
  const auto r0 = e.run(0);
  EXPECT_EQ(rig.agent.mode(), AGENT_HOLD);      // explicit HOLD between trials
  EXPECT_EQ(rig.agent.fault(), FAULT_HOST_REQUEST);
  // Trial 1 commands the same stroke, which starts at rest while the arm is at its end: the
  // bridge refuses it before sending (the agent would hold), the arm holds, the trial runs on.
  const auto r1 = e.run(1);
  EXPECT_TRUE(r0.arm_stop().empty());
  ASSERT_EQ(r1.arm_stop_size(), 1);
  EXPECT_NE(r1.arm_stop(0).text().find("neither continues"), std::string::npos) << r1.arm_stop(0).text();
  EXPECT_EQ(rig.agent.status().drops().rejected(), 0u);
  EXPECT_EQ(r1.hil().session_id(), r0.hil().session_id());  // one session, resumed
  EXPECT_EQ(r1.hil().tick_size(), 151);
}

TEST(BridgeArm, AnAgentIdleBetweenTrialsGetsANewSession) {
  Rig rig;
  Engine e(rigFactory(rig, nullptr), nullptr, 0.0, 100'000'000);
  const auto r0 = e.run(0);
  rig.silent(600'000'000);  // the study pauses; the agent's HOLD expires into IDLE
  EXPECT_EQ(rig.agent.mode(), AGENT_IDLE);
  const auto r1 = e.run(1);
  EXPECT_TRUE(r1.arm_stop().empty());
  EXPECT_NE(r1.hil().session_id(), r0.hil().session_id());
  EXPECT_EQ(r1.hil().tick_size(), 51);
}

TEST(BridgeArm, AgentHoldEndsTheEpisodeAndTheTrialReplays) {
  Rig rig;
  auto traj = stroke(0.02, 0.3, 0.3);
  Engine e(rigFactory(rig, nullptr), traj, 0.02);
  e.commander->hooks.push_back({100'000'000, [&rig] { rig.up.dropNext(11); }});
  const auto rec = e.run(0);
  ASSERT_EQ(rec.arm_stop_size(), 1);
  EXPECT_NE(rec.arm_stop(0).text().find("AGENT_HOLD (FAULT_CMD_TIMEOUT)"), std::string::npos)
      << rec.arm_stop(0).text();
  EXPECT_LT(rec.sim_time_s(), 0.2);  // ended early, not at the timeout
  EXPECT_EQ(replay(rec, traj, 0.02, {100'000'000}).digest(), rec.digest());
}

TEST(BridgeArm, LinkLossEndsTheTrialAndIsRecordedForReplay) {
  Rig rig;
  auto traj = stroke(0.02, 0.3, 0.3);
  Engine e(rigFactory(rig, nullptr), traj, 0.02);
  e.commander->hooks.push_back({100'000'000, [&rig] { rig.clock.stop(rig.task); }});
  const auto rec = e.run(0);
  ASSERT_TRUE(rec.hil().has_link_fault_after());
  EXPECT_NE(rec.hil().link_fault_text().find("no STATE for 50 ms"), std::string::npos);
  EXPECT_EQ(metric(rec, "hil_link_fault"), 1.0);
  EXPECT_EQ(replay(rec, traj, 0.02, {100'000'000}).digest(), rec.digest());
}

TEST(BridgeArm, NonFiniteCommandIsCaughtByTheHostAndNeverReachesTheAgent) {
  Rig rig;
  auto traj = std::make_shared<BrokenTrajectory>(restQ(), 0.1);
  Engine e(rigFactory(rig, nullptr), traj, 0.02);
  const auto rec = e.run(0);
  ASSERT_GE(rec.arm_stop_size(), 1);
  EXPECT_NE(rec.arm_stop(0).text().find("non-finite"), std::string::npos) << rec.arm_stop(0).text();
  EXPECT_EQ(rig.agent.status().nonfinite_rejects(), 0u);
  EXPECT_EQ(rig.agent.mode(), AGENT_HOLD);  // held between trials, never rejected
  EXPECT_EQ(rig.agent.fault(), FAULT_HOST_REQUEST);
  EXPECT_EQ(rig.checking().nonfinite, 0);
}

TEST(BridgeArm, LimitExcursionIsClampedByTheHostAndTheArmStaysInside) {
  Rig rig;
  const JointLimits lim = JointLimits::fromParams(arm::wam7wParams());
  Vector7d q1 = restQ();
  q1[1] = lim.q_max_rad[1] - 0.2 * kDegree;  // the hitting point is inside the limits...
  // ...but inside the stopping margin, so every point near the end is clamped by the host.
  auto traj = std::make_shared<arm::QuinticTrajectory>(0.02, 0.6, restQ(), q1);  // peak 7 rad/s
  Engine e(rigFactory(rig, nullptr), traj, 0.02, 800'000'000);
  const auto rec = e.run(0);
  EXPECT_TRUE(rec.arm_stop().empty()) << rec.arm_stop(0).text();
  EXPECT_GT(metric(rec, "hil_host_clamps"), 0.0);
  EXPECT_LT(metric(rec, "max_joint_limit_excess_rad"), -0.9 * kDegree);
  EXPECT_EQ(rig.checking().beyond_limits, 0);
}

TEST(BridgeArm, SimbodyPlantClosesTheLoopThroughPhysicsAndReplays) {
  Rig rig(std::make_unique<SimbodyPlant>(restQ()));
  auto traj = stroke(0.02, 0.25, 0.3);
  Engine e(rigFactory(rig, nullptr), traj, 0.02);
  const auto rec = e.run(0);
  const auto& h = rec.hil();
  const int last = h.tick_size() - 1;
  Vector7d q_end, target, qd, qdd;
  for (int j = 0; j < kDof; ++j) q_end[j] = h.q(last * kDof + j);
  traj->evaluate(1.0, target, qd, qdd);
  EXPECT_LT((q_end - target).norm(), 0.1 * (restQ() - target).norm());
  EXPECT_TRUE(rec.arm_stop().empty());
  EXPECT_EQ(replay(rec, traj, 0.02).digest(), rec.digest());
}

// The study path: runStudy writes the robot samples into log.ttlog with every trial, and
// replayLog (what `ttsim replay` runs) hands them back to the bridge: identical, no robot.
TEST(BridgeArm, StudyLogReplaysWithoutTheRobot) {
  Rig rig;
  Vector7d q1 = restQ();
  q1[0] += 0.2;
  auto out = std::make_shared<arm::QuinticTrajectory>(0.02, 0.1, restQ(), q1);
  int live_links = 0;
  auto builder = [&](bool live) -> SimulationBuilder {
    return [&, live](Simulation& sim, const LoadedScenario&) {
      LinkFactory f = live ? rigFactory(rig, nullptr) : LinkFactory();
      if (live) ++live_links;
      auto& b = sim.add(std::make_unique<BridgeArm>("arm", bridgeConfig(), f, nullptr));
      // Strokes planned from the posture the arm reports, out on even trials, back on odd.
      sim.add(std::make_unique<Commander>(&b, nullptr, 0.0));
      auto* c = static_cast<Commander*>(sim.components().back().get());
      c->hooks.push_back({20'000'000, [&b, q1] {
        const Vector7d q0 = b.state().q_rad;
        const Vector7d target = (q0 - restQ()).norm() < 0.1 ? q1 : restQ();
        b.commandTrajectory(std::make_shared<arm::QuinticTrajectory>(0.02, 0.1, q0, target));
      }});
    };
  };
  const LoadedScenario sc = loadScenarioText(
      "schema_version: 1\nname: \"bridge study\"\nengine { trial_timeout_s: 0.2 }\n"
      "study { phase { name: \"hil\" trials: 4 } }\n",
      "bridge_study.pbtxt");
  StudyOptions opt;
  opt.seed = 3;
  opt.out_dir = ::testing::TempDir() + "hwb_study_" + std::to_string(::getpid());
  const StudyResult r = runStudy(sc, builder(true), opt);
  EXPECT_EQ(r.summary.trials(), 4u);
  const ReplayResult rep = replayLog(opt.out_dir + "/log.ttlog", builder(false), {});
  EXPECT_TRUE(rep.identical) << rep.message;
  EXPECT_EQ(rep.trials_compared, 4u);
  EXPECT_EQ(live_links, 1);
  (void)out;
}

TEST(BridgeArm, ReplayRefusesATrialWithoutSamples) {
  Engine e(nullptr, nullptr, 0.0);
  proto::TrialRecord empty;
  EXPECT_THROW(e.bridge->prepareReplay(empty), std::runtime_error);
}

TEST(BridgeArm, RacketFromTheDhChainMatchesSimbody) {
  Rig rig;
  BridgeArm bridge("arm", bridgeConfig(), rigFactory(rig, nullptr), nullptr);
  arm::WamPlant plant(arm::wam7wParams());
  RngStream rng(1, "racket", "q", 0);
  const JointLimits lim = JointLimits::fromParams(arm::wam7wParams());
  for (int n = 0; n < 50; ++n) {
    Vector7d q, qd;
    for (int i = 0; i < kDof; ++i) {
      q[i] = rng.uniform(lim.q_min_rad[i], lim.q_max_rad[i]);
      qd[i] = rng.uniform(-2.0, 2.0);
    }
    const arm::RacketState a = bridge.racketState(q, qd), b = plant.racketState(q, qd);
    EXPECT_LT((a.p_W_m - b.p_W_m).norm(), 1e-9);
    EXPECT_LT((a.n_W - b.n_W).norm(), 1e-9);
    EXPECT_LT((a.v_W_mps - b.v_W_mps).norm(), 1e-9);
    EXPECT_LT((a.w_W_radps - b.w_W_radps).norm(), 1e-9);
  }
}

}  // namespace
}  // namespace ttsim::hwb::test
