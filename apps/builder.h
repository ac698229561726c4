// How the ttsim app assembles a simulation: world models, then plugins in scenario order.
#pragma once

#include <memory>

#include "engine/study.h"

namespace ttsim::hwb {
struct HilSessionStats;
}

namespace ttsim::app {

/// The SimulationBuilder for the linked-in models and built-in plugins. A hardware-bridge
/// arm (arm.backend HW_BRIDGE) reports its session's wall-clock figures into `hil`, if given.
SimulationBuilder simulationBuilder(std::shared_ptr<hwb::HilSessionStats> hil = nullptr);
/// Validation hooks for what is linked in (plugin types).
ValidationEnv validationEnv();

}  // namespace ttsim::app
