// Assembles the world models of a scenario into a simulation, in their fixed source order:
// launcher, ball, referee, then the tracer if recording is on (the arm will join before the ball).
#pragma once

#include "engine/scenario.h"
#include "engine/simulation.h"

namespace ttsim::models {

void addWorld(Simulation& sim, const LoadedScenario& scenario);

}  // namespace ttsim::models
