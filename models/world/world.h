// Assembles the world models of a scenario into a simulation, in their fixed source order:
// launcher, arm and its racket link (if the scenario has an arm), ball, cameras (if configured),
// oracle (if configured), referee, tracer (if recording). The arm is declared before the ball: the engine advances it first to its next
// control tick, and the ball then finds racket contacts over that step (DESIGN.md
// "Co-simulation step").
#pragma once

#include <memory>

#include "engine/scenario.h"
#include "engine/services.h"
#include "engine/simulation.h"
#include "models/arm/arm_interface.h"

namespace ttsim::models {

/// The arm a world is built with: the model the engine advances, and the same object seen as
/// the arm interface (the simulated WAM, or the hardware bridge).
struct ArmBinding {
  std::unique_ptr<ContinuousModel> model;
  arm::ArmInterface* arm = nullptr;
};

/// The simulated WAM of a scenario's `arm {}` section (embedded wam7w parameters, the
/// world's table for the guard).
/// @throws ScenarioError if the section is inconsistent with the arm (e.g. a posture outside
///         the joint limits).
ArmBinding simulatedArm(const LoadedScenario& scenario);

/// Adds the world; `arm` may be empty (no arm). What plugins may use of it (the arm as
/// "arm") is provided into `services`.
/// @throws ScenarioError if the world's physics, serve or camera configuration is
///         inconsistent (reported against the scenario file).
void addWorld(Simulation& sim, const LoadedScenario& scenario, ArmBinding arm,
              Services& services);

/// As above, with the simulated arm if the scenario has an `arm {}` section (tests, tools).
void addWorld(Simulation& sim, const LoadedScenario& scenario);

}  // namespace ttsim::models
