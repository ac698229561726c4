#include "apps/builder.h"

#include "engine/files.h"
#include "hw_bridge/bridge_arm.h"
#include "hw_bridge/scenario_bridge.h"
#include "models/arm/arm_params.h"
#include "models/world/world.h"
#include "plugins/builtin/builtin.h"

namespace ttsim::app {

SimulationBuilder simulationBuilder(std::shared_ptr<hwb::HilSessionStats> hil) {
  return [hil](Simulation& sim, const LoadedScenario& sc) {
    // What the world lends to plugins. Plugins keep the objects they look up (owned by the
    // Simulation), not this directory, so it may end with the builder.
    Services services;
    models::ArmBinding arm;
    if (sc.scenario.has_arm()) {
      switch (sc.scenario.arm().backend()) {
        case proto::ArmSection::BACKEND_UNSPECIFIED:
        case proto::ArmSection::SIMULATED:
          arm = models::simulatedArm(sc);
          break;
        case proto::ArmSection::HW_BRIDGE: {
          // The real arm (or wam_emulator) behind the bridge; nothing else changes.
          std::unique_ptr<hwb::BridgeArm> bridge;
          try {
            bridge = hwb::makeBridgeArm("arm", sc.scenario.arm().bridge(), arm::wam7wParams(), hil);
          } catch (const std::invalid_argument& e) {
            throw ScenarioError({{sc.path, 0, 0, e.what()}});
          }
          arm.arm = bridge.get();
          arm.model = std::move(bridge);
          if (hil) {
            // The session's cycle budget: wall time of every handler, per component (out of
            // every digest; reported in hil_stats.json).
            const auto period = static_cast<TimeNs>(static_cast<double>(kNsPerSecond) /
                                                    arm::wam7wParams().control_rate_hz());
            sim.setHandlerTimer([hil, period, &sim](std::uint32_t c, std::string_view what,
                                                    std::int64_t ns) {
              const std::string who = c == 0 ? std::string("engine") : sim.components()[c - 1]->name();
              hil->addHandler(who + " " + std::string(what), ns, period);
            });
          }
          break;
        }
        default:
          throw ScenarioError({{sc.path, 0, 0,
                                "arm.backend = " +
                                    proto::ArmSection::Backend_Name(sc.scenario.arm().backend()) +
                                    ": expected SIMULATED or HW_BRIDGE"}});
      }
    }
    models::addWorld(sim, sc, std::move(arm), services);
    const auto& registry = plugins::builtinRegistry();
    for (const auto& spec : sc.scenario.plugin()) {
      PluginArgs args{spec, sc.scenario, dirOf(sc.path)};
      args.services = &services;
      try {
        sim.add(registry.create(args));
      } catch (const std::invalid_argument& e) {
        // A plugin's bad config is a scenario error (file, plugin, field; exit code 2).
        throw ScenarioError({{sc.path, 0, 0, "plugin " + spec.name() + " (" + spec.type() + "): " + e.what()}});
      }
    }
  };
}

ValidationEnv validationEnv() {
  ValidationEnv env;
  env.has_builtin_plugin = [](const std::string& type) {
    return plugins::builtinRegistry().has(type);
  };
  return env;
}

}  // namespace ttsim::app
