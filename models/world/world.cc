#include "models/world/world.h"

#include <stdexcept>

#include "models/arm/sim_arm.h"
#include "models/arm/table_guard.h"
#include "models/ball/ball_model.h"
#include "models/ball/camera.h"
#include "models/world/launcher.h"
#include "models/world/oracle.h"
#include "models/world/referee.h"
#include "models/world/tracer.h"

namespace ttsim::models {
namespace {

// The arm's racket as the ball sees it. The arm has integrated up to its step end, so that
// is the horizon up to which the ball may ask.
class ArmRacket final : public ball::RacketSource {
 public:
  explicit ArmRacket(const arm::ArmInterface& arm) : arm_(arm) {}
  double horizonSeconds() const override { return arm_.stepEnd_s(); }
  ball::RacketState racketAt(double t_s) const override {
    const arm::RacketState r = arm_.racketAt(t_s);
    ball::RacketState s;
    s.p_W_center = r.p_W_m;
    s.n_W = r.n_W;
    s.v_W_center = r.v_W_mps;
    s.w_W = r.w_W_radps;
    return s;
  }

 private:
  const arm::ArmInterface& arm_;
};

// Owns the racket adapter for the ball's lifetime: a world component with no events.
class RacketLink final : public Component {
 public:
  RacketLink(std::unique_ptr<ArmRacket> racket) : Component("racket"), racket_(std::move(racket)) {}

 private:
  std::unique_ptr<ArmRacket> racket_;
};

arm::Vector7d postureOf(const proto::ArmSection& section) {
  arm::Vector7d q;
  for (int j = 0; j < 7; ++j) q[j] = section.initial_q_rad(j);
  return q;
}

}  // namespace

ArmBinding simulatedArm(const LoadedScenario& sc) {
  const auto& section = sc.scenario.arm();
  arm::SimArmConfig cfg = arm::SimArmConfig::defaults();
  cfg.table = arm::tableBoxFromWorld(sc.scenario.world());
  cfg.table_guard = section.table_guard();
  cfg.plant.friction = section.joint_friction();
  cfg.plant.backend = section.dynamics() == proto::ArmSection::SIMBODY ? arm::DynamicsBackend::kSimbody
                                                                       : arm::DynamicsBackend::kEigen;
  cfg.compensate_friction = section.compensate_friction();
  if (section.initial_q_rad_size() == 7) cfg.initial_q_rad = postureOf(section);
  std::unique_ptr<arm::SimulatedArm> model;
  try {
    model = std::make_unique<arm::SimulatedArm>("arm", std::move(cfg));
  } catch (const std::exception& e) {
    throw ScenarioError({{sc.path, 0, 0, std::string("arm: ") + e.what()}});
  }
  if (section.initial_q_rad_size() == 7 && !model->withinLimits(postureOf(section))) {
    std::string q;
    for (int j = 0; j < 7; ++j) q += (j ? ", " : "") + std::to_string(section.initial_q_rad(j));
    throw ScenarioError({{sc.path, 0, 0,
                          "arm.initial_q_rad = [" + q +
                              "]: expected a posture inside the WAM's joint limits"}});
  }
  ArmBinding b;
  b.arm = model.get();
  b.model = std::move(model);
  return b;
}

void addWorld(Simulation& sim, const LoadedScenario& sc, ArmBinding arm, Services& services) {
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
  if (arm.model) {
    if (arm.arm == nullptr) throw std::logic_error("addWorld: an arm model without its interface");
    auto racket = std::make_unique<ArmRacket>(*arm.arm);
    ball.setRacket(racket.get());
    services.provide<arm::ArmInterface>("arm", arm.arm);
    sim.add(std::move(arm.model));
    sim.add(std::make_unique<RacketLink>(std::move(racket)));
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
  if (s.has_oracle()) {
    sim.add(std::make_unique<BallOracle>(
        "oracle", s.oracle(), ball::ballConfigFromWorld(s.world(), s.world().ball_model())));
  }
  sim.add(std::make_unique<Referee>("referee", s));
  if (s.recording().trace_rate_hz() > 0) {
    sim.add(std::make_unique<Tracer>("tracer", s.recording(), ball, services.find<arm::ArmInterface>("arm")));
  }
}

void addWorld(Simulation& sim, const LoadedScenario& sc) {
  Services services;
  addWorld(sim, sc, sc.scenario.has_arm() ? simulatedArm(sc) : ArmBinding{}, services);
}

}  // namespace ttsim::models
