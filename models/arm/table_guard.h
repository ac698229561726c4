// Table safety (paper §3.1): the distance between the arm's links/racket and the table,
// with FCL. "If the end-effector was too close to the table, the movement would be stopped
// and the arm moves back to its rest posture" — the caller (SimulatedArm) acts on it.
//
// Geometry: each link carries capsules from the data file (link frame), the racket is a
// cylinder (radius, thickness) about its normal at the racket centre, the table a box.
// Broad phase: a bounding sphere per geometry gives an analytic lower bound on its distance
// to the box; FCL (GJK via libccd, ≈1e-7 m accurate, engine.md §2.3) runs only for geometries
// whose bound is below `exact_below_m`. FCL may allocate internally when it runs.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "arm.pb.h"
#include "scenario.pb.h"

namespace ttsim::arm {

/// The table in the world frame, from the paper's simulated setup (ITTF sizes).
/// The top's near edge is `near_edge_distance_m` in front of the base along −y, centred on
/// x = 0; its top is top_above_floor_m above a floor base_above_floor_m below the base.
struct TableBox {
  double length_m = 2.74;              ///< along y (ITTF 2.1.1)
  double width_m = 1.525;              ///< along x
  double top_above_floor_m = 0.76;
  double base_above_floor_m = 1.67;    ///< robot base (world origin) above the floor
  double near_edge_distance_m = 0.3;   ///< paper §3.1 simulation
  double thickness_m = 0.05;           ///< slab modelled below the top

  double topZ_W_m() const { return top_above_floor_m - base_above_floor_m; }
  Eigen::Vector3d center_W_m() const {
    return {0.0, -(near_edge_distance_m + 0.5 * length_m), topZ_W_m() - 0.5 * thickness_m};
  }
  Eigen::Vector3d size_m() const { return {width_m, length_m, thickness_m}; }
};

/// The table of a scenario's world (scenario.proto World: table sizes, distance, base height).
/// Unset fields keep TableBox's defaults (the scenario's defaults layer normally sets them).
TableBox tableBoxFromWorld(const proto::World& world);

/// The arm's link frames from its DH table (libbarrett convention, as WamPlant's bodies),
/// for the guard's look-ahead checks: ~20x cheaper than realizing a Simbody scratch state.
/// Consistent with WamPlant::linkFrames to 1e-12 (tests/models/arm).
class DhChain {
 public:
  explicit DhChain(const proto::ArmParams& params);
  /// X_W[0] = DH base frame (shoulder) in W, X_W[i] = link i's frame, i = 1..7. q in rad.
  void frames(const Eigen::Matrix<double, 7, 1>& q_rad, std::array<Eigen::Isometry3d, 8>& X_W) const;

 private:
  Eigen::Isometry3d X_W0_;
  std::array<double, 7> a_{}, d_{}, ca_{}, sa_{}, offset_{};
};

/// Closest geometry to the table.
struct TableDistance {
  double distance_m = 0.0;  ///< ≤ 0 means contact; exact (FCL) when `exact`
  int geometry = -1;        ///< index into TableGuard::geometryName
  bool exact = false;       ///< false: an analytic lower bound above exact_below_m
};

class TableGuard {
 public:
  /// @throws std::invalid_argument if the table sizes are not positive.
  TableGuard(const proto::ArmParams& params, const TableBox& table);
  ~TableGuard();
  TableGuard(const TableGuard&) = delete;
  TableGuard& operator=(const TableGuard&) = delete;

  /// Minimum distance over all geometries, given the link frames in W
  /// (X_W[i] = link i's frame, i = 1..7; X_W[0] unused). Distances above exact_below_m may
  /// be reported as lower bounds.
  TableDistance minDistance(const std::array<Eigen::Isometry3d, 8>& X_W, double exact_below_m) const;

  /// The verdict of minDistance(X_W, clear_m).distance_m >= clear_m with fewer exact
  /// queries, for checks where only the verdict and a reusable lower bound matter (the
  /// player's stroke checks). Before FCL, each geometry also gets the distance between its
  /// axis-aligned bounding box in W and the table box (a capsule's segment AABB minus its
  /// radius; the racket cylinder's exact AABB), a lower bound on its true distance that is
  /// much tighter than the bounding sphere for long links; a geometry whose box bound is
  /// ≥ clear_m + kExactSpare_m passes without FCL (FCL is ≈1e-7 m accurate, so it would
  /// pass it too).
  /// @return if some geometry is closer than clear_m: exactly minDistance(X_W, clear_m);
  ///         else a lower bound ≥ clear_m on the distance (not necessarily minDistance's).
  TableDistance checkClearance(const std::array<Eigen::Isometry3d, 8>& X_W, double clear_m) const;
  static constexpr double kExactSpare_m = 1e-6;

  /// The box lower bound of checkClearance for one geometry (tests): ≤ its exact distance.
  double boxLowerBound_m(const std::array<Eigen::Isometry3d, 8>& X_W, int geometry) const;

  /// An upper bound on how far any point of any geometry moves when the joints move by
  /// dq (rad), from any configuration: Σ_j R_j |dq_j|, R_j the largest distance from joint
  /// j's axis any point distal to it can have (the DH offsets down the chain plus the
  /// geometry's bounding sphere; a point at distance ρ from an axis turned by θ moves at
  /// most ρ|θ|). Since a distance to the table changes by at most the displacement, a
  /// configuration whose distance is known to be d at q is at least d − bound at q + dq:
  /// look-ahead checks can skip configurations that provably stay clear.
  double displacementBound_m(const Eigen::Matrix<double, 7, 1>& dq_rad) const;

  /// Exact FCL distance of every geometry (tests and diagnostics).
  std::vector<double> allDistances(const std::array<Eigen::Isometry3d, 8>& X_W) const;

  int geometryCount() const;
  const std::string& geometryName(int index) const;
  const TableBox& table() const { return table_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  TableBox table_;
  std::array<double, 7> reach_m_{};   // R_j of displacementBound_m
};

}  // namespace ttsim::arm
