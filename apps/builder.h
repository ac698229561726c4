// How the ttsim app assembles a simulation: world models, then plugins in scenario order.
#pragma once

#include "engine/study.h"

namespace ttsim::app {

/// The SimulationBuilder for the linked-in models and built-in plugins.
SimulationBuilder simulationBuilder();
/// Validation hooks for what is linked in (plugin types).
ValidationEnv validationEnv();

}  // namespace ttsim::app
