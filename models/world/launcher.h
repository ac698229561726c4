// Ball launcher: serves one ball per trial, aimed at a seeded point of its bounce area.
//
// UNIFORM_AREA: the bounce point b is uniform over `bounce_area` (on the robot's court) and
// the flight time T to it uniform over `flight_time_s`. For a drag-free ball the launch
// velocity follows in closed form, v0 = (b − p0)/T − ½·g·T (g = (0, 0, −g)), so the serve
// lands on b exactly. Draws come from the stream (seed, "launcher", "serve", trial).
#pragma once

#include "engine/simulation.h"
#include "models/world/ballistic_ball.h"
#include "scenario.pb.h"

namespace ttsim::models {

class Launcher final : public Component {
 public:
  Launcher(std::string name, const proto::Scenario& scenario, BallisticBall& ball);

  void onTrialStart(EngineContext& ctx) override;

  struct Serve {
    BallisticBall::Vec3 p0, v0, aim;
    double flight_time_s;
  };
  /// Sample the serve of the current trial (exposed for tests).
  Serve sample(RngStream& rng) const;

 private:
  proto::Launcher cfg_;
  TableGeometry geo_;
  double g_;
  double radius_;
  BallisticBall& ball_;
};

}  // namespace ttsim::models
