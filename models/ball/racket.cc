#include "models/ball/racket.h"

#include <algorithm>
#include <cmath>

namespace ttsim::ball {

double RacketDisc::signedDistance(const RacketState& s, const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d d = p_W - s.p_W_center;
  const double a = s.n_W.dot(d);
  const double rho = (d - a * s.n_W).norm();
  const double dz = std::abs(a) - 0.5 * thickness_m;
  const double dr = rho - radius_m;
  const double outside = std::hypot(std::max(dz, 0.0), std::max(dr, 0.0));
  const double inside = std::min(std::max(dz, dr), 0.0);
  return outside + inside;
}

void RacketDisc::closest(const RacketState& s, const Eigen::Vector3d& p_W, Eigen::Vector3d& q_W,
                         Eigen::Vector3d& n_W) const {
  const Eigen::Vector3d d = p_W - s.p_W_center;
  const double a = s.n_W.dot(d);
  const Eigen::Vector3d radial = d - a * s.n_W;
  const double rho = radial.norm();
  const double h2 = 0.5 * thickness_m;
  const double a_c = std::clamp(a, -h2, h2);
  const Eigen::Vector3d radial_c = rho > radius_m ? Eigen::Vector3d(radial * (radius_m / rho)) : radial;
  q_W = s.p_W_center + a_c * s.n_W + radial_c;
  const Eigen::Vector3d g = p_W - q_W;
  const double gn = g.norm();
  if (gn > 0.0) {
    n_W = g / gn;
  } else {
    n_W = a >= 0.0 ? s.n_W : Eigen::Vector3d(-s.n_W);
  }
}

}  // namespace ttsim::ball
