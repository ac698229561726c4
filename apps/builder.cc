#include "apps/builder.h"

#include "engine/files.h"
#include "models/world/world.h"
#include "plugins/builtin/builtin.h"

namespace ttsim::app {

SimulationBuilder simulationBuilder() {
  return [](Simulation& sim, const LoadedScenario& sc) {
    models::addWorld(sim, sc);
    const auto& registry = plugins::builtinRegistry();
    for (const auto& spec : sc.scenario.plugin()) {
      sim.add(registry.create({spec, sc.scenario, dirOf(sc.path)}));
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
