#include "models/world/launcher.h"

#include <stdexcept>

#include "messages.pb.h"

namespace ttsim::models {

namespace {

ball::ServeMode serveMode(proto::Launcher::Mode m) {
  switch (m) {
    case proto::Launcher::OSCILLATING_LAUNCHER: return ball::ServeMode::kOscillatingLauncher;
    case proto::Launcher::FIXED_LAUNCHER: return ball::ServeMode::kFixedLauncher;
    case proto::Launcher::HUMAN_OPPONENT: return ball::ServeMode::kHumanOpponent;
    default: return ball::ServeMode::kSimulation;
  }
}

proto::ServeConfig paperServe(const proto::Launcher& cfg, const ball::TableGeometry& table) {
  proto::ServeConfig c = ball::paperServeConfig(serveMode(cfg.mode()), table);
  c.MergeFrom(cfg.serve());
  return c;
}

}  // namespace

proto::Area launcherBounceArea(const proto::Scenario& s) {
  if (s.launcher().mode() == proto::Launcher::UNIFORM_AREA) return s.launcher().bounce_area();
  const auto cfg = ball::ballConfigFromWorld(s.world(), s.world().ball_model());
  const proto::ServeConfig c = paperServe(s.launcher(), ball::TableGeometry::fromConfig(cfg.table()));
  proto::Area a;
  a.set_center_x_m(c.area_center_x_m());
  a.set_center_y_m(c.area_center_y_m());
  a.set_width_x_m(c.area_width_x_m());
  a.set_depth_y_m(c.area_depth_y_m());
  return a;
}

Launcher::Launcher(std::string name, const proto::Scenario& scenario, ball::BallModel& ball)
    : Component(std::move(name)), cfg_(scenario.launcher()), ball_(ball) {
  if (cfg_.mode() != proto::Launcher::UNIFORM_AREA) serve_cfg_ = paperServe(cfg_, ball_.table());
  // One probe draw from a stream no trial uses: a configuration that cannot be served fails
  // here, before any trial runs.
  RngStream probe(0, "launcher", "config-probe", 0);
  (void)sample(probe);
}

ball::Serve Launcher::aimed(RngStream& rng) const {
  const auto& a = cfg_.bounce_area();
  const ball::BallParams& bp = ball_.params();
  const auto& table = ball_.table();
  ball::Serve s;
  s.p_W = {cfg_.position_m().x(), cfg_.position_m().y(), cfg_.position_m().z()};
  s.bounce_W = {a.center_x_m() + a.width_x_m() * (rng.uniform() - 0.5),
                a.center_y_m() + a.depth_y_m() * (rng.uniform() - 0.5),
                table.z_top_m + bp.radius_m};
  const double T = rng.uniform(cfg_.flight_time_s().min(), cfg_.flight_time_s().max());
  s.time_to_bounce_s = T;
  // Drag-free start, then shooting through the ball's own equations.
  Eigen::Vector3d v = (s.bounce_W - s.p_W) / T;
  v.z() += 0.5 * bp.g_mps2 * T;
  for (int it = 0; it < 50; ++it) {
    ball::BallState st;
    st.p_W = s.p_W;
    st.v_W = v;
    ball::propagateFlight(bp, st, T, 1e-3);
    const Eigen::Vector3d miss = s.bounce_W - st.p_W;
    if (miss.norm() < 1e-6) break;
    v += miss / T;
  }
  s.v_W = v;
  return s;
}

ball::Serve Launcher::sample(RngStream& rng) const {
  if (cfg_.mode() == proto::Launcher::UNIFORM_AREA) return aimed(rng);
  return ball::sampleServe(serve_cfg_, ball_.params(), ball_.table(), rng);
}

void Launcher::onTrialStart(EngineContext& ctx) {
  const TimeNs t_serve = secondsToNs(cfg_.serve_time_s());
  ctx.scheduleAt(t_serve, Phase::kPhysics, [this](EngineContext& c) {
    const ball::Serve s = sample(c.rng("serve"));
    ball_.launch(c.nowSeconds(), s.p_W, s.v_W, s.w_W);
    proto::BallServe msg;
    msg.set_t_s(c.nowSeconds());
    msg.set_px(s.p_W.x());
    msg.set_py(s.p_W.y());
    msg.set_pz(s.p_W.z());
    msg.set_vx(s.v_W.x());
    msg.set_vy(s.v_W.y());
    msg.set_vz(s.v_W.z());
    msg.set_aim_x(s.bounce_W.x());
    msg.set_aim_y(s.bounce_W.y());
    msg.set_wx(s.w_W.x());
    msg.set_wy(s.w_W.y());
    msg.set_wz(s.w_W.z());
    c.publish("ball/serve", msg);
  });
}

}  // namespace ttsim::models
