// Assembles the world models of a scenario into a simulation, in their fixed source order:
// launcher, ball, cameras (if configured), referee, tracer (if recording). The arm, once
// scenarios carry one, joins before the ball (it is the ball's racket source).
#pragma once

#include "engine/scenario.h"
#include "engine/simulation.h"

namespace ttsim::models {

/// @throws ScenarioError if the world's physics, serve or camera configuration is
///         inconsistent (reported against the scenario file).
void addWorld(Simulation& sim, const LoadedScenario& scenario);

}  // namespace ttsim::models
