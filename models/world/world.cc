#include "models/world/world.h"

#include "models/world/ballistic_ball.h"
#include "models/world/launcher.h"
#include "models/world/referee.h"
#include "models/world/tracer.h"

namespace ttsim::models {

void addWorld(Simulation& sim, const LoadedScenario& sc) {
  const auto& s = sc.scenario;
  // The ball is declared before the launcher needs it, but the launcher is source 1 so its
  // serve at t = 0 precedes anything else at that instant.
  auto ball = std::make_unique<BallisticBall>("ball", s.world());
  BallisticBall* ball_ptr = ball.get();
  sim.add(std::make_unique<Launcher>("launcher", s, *ball_ptr));
  sim.add(std::move(ball));
  sim.add(std::make_unique<Referee>("referee", s));
  if (s.recording().trace_rate_hz() > 0) {
    sim.add(std::make_unique<Tracer>("tracer", s.recording(), *ball_ptr));
  }
}

}  // namespace ttsim::models
