// Ball launcher: serves one ball per trial into the true (CVODE) ball model.
//
// Modes (engine/proto/scenario.proto, Launcher.Mode):
// - the paper's settings (PAPER_SIMULATION, OSCILLATING_LAUNCHER, FIXED_LAUNCHER,
//   HUMAN_OPPONENT): models/ball/serve.h samples the bounce point over the setting's area and
//   the velocity at the virtual hitting plane over Table 1's box, and solves the launch
//   backwards with the ball's own equations; `Launcher.serve` overrides fields.
// - UNIFORM_AREA: bounce point b uniform over `bounce_area`, flight time T uniform over
//   `flight_time_s`, from `position_m`. The launch velocity is found by shooting with the
//   ball's flight equations (RK4, 1 ms steps): v ← v + (b − p(T))/T from the drag-free
//   closed form v0 = (b − p0)/T − ½gT, until the miss is below 1 µm.
// Draws come only from the stream (seed, "launcher", "serve", trial).
#pragma once

#include "ball.pb.h"
#include "engine/simulation.h"
#include "models/ball/ball_model.h"
#include "models/ball/serve.h"
#include "scenario.pb.h"

namespace ttsim::models {

/// The area the launcher of `scenario` serves over (bounce points on the robot's court), for
/// any mode: `bounce_area` for UNIFORM_AREA, the paper setting's area (with `serve`
/// overrides) otherwise.
proto::Area launcherBounceArea(const proto::Scenario& scenario);

class Launcher final : public Component {
 public:
  /// @throws std::invalid_argument if the serve configuration is inconsistent (the probe
  ///         serve drawn at construction fails).
  Launcher(std::string name, const proto::Scenario& scenario, ball::BallModel& ball);

  void onTrialStart(EngineContext& ctx) override;

  /// Sample the serve of the current trial (exposed for tests).
  ball::Serve sample(RngStream& rng) const;

 private:
  ball::Serve aimed(RngStream& rng) const;

  proto::Launcher cfg_;
  proto::ServeConfig serve_cfg_;
  ball::BallModel& ball_;
};

}  // namespace ttsim::models
