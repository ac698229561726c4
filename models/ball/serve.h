// Serve models: the paper's ball launcher and opponent settings, sampled from a config and
// an RngStream.
//
// The paper gives, per setting, the size of the area served over (§3.3: 1.1 × 0.3 m in
// simulation, 0.7 × 0.4 m oscillating launcher, 0.25 × 0.25 m fixed launcher, 0.8 × 0.6 m
// human opponent) and the ranges of the ball velocity before impact (Table 1), but not where
// the launcher stands or how fast it shoots. A serve is therefore specified by what the
// robot sees: bounce point uniform over the area, velocity at the virtual hitting plane
// uniform over Table 1's box (and |v| <= v_max), and the launch state is solved *backwards*
// through the bounce with the ball's own equations (ServeConfig in ball.proto), then checked
// for plausibility. Forward simulation with the CVODE ball then reproduces the box; that is
// the consistency the tests check, not an independent prediction of Table 1.
//
// Placement not in the paper (hitting plane 0.5-0.6 m behind the robot-side end line, area
// centre 1.3-1.4 m before the plane, exit plane 0.2 m behind the opponent's end line as in
// optimpoly set_ball_gun) is a calibration against Table 1; see paperServeConfig.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "ball.pb.h"
#include "engine/rng.h"
#include "models/ball/ball_model.h"

namespace ttsim::ball {

/// The four serve settings of the paper (Table 1 rows).
enum class ServeMode {
  kSimulation,           ///< §3.3.1, 1.1 × 0.3 m (no air drag in the paper's study)
  kOscillatingLauncher,  ///< §3.3.2 exp. 1, 0.7 × 0.4 m
  kFixedLauncher,        ///< exp. 2, 0.25 × 0.25 m
  kHumanOpponent,        ///< exp. 3, 0.8 × 0.6 m
};

/// The ServeConfig of a paper setting on `table` (area, Table 1 velocity box, planes).
proto::ServeConfig paperServeConfig(ServeMode mode, const TableGeometry& table);

/// One sampled serve: the launch state and what it was built to do.
struct Serve {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();    ///< exit position [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();    ///< exit velocity [m/s]
  Eigen::Vector3d w_W = Eigen::Vector3d::Zero();    ///< spin [rad/s]
  Eigen::Vector3d bounce_W = Eigen::Vector3d::Zero();   ///< intended bounce (ball centre)
  Eigen::Vector3d v_hit_W = Eigen::Vector3d::Zero();    ///< intended velocity at the plane
  double time_to_bounce_s = 0.0;
  double time_bounce_to_plane_s = 0.0;
  std::uint32_t attempts = 0;                       ///< draws until a plausible serve
};

/// No plausible serve within max_attempts draws (a config that cannot be served).
class ServeInfeasible : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Draw one serve. Uses only `rng`; the same stream state gives the same serve.
/// @throws std::invalid_argument for an inconsistent config (empty ranges, area off the
///         robot's court); @throws ServeInfeasible after max_attempts rejected draws.
Serve sampleServe(const proto::ServeConfig& config, const BallParams& ball,
                  const TableGeometry& table, RngStream& rng);

/// Fixed-step RK4 of the ball's flight equations (ball_model.h) over `duration_s` (negative
/// integrates backwards), in steps of at most `dt_s`. The serve solver's propagator.
void propagateFlight(const BallParams& ball, BallState& state, double duration_s, double dt_s);

/// The ball at the virtual hitting plane, from a forward CVODE flight.
struct PlaneCrossing {
  bool reached = false;       ///< crossed y = plane after exactly one bounce on the robot's court
  double t_s = 0.0;
  BallState state;
  std::vector<proto::Surface> contacts;   ///< surfaces met before the plane
};

/// Launch `serve` on `ball` at `t0_s` and fly it until it crosses `y_plane_m` moving towards
/// the robot (or `t_max_s` passes, or it meets anything but one robot-side bounce). The
/// crossing is located on the interpolant to 1e-12 m. Uses ball.advanceToSeconds directly
/// (outside an engine).
PlaneCrossing flyToHittingPlane(BallModel& ball, const Serve& serve, double t0_s,
                                double y_plane_m, double t_max_s = 3.0);

}  // namespace ttsim::ball
