// The return stroke of the analytic player (Mülling, Kober & Peters 2011; IJRR 2013 §3.1):
// which outgoing ball velocity sends the ball to the target, and which racket normal and
// velocity produce it. The robot's own models (AnalyticPlayerConfig), not the world's.
//
// Theory:
//   flight      ṗ = v,  v̇ = −g e_z − k‖v‖v  (no spin), RK4 with a fixed step.
//   shooting    v_out such that the ball is at the target after exactly T: Newton on the
//               3×3 miss map with a central-difference Jacobian, from the drag-free solution
//               v = (p_T − p_0)/T + ½ g T e_z.
//   racket law  v⁺ = v⁻ + (1 + ε)[n·(v_R − v⁻)] n  (normal restitution ε relative to the
//               racket; no tangential impulse, as the world's racket with friction 0):
//               n = (v_out − v_in)/‖v_out − v_in‖ and the racket's normal speed
//               n·v_R = (n·v_out + ε n·v_in)/(1 + ε); v_R = (n·v_R) n.
#pragma once

#include <Eigen/Core>

namespace ttsim::player {

struct FlightModel {
  double g_mps2 = 9.81;
  double drag_k_per_m = 0.1414;
  double step_s = 0.002;
};

/// Fly (p, v) forward by duration_s >= 0.
void fly(const FlightModel& model, Eigen::Vector3d& p, Eigen::Vector3d& v, double duration_s);

/// The velocity at `p0` that puts the ball at `target` after `duration_s`. False if Newton
/// does not reach 1e-6 m in 30 iterations.
bool solveOutgoingVelocity(const FlightModel& model, const Eigen::Vector3d& p0,
                           const Eigen::Vector3d& target, double duration_s,
                           Eigen::Vector3d& v_out);

/// Height of the flight from (p0, v0) where it crosses y = y_plane (NaN if it does not
/// within max_s).
double heightAtPlane(const FlightModel& model, const Eigen::Vector3d& p0,
                     const Eigen::Vector3d& v0, double y_plane_m, double max_s);

struct RacketAim {
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitY();   ///< unit racket normal (towards v_out)
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();    ///< racket centre velocity (along n)
};

/// Racket normal and velocity that turn v_in into v_out under the racket law.
/// @throws std::invalid_argument if v_out == v_in or restitution is outside [0, 1].
RacketAim racketFor(const Eigen::Vector3d& v_in, const Eigen::Vector3d& v_out,
                    double restitution);

/// The ball's velocity after the racket law (for tests and the planner's own check).
Eigen::Vector3d reflect(const Eigen::Vector3d& v_in, const RacketAim& racket, double restitution);

}  // namespace ttsim::player
