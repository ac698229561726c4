#include "plugins/builtin/builtin.h"

#include "plugins/builtin/landing_map.h"
#include "plugins/builtin/rally.h"
#include "plugins/estimation/ball_estimator.h"
#include "plugins/momp_agent/momp_agent.h"
#include "plugins/player/analytic_player.h"

namespace ttsim::plugins {

void registerBuiltins(PluginRegistry& r) {
  r.add("landing_map", "maps the serve's bounce points over the robot's court (observer)",
        [](const PluginArgs& a) { return std::make_unique<LandingMap>(a); });
  r.add("rally", "rallies against a human-like opponent who returns the robot's good shots",
        [](const PluginArgs& a) { return std::make_unique<Rally>(a); });
  estimation::registerEstimationPlugins(r);
  player::registerPlayerPlugins(r);
  momp_agent::registerMompAgentPlugin(r);
}

const PluginRegistry& builtinRegistry() {
  static const PluginRegistry registry = [] {
    PluginRegistry r;
    registerBuiltins(r);
    return r;
  }();
  return registry;
}

}  // namespace ttsim::plugins
