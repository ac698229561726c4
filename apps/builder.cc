#include "apps/builder.h"

#include "engine/files.h"
#include "models/world/world.h"
#include "plugins/builtin/builtin.h"

namespace ttsim::app {

SimulationBuilder simulationBuilder() {
  return [](Simulation& sim, const LoadedScenario& sc) {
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
        default:
          throw ScenarioError({{sc.path, 0, 0,
                                "arm.backend = " +
                                    proto::ArmSection::Backend_Name(sc.scenario.arm().backend()) +
                                    ": expected SIMULATED (no other backend is built in)"}});
      }
    }
    models::addWorld(sim, sc, std::move(arm), services);
    const auto& registry = plugins::builtinRegistry();
    for (const auto& spec : sc.scenario.plugin()) {
      PluginArgs args{spec, sc.scenario, dirOf(sc.path)};
      args.services = &services;
      sim.add(registry.create(args));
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
