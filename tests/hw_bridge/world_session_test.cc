// The full hardware-in-the-loop world on manual time: the scenario of the 60 s session
// (scenarios/hil/emulator_60s.pbtxt: launcher, cameras, EKF, analytic player hitting balls)
// with the bridge arm linked to an in-process agent over the Simbody WAM, stepped by a
// LockstepClock. Nothing is wall-clock, so the run is deterministic and what the live
// session showed (the emulated arm carried past a joint limit) is reproduced offline.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <string>

#include "engine/files.h"
#include "engine/pacer.h"
#include "engine/scenario.h"
#include "engine/study.h"
#include "hw_bridge/bridge_arm.h"
#include "hw_bridge/emulator_plant.h"
#include "models/arm/arm_params.h"
#include "models/world/world.h"
#include "plugins/builtin/builtin.h"
#include "tests/hw_bridge/rig.h"

namespace ttsim::hwb::test {
namespace {

LinkFactory rigFactory(Rig& rig) {
  return [&rig]() -> std::unique_ptr<RobotLink> {
    auto open = [&rig]() {
      rig.stream = std::make_unique<MemoryStream>(rig.clock);
      rig.agent.attachControl(rig.stream->endB());
      auto s = std::make_unique<HostSession>(rig.clock, rig.stream->endA(), rig.host_port);
      s->hello(0);
      return s;
    };
    return std::make_unique<LiveLink>(open, nullptr);
  };
}

// Wall time per component's handlers (what runs between a STATE and its CMD).
struct Profile {
  std::map<std::string, DurationStats> by_component;
  std::map<std::string, std::uint64_t> over_1ms;
};

// apps/builder.cc with the bridge arm on the rig instead of sockets.
SimulationBuilder rigBuilder(Rig* rig, Profile* profile = nullptr) {
  return [rig, profile](Simulation& sim, const LoadedScenario& sc) {
    if (profile) {
      sim.setHandlerTimer([profile, &sim](std::uint32_t c, std::string_view what, std::int64_t ns) {
        const std::string name =
            (c == 0 ? std::string("engine") : sim.components()[c - 1]->name()) + " " + std::string(what);
        profile->by_component[name].add(ns);
        if (ns > 1'000'000) ++profile->over_1ms[name];
      });
    }
    Services services;
    models::ArmBinding binding;
    BridgeArmConfig bc;
    bc.params = arm::wam7wParams();
    bc.limits = JointLimits::fromParams(bc.params);
    auto bridge = std::make_unique<BridgeArm>("arm", bc, rig ? rigFactory(*rig) : LinkFactory(),
                                              nullptr);
    binding.arm = bridge.get();
    binding.model = std::move(bridge);
    models::addWorld(sim, sc, std::move(binding), services);
    for (const auto& spec : sc.scenario.plugin()) {
      PluginArgs args{spec, sc.scenario, dirOf(sc.path)};
      args.services = &services;
      sim.add(plugins::builtinRegistry().create(args));
    }
  };
}

double metric(const proto::TrialRecord& r, const std::string& name) {
  for (const auto& m : r.metric()) {
    if (m.name() == name) return m.value();
  }
  return std::nan("");
}

// Every trial of the 60 s session's world stays inside the joint limits: the measured
// posture of every robot sample (the bridge's max_joint_limit_excess_rad), the measured
// velocity, and every desired state the agent handed its plant (inside the shield's window).
TEST(HilWorld, TheSessionsWorldNeverCarriesTheArmPastAJointLimit) {
  const char* n_env = std::getenv("TTSIM_HIL_WORLD_TRIALS");
  const std::uint32_t limit = n_env ? static_cast<std::uint32_t>(std::atoi(n_env)) : 0;
  Rig rig(std::make_unique<SimbodyPlant>(restQ()));
  const LoadedScenario sc =
      loadScenarioFile(TTSIM_SOURCE_DIR "/scenarios/hil/emulator_60s.pbtxt", {});
  StudyOptions opt;
  opt.seed = sc.scenario.seed();
  opt.max_trials = limit;  // 0: all 42 trials, the whole 60 s session
  std::uint32_t trials = 0;
  for (const auto& ph : sc.scenario.study().phase()) trials += ph.trials();
  if (limit > 0) trials = std::min(trials, limit);
  opt.out_dir = ::testing::TempDir() + "hil_world_" + std::to_string(::getpid());
  const JointLimits lim = JointLimits::fromParams(arm::wam7wParams());
  int hits = 0;
  double worst_excess = -1.0, worst_qd = 0.0;
  opt.on_trial = [&](const proto::TrialRecord& r) {
    const double excess = metric(r, "arm.max_joint_limit_excess_rad");
    worst_excess = std::max(worst_excess, excess);
    EXPECT_LT(excess, 0.0) << "trial " << r.index() << " measured posture past a joint limit by "
                           << excess << " rad";
    const auto& h = r.hil();
    for (int s = 0; s < h.tick_size(); ++s) {
      for (int j = 0; j < kDof; ++j) {
        worst_qd = std::max(worst_qd, std::abs(h.qd(s * kDof + j)) / lim.qd_max_radps[j]);
      }
    }
    if (r.outcome() == proto::RETURNED_ON) ++hits;
  };
  Profile profile;
  const StudyResult res = runStudy(sc, rigBuilder(&rig, &profile), opt);
  // Handler wall times (information for the cycle budget; not asserted: timing is the
  // machine's, and tests assert behaviour).
  for (const auto& [name, d] : profile.by_component) {
    std::printf("  %-28s n %7llu  p50 %7.1f us  p99 %7.1f us  max %8.1f us  >1 ms %llu\n",
                name.c_str(), static_cast<unsigned long long>(d.count()), d.quantile(0.5) / 1e3,
                d.quantile(0.99) / 1e3, d.max() / 1e3,
                static_cast<unsigned long long>(profile.over_1ms[name]));
  }
  EXPECT_EQ(res.summary.trials(), trials);
  EXPECT_EQ(rig.checking().nonfinite, 0);
  EXPECT_EQ(rig.checking().outside_window, 0) << "desired states outside the shield's window";
  EXPECT_EQ(rig.checking().too_fast, 0) << "desired velocities above qd_max";
  // The arm the player drives really plays (a session that never swings proves nothing).
  EXPECT_GT(hits, static_cast<int>(trials) / 3);
  // Measured joint speed: the desired never exceeds qd_max; the plant tracks it closely.
  EXPECT_LT(worst_qd, 1.1) << "max |qd| / qd_max over all samples";
  std::printf("hil world: %u trials, %d returned, worst limit excess %.4f rad, worst |qd|/qd_max %.3f\n",
              trials, hits, worst_excess, worst_qd);
  // The session replays without the robot.
  const ReplayResult rep = replayLog(opt.out_dir + "/log.ttlog", rigBuilder(nullptr), {});
  EXPECT_TRUE(rep.identical) << rep.message;
}

}  // namespace
}  // namespace ttsim::hwb::test
