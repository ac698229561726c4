// Table geometry in the world frame, from the scenario's world section.
//
// World frame: origin at the robot base (the WAM hangs from it), z up, −y towards the
// opponent. The table is centred on x = 0; its near (robot-side) edge lies `distance_m`
// in front of the base, i.e. at y = −distance_m; the far edge at y = −distance_m − length_m.
#pragma once

#include "scenario.pb.h"

namespace ttsim::models {

struct TableGeometry {
  double y_near_m;      ///< robot-side edge
  double y_far_m;       ///< opponent-side edge
  double y_net_m;       ///< net plane
  double half_width_m;  ///< |x| limit of the playing surface
  double z_top_m;       ///< playing surface
  double z_floor_m;     ///< floor
  double net_height_m;

  static TableGeometry fromWorld(const proto::World& w) {
    TableGeometry g{};
    g.y_near_m = -w.table().distance_m();
    g.y_far_m = g.y_near_m - w.table().length_m();
    g.y_net_m = 0.5 * (g.y_near_m + g.y_far_m);
    g.half_width_m = 0.5 * w.table().width_m();
    g.z_top_m = w.table().height_m() - w.base_height_m();
    g.z_floor_m = -w.base_height_m();
    g.net_height_m = w.table().net_height_m();
    return g;
  }
  bool onTable(double x, double y) const {
    return x >= -half_width_m && x <= half_width_m && y >= y_far_m && y <= y_near_m;
  }
  bool onRobotCourt(double x, double y) const { return onTable(x, y) && y >= y_net_m; }
  bool onOpponentCourt(double x, double y) const { return onTable(x, y) && y < y_net_m; }
};

}  // namespace ttsim::models
