// The slower suite: real sockets on loopback against the wam_emulator process, in real time
// (hil_style.md A.11.2: "a second, slower suite in real time on loopback to catch scheduling
// problems"). Process death on either side is real: SIGKILL.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "engine/simulation.h"
#include "hw_bridge/bridge_arm.h"
#include "models/arm/arm_params.h"
#include "models/arm/trajectory.h"
#include "tests/hw_bridge/rig.h"

extern char** environ;

namespace ttsim::hwb::test {
namespace {

struct Emulator {
  explicit Emulator(const std::string& tag, std::vector<std::string> extra = {}) {
    port_file = ::testing::TempDir() + "hwb_ports_" + tag + "_" + std::to_string(::getpid());
    out_file = port_file + ".out";
    std::remove(port_file.c_str());
    std::vector<std::string> args = {TTSIM_WAM_EMULATOR, "--port-file", port_file, "--duration-s", "3600"};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    EXPECT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);
    for (int i = 0; i < 500; ++i) {
      std::ifstream f(port_file);
      if (f >> control_port >> udp_port) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ADD_FAILURE() << "wam_emulator did not write " << port_file;
  }
  ~Emulator() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
  // Stop it cleanly and return what it printed.
  std::string stop() {
    ::kill(pid, SIGTERM);
    ::waitpid(pid, nullptr, 0);
    pid = -1;
    std::ifstream f(out_file);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }
  pid_t pid = -1;
  std::string port_file, out_file;
  std::uint16_t control_port = 0, udp_port = 0;
};

// Even trials stroke to the end posture of `out`, odd trials to that of `back`, each planned
// from the posture the arm reports (as a planner would): a trial cut short by a HOLD does not
// leave the next stroke starting somewhere else.
class Commander final : public Component {
 public:
  Commander(arm::ArmInterface* arm, std::shared_ptr<const arm::JointTrajectory> out,
            std::shared_ptr<const arm::JointTrajectory> back)
      : Component("commander"), arm_(arm), out_(std::move(out)), back_(std::move(back)) {}
  void onTrialStart(EngineContext& ctx) override {
    auto t = (ctx.trial() % 2 == 0 || !back_) ? out_ : back_;
    ctx.scheduleAt(20'000'000, Phase::kDecide, [this, t](EngineContext& c) {
      Vector7d q1, qd, qdd;
      t->evaluate(t->endTime_s(), q1, qd, qdd);
      arm_->commandTrajectory(std::make_shared<arm::QuinticTrajectory>(
                                  c.nowSeconds(), t->endTime_s() - t->startTime_s(),
                                  arm_->state().q_rad, q1),
                              std::nan(""));
    });
  }

