#include "plugins/player/return_planner.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ttsim::player {
namespace {

void derivative(const FlightModel& m, const Eigen::Vector3d& v, Eigen::Vector3d& a) {
  a = -m.drag_k_per_m * v.norm() * v;
  a.z() -= m.g_mps2;
}

// The stage velocities and accelerations of one RK4 step of h from velocity v (the position
// does not enter the flight's dynamics).
struct Rk4Stages {
  Eigen::Vector3d v2, v3, v4, a1, a2, a3, a4;
};

Rk4Stages rk4Stages(const FlightModel& m, const Eigen::Vector3d& v, double h) {
  Rk4Stages s;
  derivative(m, v, s.a1);
  s.v2 = v + 0.5 * h * s.a1;
  derivative(m, s.v2, s.a2);
  s.v3 = v + 0.5 * h * s.a2;
  derivative(m, s.v3, s.a3);
  s.v4 = v + h * s.a3;
  derivative(m, s.v4, s.a4);
  return s;
}

void rk4(const FlightModel& m, Eigen::Vector3d& p, Eigen::Vector3d& v, double h) {
  const Rk4Stages s = rk4Stages(m, v, h);
  p += h / 6.0 * (v + 2.0 * s.v2 + 2.0 * s.v3 + s.v4);
  v += h / 6.0 * (s.a1 + 2.0 * s.a2 + 2.0 * s.a3 + s.a4);
}

}  // namespace

void fly(const FlightModel& m, Eigen::Vector3d& p, Eigen::Vector3d& v, double duration_s) {
  if (!(duration_s > 0.0)) return;
  const int n = static_cast<int>(std::ceil(duration_s / m.step_s - 1e-9));
  const double h = duration_s / n;
  for (int i = 0; i < n; ++i) rk4(m, p, v, h);
}

Eigen::Vector3d ballisticVelocity(const FlightModel& m, const Eigen::Vector3d& p0,
                                  const Eigen::Vector3d& target, double T) {
  Eigen::Vector3d v = (target - p0) / T;
  v.z() += 0.5 * m.g_mps2 * T;
  return v;
}

namespace {

// (∂a/∂v) S for the drag law's ∂a/∂v = −k(‖v‖ I + v vᵀ/‖v‖), without forming the matrix.
Eigen::Matrix3d dragJacobianTimes(const FlightModel& m, const Eigen::Vector3d& v,
                                  const Eigen::Matrix3d& S) {
  const double speed = v.norm();
  Eigen::Matrix3d M = (-m.drag_k_per_m * speed) * S;
  if (speed > 0.0) M.noalias() -= ((m.drag_k_per_m / speed) * v) * (v.transpose() * S);
  return M;
}

// The point of the cubic Hermite through (pa, va) and (pb, vb) over a step of h where
// y = plane_y (the step is known to cross it): Newton on the cubic from the chord's guess.
double hermiteHeightAt(const Eigen::Vector3d& pa, const Eigen::Vector3d& va,
                       const Eigen::Vector3d& pb, const Eigen::Vector3d& vb, double h,
                       double plane_y) {
  auto at = [&](double s, int k) {
    const double s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * pa[k] + (s3 - 2 * s2 + s) * h * va[k] +
           (-2 * s3 + 3 * s2) * pb[k] + (s3 - s2) * h * vb[k];
  };
  auto slope = [&](double s, int k) {
    const double s2 = s * s;
    return (6 * s2 - 6 * s) * pa[k] + (3 * s2 - 4 * s + 1) * h * va[k] +
           (-6 * s2 + 6 * s) * pb[k] + (3 * s2 - 2 * s) * h * vb[k];
  };
  double s = (plane_y - pa.y()) / (pb.y() - pa.y());
  for (int it = 0; it < 4; ++it) {
    const double d = slope(s, 1);
    if (d == 0.0) break;
    s = std::clamp(s - (at(s, 1) - plane_y) / d, 0.0, 1.0);
  }
  return at(s, 2);
}

// One flight of T, the height of its first crossing of y = plane_y (NaN if none) and, if
// Sp_out is given, the sensitivity S_p = ∂p(T)/∂v₀: RK4 on the flight and its variational
// equations together, the exact derivative of the discrete flight. The flight's own steps are
// the same with or without it.
void flyWithSensitivity(const FlightModel& m, const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                        double T, double plane_y, Eigen::Vector3d& p, Eigen::Matrix3d* Sp_out,
                        double& z_plane) {
  const int n = std::max(1, static_cast<int>(std::ceil(T / m.step_s - 1e-9)));
  const double h = T / n;
  const double dir = plane_y < p0.y() ? -1.0 : 1.0;
  z_plane = std::numeric_limits<double>::quiet_NaN();
  p = p0;
  Eigen::Vector3d v = v0;
  Eigen::Matrix3d Sp = Eigen::Matrix3d::Zero(), Sv = Eigen::Matrix3d::Identity();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d pa = p, va = v;
    const Rk4Stages st = rk4Stages(m, v, h);
    if (Sp_out) {
      const Eigen::Matrix3d M1 = dragJacobianTimes(m, va, Sv);
      const Eigen::Matrix3d S2 = Sv + 0.5 * h * M1;
      const Eigen::Matrix3d M2 = dragJacobianTimes(m, st.v2, S2);
      const Eigen::Matrix3d S3 = Sv + 0.5 * h * M2;
      const Eigen::Matrix3d M3 = dragJacobianTimes(m, st.v3, S3);
      const Eigen::Matrix3d S4 = Sv + h * M3;
      const Eigen::Matrix3d M4 = dragJacobianTimes(m, st.v4, S4);
      Sp += h / 6.0 * (Sv + 2.0 * S2 + 2.0 * S3 + S4);
      Sv += h / 6.0 * (M1 + 2.0 * M2 + 2.0 * M3 + M4);
    }
    p += h / 6.0 * (v + 2.0 * st.v2 + 2.0 * st.v3 + st.v4);
    v += h / 6.0 * (st.a1 + 2.0 * st.a2 + 2.0 * st.a3 + st.a4);
    if (std::isnan(z_plane) && (p.y() - plane_y) * dir >= 0.0) {
      z_plane = hermiteHeightAt(pa, va, p, v, h, plane_y);
    }
  }
  if (Sp_out) *Sp_out = Sp;
}

}  // namespace

