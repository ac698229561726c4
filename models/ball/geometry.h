// ITTF table, net and floor placed in the paper's world frame.
//
// World frame W (DESIGN.md "Frames and units"): origin at the robot base, z up, -y towards
// the opponent. The base hangs `base_height` above the floor, so the floor is the plane
// z = -base_height and the table top is z = -base_height + height. The table is centred on
// x = 0; its robot-side (near) edge is `distance` in front of the base along -y:
//
//     y_near = -distance,   y_net = y_near - length/2,   y_far = y_near - length.
//
// Dimensions: ITTF Laws 2.1.1 (2.74 × 1.525 m, top 0.76 m), 2.2.2–2.2.3 (net 15.25 cm high,
// 15.25 cm beyond the sidelines); thickness and net thickness from optimpoly table.h.
#pragma once

#include <Eigen/Core>

#include "ball.pb.h"

namespace ttsim::ball {

/// An axis-aligned box in W, by its lower and upper corners [m].
struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();

  Eigen::Vector3d center() const { return 0.5 * (lo + hi); }
  Eigen::Vector3d size() const { return hi - lo; }
  /// The point of the (solid) box closest to `p_W` (p itself if inside).
  Eigen::Vector3d closestPoint(const Eigen::Vector3d& p_W) const;
  /// Signed distance [m] from `p_W` to the box surface: Euclidean outside, minus the depth
  /// to the nearest face inside. Continuous everywhere (a CVODE root function needs that).
  double signedDistance(const Eigen::Vector3d& p_W) const;
  /// Outward unit normal of the surface at the point nearest to `p_W` (for p outside: the
  /// direction from the closest point to p; inside: the nearest face's normal).
  Eigen::Vector3d outwardNormal(const Eigen::Vector3d& p_W) const;
};

/// The table, net and floor in W, derived once from a TableGeometryConfig.
struct TableGeometry {
  double length_m = 2.74;
  double width_m = 1.525;
  double z_top_m = 0.0;        ///< table top surface
  double z_floor_m = 0.0;      ///< floor plane
  double y_near_m = 0.0;       ///< robot-side end line
  double y_net_m = 0.0;        ///< net plane
  double y_far_m = 0.0;        ///< opponent-side end line
  Box robot_half;              ///< slab of the robot's court, y in [y_net, y_near]
  Box opponent_half;           ///< slab of the opponent's court, y in [y_far, y_net]
  Box net;                     ///< net with tape and posts: |x| <= w/2 + overhang

  /// @throws std::invalid_argument naming the field if a dimension is not positive, or the
  ///         distance is negative.
  static TableGeometry fromConfig(const proto::TableGeometryConfig& config);

  /// True if (x, y) lies on the robot's (resp. opponent's) court, edges included.
  bool onRobotCourt(double x_m, double y_m) const;
  bool onOpponentCourt(double x_m, double y_m) const;
};

}  // namespace ttsim::ball
