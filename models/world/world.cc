#include "models/world/world.h"

#include <stdexcept>

#include "models/ball/ball_model.h"
#include "models/ball/camera.h"
#include "models/world/launcher.h"
#include "models/world/referee.h"
#include "models/world/tracer.h"

namespace ttsim::models {

void addWorld(Simulation& sim, const LoadedScenario& sc) {
  const auto& s = sc.scenario;
  // Configuration problems the scenario loader cannot see (they need the ball's own
  // geometry and equations) are still bad input: exit 2, naming the scenario.
  auto bad = [&](const std::string& what, const std::exception& e) {
    return ScenarioError({{sc.path, 0, 0, what + ": " + e.what()}});
  };
  std::unique_ptr<ball::BallModel> ball_model;
  try {
    ball_model = std::make_unique<ball::BallModel>(
        ball::ballConfigFromWorld(s.world(), s.world().ball_model()), "ball");
  } catch (const std::invalid_argument& e) {
    throw bad("world.ball_model", e);
  }
  ball::BallModel& ball = *ball_model;
  // The launcher is source 1, so its serve at t = 0 precedes anything else at that instant.
  try {
    sim.add(std::make_unique<Launcher>("launcher", s, ball));
  } catch (const std::exception& e) {
    throw bad("launcher", e);
  }
  sim.add(std::move(ball_model));
  if (s.has_cameras()) {
    proto::CameraSystemConfig cams = ball::CameraRig::defaultConfig(ball.table());
    if (s.cameras().camera_size() > 0) cams.clear_camera();
    cams.MergeFrom(s.cameras());
    try {
      sim.add(std::make_unique<ball::CameraSystem>(cams, ball, "cameras"));
    } catch (const std::invalid_argument& e) {
      throw bad("cameras", e);
    }
  }
  sim.add(std::make_unique<Referee>("referee", s));
  if (s.recording().trace_rate_hz() > 0) {
    sim.add(std::make_unique<Tracer>("tracer", s.recording(), ball));
  }
}

}  // namespace ttsim::models