ReturnFlight solveReturnFlight(const FlightModel& m, const Eigen::Vector3d& p0,
                               const Eigen::Vector3d& target, double T, double plane_y,
                               const Eigen::Vector3d& v_start, Eigen::Matrix3d* jacobian) {
  ReturnFlight r;
  if (!(T > 0.0)) return r;
  Eigen::Vector3d v = v_start, p;
  Eigen::Matrix3d J;
  auto converged = [&](const Eigen::Vector3d& miss) {
    if (!(miss.norm() < 1e-6)) return false;
    r.ok = true;
    r.v_out = v;
    if (jacobian) *jacobian = J;
    return true;
  };
  if (jacobian && jacobian->allFinite()) {
    J = *jacobian;
    const Eigen::PartialPivLU<Eigen::Matrix3d> chord(J);
    for (int it = 0; it < 4 && v.allFinite(); ++it) {
      flyWithSensitivity(m, p0, v, T, plane_y, p, nullptr, r.z_at_plane_m);
      ++r.iterations;
      const Eigen::Vector3d miss = p - target;
      if (converged(miss)) return r;
      v -= chord.solve(miss);
    }
  }
  for (int it = 0; it < 30 && v.allFinite(); ++it) {
    flyWithSensitivity(m, p0, v, T, plane_y, p, &J, r.z_at_plane_m);
    ++r.iterations;
    const Eigen::Vector3d miss = p - target;
    if (converged(miss)) return r;
    v -= J.partialPivLu().solve(miss);
  }
  return r;
}

bool solveOutgoingVelocity(const FlightModel& m, const Eigen::Vector3d& p0,
                           const Eigen::Vector3d& target, double T, Eigen::Vector3d& v_out) {
  const Eigen::Vector3d v = ballisticVelocity(m, p0, target, T);
  if (m.drag_k_per_m == 0.0) {
    // Without drag the start is the exact solution; the integrator's landing would only
    // confirm it up to round-off (RK4 integrates the parabola exactly), so check the closed
    // form instead: same v_out, same verdict, no flight to integrate.
    const double T2 = T * T;
    Eigen::Vector3d p = p0 + v * T;
    p.z() -= 0.5 * m.g_mps2 * T2;
    if (!v.allFinite() || !((p - target).norm() < 1e-6)) return false;
    v_out = v;
    return true;
  }
  const ReturnFlight r = solveReturnFlight(m, p0, target, T, p0.y(), v);
  if (r.ok) v_out = r.v_out;
  return r.ok;
}

double heightAtPlane(const FlightModel& m, const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                     double y_plane, double max_s) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (m.drag_k_per_m == 0.0) {
    // Without drag y is linear in t: the crossing time and the parabola's height there.
    if (v0.y() == 0.0) return nan;
    const double t = (y_plane - p0.y()) / v0.y();
    if (!(t >= 0.0 && t <= max_s)) return nan;
    return p0.z() + v0.z() * t - 0.5 * m.g_mps2 * t * t;
  }
  Eigen::Vector3d p = p0, v = v0;
  const double dir = y_plane < p0.y() ? -1.0 : 1.0;
  for (double t = 0; t < max_s; t += m.step_s) {
    const Eigen::Vector3d pa = p, va = v;
    rk4(m, p, v, m.step_s);
    if ((p.y() - y_plane) * dir >= 0.0) return hermiteHeightAt(pa, va, p, v, m.step_s, y_plane);
  }
  return nan;
}

RacketAim racketFor(const Eigen::Vector3d& v_in, const Eigen::Vector3d& v_out, double eps) {
  if (!(eps >= 0.0 && eps <= 1.0)) throw std::invalid_argument("racket restitution outside [0, 1]");
  const Eigen::Vector3d dv = v_out - v_in;
  if (!(dv.norm() > 0.0)) throw std::invalid_argument("racketFor: v_out equals v_in");
  RacketAim a;
  a.n_W = dv.normalized();
  a.v_W = (a.n_W.dot(v_out) + eps * a.n_W.dot(v_in)) / (1.0 + eps) * a.n_W;
  return a;
}

Eigen::Vector3d reflect(const Eigen::Vector3d& v_in, const RacketAim& r, double eps) {
  return v_in + (1.0 + eps) * r.n_W.dot(r.v_W - v_in) * r.n_W;
}

}  // namespace ttsim::player
