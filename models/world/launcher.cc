#include "models/world/launcher.h"

#include "messages.pb.h"

namespace ttsim::models {

Launcher::Launcher(std::string name, const proto::Scenario& scenario, BallisticBall& ball)
    : Component(std::move(name)),
      cfg_(scenario.launcher()),
      geo_(TableGeometry::fromWorld(scenario.world())),
      g_(scenario.world().gravity_mps2()),
      radius_(scenario.world().ball().radius_m()),
      ball_(ball) {}

Launcher::Serve Launcher::sample(RngStream& rng) const {
  const auto& a = cfg_.bounce_area();
  Serve s{};
  s.p0 = {cfg_.position_m().x(), cfg_.position_m().y(), cfg_.position_m().z()};
  s.aim = {a.center_x_m() + a.width_x_m() * (rng.uniform() - 0.5),
           a.center_y_m() + a.depth_y_m() * (rng.uniform() - 0.5), geo_.z_top_m + radius_};
  s.flight_time_s = rng.uniform(cfg_.flight_time_s().min(), cfg_.flight_time_s().max());
  const double T = s.flight_time_s;
  for (int i = 0; i < 3; ++i) s.v0[i] = (s.aim[i] - s.p0[i]) / T;
  s.v0[2] += 0.5 * g_ * T;
  return s;
}

void Launcher::onTrialStart(EngineContext& ctx) {
  const TimeNs t_serve = secondsToNs(cfg_.serve_time_s());
  ctx.scheduleAt(t_serve, Phase::kPhysics, [this](EngineContext& c) {
    const Serve s = sample(c.rng("serve"));
    ball_.launch(c.nowSeconds(), s.p0, s.v0);
    proto::BallServe msg;
    msg.set_t_s(c.nowSeconds());
    msg.set_px(s.p0[0]);
    msg.set_py(s.p0[1]);
    msg.set_pz(s.p0[2]);
    msg.set_vx(s.v0[0]);
    msg.set_vy(s.v0[1]);
    msg.set_vz(s.v0[2]);
    msg.set_aim_x(s.aim[0]);
    msg.set_aim_y(s.aim[1]);
    c.publish("ball/serve", msg);
  });
}

}  // namespace ttsim::models
