#include "apps/builder.h"

#include "models/world/world.h"
#include "plugins/builtin/builtin.h"

namespace ttsim::app {

namespace {
std::string dirOf(const std::string& path) {
  const auto pos = path.find_last_of('/');
  return pos == std::string::npos ? std::string(".") : path.substr(0, pos);
}
}  // namespace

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
