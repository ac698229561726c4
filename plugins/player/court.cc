#include "plugins/player/court.h"

#include "engine/time.h"

namespace ttsim::player {

CourtModel courtOf(const proto::Scenario& s, const proto::AnalyticPlayerConfig& c) {
  const auto& t = s.world().table();
  const double y_near = -t.distance_m(), y_far = y_near - t.length_m();
  const double z_top = t.height_m() - s.world().base_height_m();
  CourtModel m;
  m.net_y_m = 0.5 * (y_near + y_far);
  m.net_top_z_m = z_top + t.net_height_m();
  const double x = c.has_target_x_m() ? c.target_x_m()
                   : s.referee().has_target_x_m() ? s.referee().target_x_m() : 0.0;
  const double y = c.has_target_y_m() ? c.target_y_m()
                   : s.referee().has_target_y_m() ? s.referee().target_y_m()
                                                  : 0.5 * (m.net_y_m + y_far);
  m.target_W = {x, y, z_top + c.ball_radius_m()};
  return m;
}

Vector7d restOf(const proto::ArmParams& p) {
  Vector7d q;
  for (int i = 0; i < 7; ++i) q[i] = p.rest_q_rad(i);
  return q;
}

Vector7d qdMaxOf(const proto::ArmParams& p) {
  Vector7d q;
  for (int i = 0; i < 7; ++i) q[i] = p.joint(i).velocity_max_radps();
  return q;
}

Vector7d qddMaxOf(const proto::ArmParams& p) {
  Vector7d a;
  for (int i = 0; i < 7; ++i) a[i] = p.joint(i).acceleration_max_radps2();
  return a;
}

double nextControlTick_s(double t_s, std::int64_t rate_hz) {
  const TimeNs ns = secondsToNs(t_s);
  const TimeNs period = kNsPerSecond / rate_hz;
  return nsToSeconds(((ns + period - 1) / period) * period);
}

}  // namespace ttsim::player
