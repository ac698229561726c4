// The return stroke of the analytic player (Mülling, Kober & Peters 2011; IJRR 2013 §3.1):
// which outgoing ball velocity sends the ball to the target, and which racket normal and
// velocity produce it. The robot's own models (AnalyticPlayerConfig), not the world's.
//
// Theory:
//   flight      ṗ = v,  v̇ = −g e_z − k‖v‖v  (no spin), RK4 with a fixed step.
//   shooting    v_out such that the ball is at the target after exactly T: Newton on the
//               3×3 miss map p(T; v₀) − p_T from the drag-free solution
//               v = (p_T − p_0)/T + ½ g T e_z. Its Jacobian ∂p(T)/∂v₀ is exact: the
//               variational equations Ṡ_p = S_v, Ṡ_v = A(v) S_v with
//               A = ∂a/∂v = −k(‖v‖ I + v vᵀ/‖v‖), S(0) = [0; I], integrated by the same RK4
//               steps as the flight (one flight per iteration instead of seven).
//   net height  from the converged flight's own steps: the step that crosses the plane, and
//               the crossing inside it on the cubic Hermite of its end points (p, v) — exact
//               for the drag-free parabola.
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
  /// RK4 step [s]. At 2 ms the landing after 1 s is within 1e-11 m of a 0.2 ms reference, at
  /// 10 ms within 3e-9 m, at 20 ms within 4e-8 m (drag 0.1414 1/m, 4–8 m/s).
  double step_s = 0.002;
};

/// Fly (p, v) forward by duration_s >= 0.
void fly(const FlightModel& model, Eigen::Vector3d& p, Eigen::Vector3d& v, double duration_s);

/// The velocity at `p0` that puts the ball at `target` after `duration_s`. False if Newton
/// does not reach 1e-6 m in 30 iterations.
bool solveOutgoingVelocity(const FlightModel& model, const Eigen::Vector3d& p0,
                           const Eigen::Vector3d& target, double duration_s,
                           Eigen::Vector3d& v_out);

/// The return flight of duration_s from p0 to target, and its height where it crosses
/// y = plane_y_m (NaN if it does not within duration_s).
struct ReturnFlight {
  bool ok = false;             ///< Newton reached 1e-6 m within 30 iterations
  Eigen::Vector3d v_out = Eigen::Vector3d::Zero();
  double z_at_plane_m = 0.0;
  int iterations = 0;          ///< flights integrated
};

/// Shoots from `v_start` (e.g. the drag-free solution, or a neighbouring flight time's answer
/// corrected to this one) with the exact Jacobian; the net height is read off the last flight,
/// so a converged answer costs one flight per Newton iteration and nothing more.
/// With `jacobian` (∂p(T)/∂v₀ at a nearby answer, e.g. the previous estimate's) the first
/// iterations are chord steps with it, on plain flights (a third of the cost); if they have
/// not converged after four, Newton goes on with the exact Jacobian. On success `jacobian`
/// (if given) holds the Jacobian used last.
ReturnFlight solveReturnFlight(const FlightModel& model, const Eigen::Vector3d& p0,
                               const Eigen::Vector3d& target, double duration_s,
                               double plane_y_m, const Eigen::Vector3d& v_start,
                               Eigen::Matrix3d* jacobian = nullptr);

/// The drag-free start of the shooting: (target − p0)/T + ½ g T e_z.
Eigen::Vector3d ballisticVelocity(const FlightModel& model, const Eigen::Vector3d& p0,
                                  const Eigen::Vector3d& target, double duration_s);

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
