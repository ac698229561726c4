#include "plugins/player/return_planner.h"

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ttsim::player {
namespace {

void derivative(const FlightModel& m, const Eigen::Vector3d& v, Eigen::Vector3d& a) {
  a = -m.drag_k_per_m * v.norm() * v;
  a.z() -= m.g_mps2;
}

void rk4(const FlightModel& m, Eigen::Vector3d& p, Eigen::Vector3d& v, double h) {
  Eigen::Vector3d a1, a2, a3, a4;
  derivative(m, v, a1);
  const Eigen::Vector3d v2 = v + 0.5 * h * a1;
  derivative(m, v2, a2);
  const Eigen::Vector3d v3 = v + 0.5 * h * a2;
  derivative(m, v3, a3);
  const Eigen::Vector3d v4 = v + h * a3;
  derivative(m, v4, a4);
  p += h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4);
  v += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
}

}  // namespace

void fly(const FlightModel& m, Eigen::Vector3d& p, Eigen::Vector3d& v, double duration_s) {
  if (!(duration_s > 0.0)) return;
  const int n = static_cast<int>(std::ceil(duration_s / m.step_s - 1e-9));
  const double h = duration_s / n;
  for (int i = 0; i < n; ++i) rk4(m, p, v, h);
}

bool solveOutgoingVelocity(const FlightModel& m, const Eigen::Vector3d& p0,
                           const Eigen::Vector3d& target, double T, Eigen::Vector3d& v_out) {
  Eigen::Vector3d v = (target - p0) / T;
  v.z() += 0.5 * m.g_mps2 * T;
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
  auto landing = [&](const Eigen::Vector3d& v0) {
    Eigen::Vector3d p = p0, vv = v0;
    fly(m, p, vv, T);
    return p;
  };
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector3d miss = landing(v) - target;
    if (miss.norm() < 1e-6) {
      v_out = v;
      return true;
    }
    if (m.drag_k_per_m == 0.0) break;  // drag-free start is exact up to RK4 round-off
    Eigen::Matrix3d J;
    const double e = 1e-4;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[k] = e;
      J.col(k) = (landing(v + d) - landing(v - d)) / (2 * e);
    }
    v -= J.partialPivLu().solve(miss);
    if (!v.allFinite()) return false;
  }
  const bool ok = (landing(v) - target).norm() < 1e-6;
  if (ok) v_out = v;
  return ok;
}

double heightAtPlane(const FlightModel& m, const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                     double y_plane, double max_s) {
  Eigen::Vector3d p = p0, v = v0;
  const double dir = y_plane < p0.y() ? -1.0 : 1.0;
  if (m.drag_k_per_m == 0.0) {
    // Without drag the RK4 steps are the parabola at t_k = k·step (RK4 is exact for it up
    // to round-off): find the same step by its y alone and interpolate between the same
    // two step points, without integrating the steps before it.
    auto at = [&](int k) {
      const double t = k * m.step_s;
      Eigen::Vector3d q = p0 + v0 * t;
      q.z() -= 0.5 * m.g_mps2 * t * t;
      return q;
    };
    int k = 0;
    for (double t = 0; t < max_s; t += m.step_s) {
      ++k;
      if ((p0.y() + v0.y() * (k * m.step_s) - y_plane) * dir >= 0.0) {
        const Eigen::Vector3d pa = at(k - 1), pb = at(k);
        const double s = (y_plane - pa.y()) / (pb.y() - pa.y());
        return pa.z() + s * (pb.z() - pa.z());
      }
    }
    return std::numeric_limits<double>::quiet_NaN();
  }
  for (double t = 0; t < max_s; t += m.step_s) {
    const Eigen::Vector3d pa = p;
    rk4(m, p, v, m.step_s);
    if ((p.y() - y_plane) * dir >= 0.0) {
      const double s = (y_plane - pa.y()) / (p.y() - pa.y());
      return pa.z() + s * (p.z() - pa.z());
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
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
