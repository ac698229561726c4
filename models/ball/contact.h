// Impact laws of the ball (a thin spherical shell) against a surface: table, racket, net,
// floor. All quantities in W; velocities in m/s, spin in rad/s.
//
// Theory (impulse model with Coulomb friction, slide/roll; Nakashima et al., "Modeling of
// rebound phenomenon of a rigid ball with friction and elastic effects", ACC 2010, as
// implemented in RobotLearning/traj-gen reboundSpinModel.m, reference/tabletennis.md §2.2):
//   n        unit normal of the surface at the contact, pointing towards the ball centre
//   v_rel    = v − v_s (v_s: velocity of the surface at the contact point)
//   v_n      = n·v_rel < 0 (approaching)
//   u        = v_rel + ω × (−r n)            contact-point slip velocity, u_t its tangential part
//   normal:   J_n/m = −(1 + e) v_n n        → v_n⁺ = −e v_n
//   friction: J_t/m = −min(μ(1+e)|v_n|, |u_t| / (1 + 1/κ)) · û_t
//             (sliding while the Coulomb bound is below the impulse that makes the ball roll;
//              κ = I/(m r²) = 2/3 for a thin shell, so rolling needs |J_t|/m = (2/5)|u_t|,
//              the α = 2/5 of the MATLAB model)
//   v⁺ = v + (J_n + J_t)/m,   ω⁺ = ω − (n × J_t/m) / (κ r)
// The friction impulse never reverses the slip, so no impact adds kinetic energy
// (translational + rotational) when 0 <= e <= 1 and μ >= 0.
#pragma once

#include <Eigen/Core>

namespace ttsim::ball {

/// Parameters of one impact law.
struct ImpactLaw {
  double restitution = 0.0;   ///< normal coefficient e in [0, 1]
  double friction = 0.0;      ///< Coulomb μ >= 0 (0: frictionless, spin unchanged)
  double radius_m = 0.02;     ///< ball radius r
  double inertia_ratio = 2.0 / 3.0;  ///< κ = I/(m r²); 2/3 thin shell, 2/5 solid sphere
};

/// Ball velocity and spin after an impact, and whether the law applied (false if the ball
/// was not approaching the surface; then out == in).
struct ImpactResult {
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_W = Eigen::Vector3d::Zero();
  bool applied = false;
};

/// Apply the impact law above.
/// \param v_W     ball centre velocity before [m/s]
/// \param w_W     ball spin before [rad/s]
/// \param n_W     unit surface normal towards the ball (precondition: ‖n‖ = 1)
/// \param v_surf_W velocity of the surface at the contact point [m/s]
ImpactResult applyImpact(const Eigen::Vector3d& v_W, const Eigen::Vector3d& w_W,
                         const Eigen::Vector3d& n_W, const Eigen::Vector3d& v_surf_W,
                         const ImpactLaw& law);

/// Kinetic energy per unit mass [J/kg] of a shell: ½‖v‖² + ½ κ r² ‖ω‖².
double specificKineticEnergy(const Eigen::Vector3d& v_W, const Eigen::Vector3d& w_W,
                             const ImpactLaw& law);

/// The table restitution implied by the ITTF rule 2.1.3 ("a uniform bounce of about 23 cm
/// when a standard ball is dropped from a height of 30 cm") for a ball under gravity g and
/// quadratic drag a = −k|v|v moving vertically. Falling from rest through h_drop:
///   v² = (g/k)(1 − exp(−2 k h_drop));  rising from speed e·v:  h = ln(1 + k e² v²/g)/(2k),
/// so e² = (exp(2 k h_rebound) − 1) / (1 − exp(−2 k h_drop))  (→ h_rebound/h_drop as k → 0).
/// \param drag_k_per_m k >= 0 [1/m]; \param gravity_mps2 g > 0 (cancels; kept for clarity).
/// @throws std::invalid_argument if k < 0 or the heights are not 0 < h_rebound < h_drop.
double ittfTableRestitution(double drag_k_per_m, double h_drop_m = 0.30,
                            double h_rebound_m = 0.23);

}  // namespace ttsim::ball
