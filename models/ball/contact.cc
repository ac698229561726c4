#include "models/ball/contact.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ttsim::ball {

ImpactResult applyImpact(const Eigen::Vector3d& v_W, const Eigen::Vector3d& w_W,
                         const Eigen::Vector3d& n_W, const Eigen::Vector3d& v_surf_W,
                         const ImpactLaw& law) {
  ImpactResult out{v_W, w_W, false};
  const Eigen::Vector3d v_rel = v_W - v_surf_W;
  const double v_n = n_W.dot(v_rel);
  if (!(v_n < 0.0)) return out;
  out.applied = true;

  // Normal impulse per unit mass.
  const Eigen::Vector3d j_n = -(1.0 + law.restitution) * v_n * n_W;

  // Tangential impulse: Coulomb-limited, at most what makes the contact point roll.
  Eigen::Vector3d j_t = Eigen::Vector3d::Zero();
  if (law.friction > 0.0) {
    const Eigen::Vector3d u = v_rel + w_W.cross(-law.radius_m * n_W);
    const Eigen::Vector3d u_t = u - n_W.dot(u) * n_W;
    const double slip = u_t.norm();
    if (slip > 0.0) {
      const double j_slide = law.friction * (1.0 + law.restitution) * std::abs(v_n);
      const double j_roll = slip / (1.0 + 1.0 / law.inertia_ratio);
      j_t = -std::min(j_slide, j_roll) * (u_t / slip);
    }
  }
  out.v_W = v_W + j_n + j_t;
  out.w_W = w_W - n_W.cross(j_t) / (law.inertia_ratio * law.radius_m);
  return out;
}

double specificKineticEnergy(const Eigen::Vector3d& v_W, const Eigen::Vector3d& w_W,
                             const ImpactLaw& law) {
  return 0.5 * v_W.squaredNorm() +
         0.5 * law.inertia_ratio * law.radius_m * law.radius_m * w_W.squaredNorm();
}

double ittfTableRestitution(double k, double h_drop_m, double h_rebound_m) {
  if (!(k >= 0.0) || !(h_rebound_m > 0.0) || !(h_drop_m > h_rebound_m)) {
    throw std::invalid_argument(
        "ittfTableRestitution: expected drag k >= 0 and 0 < h_rebound < h_drop");
  }
  if (k == 0.0) return std::sqrt(h_rebound_m / h_drop_m);
  return std::sqrt(std::expm1(2.0 * k * h_rebound_m) / -std::expm1(-2.0 * k * h_drop_m));
}

}  // namespace ttsim::ball