 private:
  arm::ArmInterface* arm_;
  std::shared_ptr<const arm::JointTrajectory> out_, back_;
};

BridgeArmConfig bridgeConfig() {
  BridgeArmConfig c;
  c.params = arm::wam7wParams();
  c.limits = JointLimits::fromParams(c.params);
  return c;
}

std::unique_ptr<Simulation> makeSim(LinkFactory f, std::shared_ptr<HilSessionStats> stats,
                                    std::shared_ptr<const arm::JointTrajectory> traj,
                                    std::shared_ptr<const arm::JointTrajectory> back = nullptr) {
  SimulationConfig sc;
  sc.seed = 9;
  sc.trial_timeout_ns = 500'000'000;
  auto sim = std::make_unique<Simulation>(sc);
  auto& b = sim->add(std::make_unique<BridgeArm>("arm", bridgeConfig(), std::move(f), stats));
  sim->add(std::make_unique<Commander>(&b, std::move(traj), std::move(back)));
  sim->assemble();
  return sim;
}

TEST(Loopback, PacedSessionAgainstTheSimbodyEmulatorReplaysBitForBit) {
  Emulator emu("paced");
  auto stats = std::make_shared<HilSessionStats>();
  Vector7d q1 = restQ();
  q1[0] += 0.3;
  q1[3] -= 0.3;
  auto traj = std::make_shared<arm::QuinticTrajectory>(0.02, 0.3, restQ(), q1);
  auto back = std::make_shared<arm::QuinticTrajectory>(0.02, 0.3, q1, restQ());
  // One 0.5 s trial in ctest; TTSIM_HIL_SESSION_S=60 makes it a 60 s session (120 trials).
  const char* env = std::getenv("TTSIM_HIL_SESSION_S");
  const int trials = env ? std::max(1, static_cast<int>(std::atof(env) / 0.5)) : 1;
  std::vector<proto::TrialRecord> recs;
  std::uint64_t samples = 0, skipped_before = 0;
  {
    auto sim = makeSim(socketLinkFactory("127.0.0.1", emu.control_port, "127.0.0.1", {}, stats.get()),
                       stats, traj, back);
    for (int i = 0; i < trials; ++i) {
      recs.emplace_back();
      skipped_before = stats->skipped_ticks;
      samples = stats->samples;
      sim->runTrial(static_cast<std::uint32_t>(i), recs.back());
    }
  }
  std::printf("%d trial(s) of 0.5 s\n%s", trials, stats->str().c_str());
  ASSERT_EQ(stats->link_faults, 0u) << stats->str();
  double max_excess = -1.0;
  for (const auto& r : recs) {
    for (const auto& m : r.metric()) {
      if (m.name() == "arm.max_joint_limit_excess_rad") max_excess = std::max(max_excess, m.value());
    }
  }
  std::printf("largest joint-limit excess over the session: %.4f rad (negative: inside)\n", max_excess);
  EXPECT_LT(max_excess, 0.0);
  if (env) {
    // The bound stated for a long session on this machine (README): STATE arrival jitter p99
    // within one period, its max below the host's 50 ms fault threshold, no host deadline
    // missed (each CMD sent within a period of its STATE), no episode stopped by the robot.
    EXPECT_LE(stats->arrival_jitter.quantile(0.99), 2'000'000);
    EXPECT_LT(stats->arrival_jitter.max(), 50'000'000);
    EXPECT_EQ(stats->missed_deadlines, 0u);
    EXPECT_EQ(stats->episode_stops, 0u) << stats->str();
  }
  const auto& h = recs.back().hil();
  EXPECT_GT(h.tick_size(), 200);
  // Every engine tick is a robot sample or a skipped one: the robot clocked the trial.
  EXPECT_EQ(static_cast<std::uint64_t>(h.tick(h.tick_size() - 1)) + 1,
            static_cast<std::uint64_t>(h.tick_size()) + (stats->skipped_ticks - skipped_before));
  (void)samples;
  // Replay without the emulator: same digests, trial after trial.
  auto replay = makeSim(nullptr, nullptr, traj, back);
  for (const auto& rec : recs) {
    for (const auto& c : replay->components()) c->prepareReplay(rec);
    proto::TrialRecord again;
    replay->runTrial(rec.index(), again);
    ASSERT_EQ(again.digest(), rec.digest()) << "trial " << rec.index();
  }
  const std::string out = emu.stop();
  EXPECT_NE(out.find("AGENT_CONNECTED -> AGENT_ARMED"), std::string::npos) << out;
}

TEST(Loopback, EmulatorKilledFaultsTheHost) {
  Emulator emu("kill_emu");
  MonotonicClock clock;
  UdpPort udp("127.0.0.1", 0);
  HostSession host(clock, TcpChannel::connect("127.0.0.1", emu.control_port, kNsPerSecond), udp);
  const HelloReply hello = host.hello(udp.localPort());
  udp.connectTo("127.0.0.1", static_cast<std::uint16_t>(hello.udp_port()));
  host.arm();
  RobotSample s;
  for (int i = 0; i < 100; ++i) {
    ASSERT_EQ(host.waitState(host.last().tick + 1, s), WaitResult::kSample);
    host.sendCommand(Rig::holdAt(s.q, s.tick + 1), i == 0 ? AGENT_ARMED : AGENT_ACTIVE);
  }
  const TimeNs t_kill = clock.now();
  ::kill(emu.pid, SIGKILL);
  ::waitpid(emu.pid, nullptr, 0);
  emu.pid = -1;
  WaitResult r = WaitResult::kSample;
  while (r == WaitResult::kSample) r = host.waitState(host.last().tick + 1, s);
  const double ms = static_cast<double>(clock.now() - t_kill) / 1e6;
  std::printf("host FAULT %.2f ms after SIGKILL: %s\n", ms, host.faultText().c_str());
  EXPECT_TRUE(host.faulted());
  // The rule is 50 ms of silence (the closed socket is usually seen at once); the slack is
  // for scheduling on a loaded machine.
  EXPECT_LT(ms, 50.0 + 200.0);
}

TEST(Loopback, HostKilledHoldsThenIdlesAfter500ms) {
  Emulator emu("kill_host", {"--plant", "mirror"});
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The host process: connect, arm, command until killed.
    ::close(ready[0]);
    try {
      MonotonicClock clock;
      UdpPort udp("127.0.0.1", 0);
      HostSession host(clock, TcpChannel::connect("127.0.0.1", emu.control_port, kNsPerSecond), udp);
      const HelloReply hello = host.hello(udp.localPort());
      udp.connectTo("127.0.0.1", static_cast<std::uint16_t>(hello.udp_port()));
      host.arm();
      RobotSample s;
      for (std::int64_t i = 0;; ++i) {
        if (host.waitState(host.last().tick + 1, s) != WaitResult::kSample) ::_exit(3);
        host.sendCommand(Rig::holdAt(s.q, s.tick + 1), s.mode == AGENT_ARMED ? AGENT_ARMED : AGENT_ACTIVE);
        if (i == 50) (void)!::write(ready[1], "x", 1);
      }
    } catch (...) {
      ::_exit(2);
    }
  }
  ::close(ready[1]);
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  const std::string out = emu.stop();
  const std::regex hold(R"(tick (\d+): AGENT_ACTIVE -> AGENT_HOLD \(FAULT_CONTROL_CLOSED\))");
  // Both rungs expire together (HOLD for 250 ticks, channel closed for 250 ticks).
  const std::regex idle(R"(tick (\d+): AGENT_HOLD -> AGENT_IDLE \(FAULT_(HOLD_EXPIRED|CONTROL_CLOSED)\))");
  std::smatch mh, mi;
  ASSERT_TRUE(std::regex_search(out, mh, hold)) << out;
  ASSERT_TRUE(std::regex_search(out, mi, idle)) << out;
  EXPECT_EQ(std::stoll(mi[1]) - std::stoll(mh[1]), 251) << out;  // IDLE 500 ms after the close
}

}  // namespace
}  // namespace ttsim::hwb::test
