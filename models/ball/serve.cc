#include "models/ball/serve.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

namespace ttsim::ball {
namespace {

constexpr double kDt = 2e-3;   // RK4 step of the serve solver [s]; global error < 1e-5 m/s

// Placement of the hitting plane and the served area is not in the paper; see the rows of
// paperServeConfig.


void deriv(const BallParams& b, const Eigen::Matrix<double, 9, 1>& y, Eigen::Matrix<double, 9, 1>& d) {
  const Eigen::Vector3d v = y.segment<3>(3), w = y.segment<3>(6);
  d.segment<3>(0) = v;
  d.segment<3>(3) = Eigen::Vector3d(0, 0, -b.g_mps2) - b.drag_k * v.norm() * v + b.magnus_k * w.cross(v);
  d.segment<3>(6) = -b.spin_decay * w;
}

using Vec9 = Eigen::Matrix<double, 9, 1>;

Vec9 pack(const BallState& s) {
  Vec9 y;
  y << s.p_W, s.v_W, s.w_W;
  return y;
}
BallState unpack(const Vec9& y) {
  BallState s;
  s.p_W = y.segment<3>(0);
  s.v_W = y.segment<3>(3);
  s.w_W = y.segment<3>(6);
  return s;
}

Vec9 rk4(const BallParams& b, const Vec9& y, double h) {
  Vec9 k1, k2, k3, k4;
  deriv(b, y, k1);
  deriv(b, y + 0.5 * h * k1, k2);
  deriv(b, y + 0.5 * h * k2, k3);
  deriv(b, y + h * k3, k4);
  return y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// Fly from y0 in direction sign(h) until p_y crosses y_target; the last step is shortened
// so that the crossing is hit (to the Newton accuracy of a linear estimate refined twice).
// Returns false if not reached within max_time. `visit` sees every state on the way.
template <class Visit>
bool flyToY(const BallParams& b, Vec9& y, double y_target, double h, double max_time, double& t,
            Visit&& visit) {
  t = 0.0;
  while (std::abs(t) < max_time) {
    const Vec9 next = rk4(b, y, h);
    const double f0 = y[1] - y_target, f1 = next[1] - y_target;
    if ((f0 < 0.0) != (f1 < 0.0) || f1 == 0.0) {
      // Safeguarded Newton on the step length (3 iterations).
      double lo = 0.0, hi = h;
      double s = h * f0 / (f0 - f1);
      for (int it = 0; it < 3; ++it) {
        const Vec9 ys = rk4(b, y, s);
        const double fs = ys[1] - y_target;
        if ((fs < 0.0) == (f0 < 0.0)) lo = s; else hi = s;
        const double vy = ys[4];
        s = std::clamp(s - fs / vy, std::min(lo, hi), std::max(lo, hi));
      }
      y = rk4(b, y, s);
      t += s;
      visit(y);
      return true;
    }
    y = next;
    t += h;
    visit(y);
  }
  return false;
}

void requireRange(double lo, double hi, const char* what) {
  if (!(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi)) {
    throw std::invalid_argument(std::string("ServeConfig.") + what + ": expected min <= max, got [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}

}  // namespace

void propagateFlight(const BallParams& ball, BallState& state, double duration_s, double dt_s) {
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(duration_s) / dt_s)));
  const double h = duration_s / n;
  Vec9 y = pack(state);
  for (int i = 0; i < n; ++i) y = rk4(ball, y, h);
  state = unpack(y);
}

proto::ServeConfig paperServeConfig(ServeMode mode, const TableGeometry& table) {
  proto::ServeConfig c;
  struct Row {
    const char* name;
    double w, d, vx0, vx1, vy0, vy1, vz0, vz1, vmax;
    double plane_behind_end_line, area_before_plane;
  };
  // Placement (last two columns) is not in the paper: it was chosen by trying a few values
  // against Table 1, i.e. it is a calibration, reported as such. Physically: Table 1 has
  // balls arriving up to 3 m/s downwards at 2.6-3 m/s towards the robot (exp. 2); a ball that
  // passes the end line at table height falling at ~1.5 m/s needs ~0.16 s (~0.45 m) more to
  // fall that fast, so the plane lies 0.5-0.6 m behind the end line. The area centre lies
  // 1.3-1.4 m in front of the plane, so each area stays inside the robot's court and the
  // incoming ball clears the net.
  // Areas: paper §3.3; velocity boxes: Table 1 (reference/paper_results.md).
  static const Row rows[] = {
      {"simulation", 1.1, 0.3, -0.92, 0.34, 1.88, 4.03, -2.11, 1.23, 4.64, 0.5, 1.3},
      {"oscillating_launcher", 0.7, 0.4, -0.66, 0.00, 2.80, 3.27, -2.75, -1.03, 4.33, 0.6, 1.4},
      {"fixed_launcher", 0.25, 0.25, -0.49, -0.22, 2.59, 2.99, -3.04, -1.55, 4.29, 0.6, 1.4},
      {"human_opponent", 0.8, 0.6, -0.92, 0.57, 2.03, 4.04, -2.02, 0.29, 4.61, 0.6, 1.4},
  };
  const Row& r = rows[static_cast<int>(mode)];
  c.set_name(r.name);
  c.set_hit_plane_y_m(table.y_near_m + r.plane_behind_end_line);
  c.set_area_center_x_m(0.0);
  c.set_area_center_y_m(table.y_near_m + r.plane_behind_end_line - r.area_before_plane);
  c.set_area_width_x_m(r.w);
  c.set_area_depth_y_m(r.d);
  c.set_exit_plane_y_m(table.y_far_m - 0.2);
  c.set_vx_min_mps(r.vx0);
  c.set_vx_max_mps(r.vx1);
  c.set_vy_min_mps(r.vy0);
  c.set_vy_max_mps(r.vy1);
  c.set_vz_min_mps(r.vz0);
  c.set_vz_max_mps(r.vz1);
  c.set_v_max_mps(r.vmax);
  return c;
}

Serve sampleServe(const proto::ServeConfig& c, const BallParams& b, const TableGeometry& table,
                  RngStream& rng) {
  requireRange(c.vx_min_mps(), c.vx_max_mps(), "vx");
  requireRange(c.vy_min_mps(), c.vy_max_mps(), "vy");
  requireRange(c.vz_min_mps(), c.vz_max_mps(), "vz");
  if (!(c.vy_min_mps() > 0.0)) throw std::invalid_argument("ServeConfig.vy_min_mps: expected > 0 (towards the robot)");
  const double hw = 0.5 * c.area_width_x_m(), hd = 0.5 * c.area_depth_y_m();
  if (!table.onRobotCourt(c.area_center_x_m() - hw, c.area_center_y_m() - hd) ||
      !table.onRobotCourt(c.area_center_x_m() + hw, c.area_center_y_m() + hd)) {
    throw std::invalid_argument("ServeConfig area: expected inside the robot's court");
  }
  if (!(c.hit_plane_y_m() > c.area_center_y_m() + hd) || !(c.exit_plane_y_m() < table.y_net_m)) {
    throw std::invalid_argument("ServeConfig: expected exit plane < net < area < hitting plane in y");
  }
  const double r = b.radius_m;
  const double z_contact = table.z_top_m + r;
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();

  for (std::uint32_t attempt = 1; attempt <= c.max_attempts(); ++attempt) {
    // The draw: bounce point, velocity at the plane, spin (fixed number of draws per attempt).
    const Eigen::Vector3d bounce(c.area_center_x_m() + rng.uniform(-hw, hw),
                                 c.area_center_y_m() + rng.uniform(-hd, hd), z_contact);
    const Eigen::Vector3d v_hit(rng.uniform(c.vx_min_mps(), c.vx_max_mps()),
                                rng.uniform(c.vy_min_mps(), c.vy_max_mps()),
                                rng.uniform(c.vz_min_mps(), c.vz_max_mps()));
    const double sm = c.spin_max_radps();
    const Eigen::Vector3d w0(rng.uniform(-sm, sm), rng.uniform(-sm, sm), rng.uniform(-sm, sm));
    if (v_hit.norm() > c.v_max_mps()) continue;

    // Post-bounce velocity v⁺ that reaches the plane with v_hit: Newton on the RK4 flight,
    // with an outer loop for the spin the bounce leaves (ω⁺ depends on v⁻).
    Eigen::Vector3d w_minus = w0, w_plus = w0;
    Eigen::Vector3d v_plus(v_hit.x(), v_hit.y(), 0.0);
    {
      const double tau0 = (c.hit_plane_y_m() - bounce.y()) / v_hit.y();
      v_plus.z() = v_hit.z() + b.g_mps2 * tau0;
    }
    Eigen::Vector3d v_minus = Eigen::Vector3d::Zero();
    double tau = 0.0, apex = 0.0;
    bool ok = true, second_bounce = false;
    for (int outer = 0; outer < 4 && ok; ++outer) {
      auto arrive = [&](const Eigen::Vector3d& vp, double& t_out, double& apex_out) {
        Vec9 y;
        y << bounce, vp, w_plus;
        apex_out = bounce.z();
        second_bounce = false;   // of the last evaluated v⁺, i.e. the solution
        const bool reached = flyToY(b, y, c.hit_plane_y_m(), kDt, 3.0, t_out, [&](const Vec9& s) {
          apex_out = std::max(apex_out, s[2]);
          if (s[1] <= table.y_near_m + r && s[2] < z_contact) second_bounce = true;
        });
        if (!reached) return Eigen::Vector3d(Eigen::Vector3d::Constant(1e9));
        return Eigen::Vector3d(y.segment<3>(3) - v_hit);
      };
      // Quasi-Newton with the drag-free Jacobian of v_hit(v⁺): v_hit = (vx⁺, vy⁺, vz⁺ − g τ)
      // with τ = Δy / vy⁺, so ∂vz_hit/∂vy⁺ = g τ / vy⁺; drag and Magnus only perturb it, and
      // the iteration contracts at their relative size (~0.2 per step).
      // Broyden's update refines that Jacobian from the iterates (superlinear convergence).
      Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
      J(2, 1) = b.g_mps2 * ((c.hit_plane_y_m() - bounce.y()) / v_plus.y()) / v_plus.y();
      Eigen::Vector3d f = arrive(v_plus, tau, apex);
      for (int it = 0; it < 40 && f.norm() >= 1e-10; ++it) {
        if (f.norm() > 1e8 || it == 39) { ok = false; break; }
        const Eigen::Vector3d dx = -J.lu().solve(f);
        v_plus += dx;
        if (!(v_plus.y() > 0.1)) { ok = false; break; }
        const Eigen::Vector3d f_new = arrive(v_plus, tau, apex);
        J += ((f_new - f) - J * dx) * dx.transpose() / dx.squaredNorm();
        f = f_new;
      }
      if (!ok) break;
      // Invert the table's impact law: v⁻ with applyImpact(v⁻, ω⁻) = v⁺.
      v_minus = Eigen::Vector3d(v_plus.x(), v_plus.y(), -v_plus.z() / b.table.restitution);
      for (int it = 0; it < 30; ++it) {
        const ImpactResult out = applyImpact(v_minus, w_minus, n, Eigen::Vector3d::Zero(), b.table);
        const Eigen::Vector3d f = out.v_W - v_plus;
        if (f.norm() < 1e-12) break;
        Eigen::Matrix3d J;
        for (int k = 0; k < 3; ++k) {
          Eigen::Vector3d e = Eigen::Vector3d::Zero();
          e[k] = 1e-7;
          J.col(k) = (applyImpact(v_minus + e, w_minus, n, Eigen::Vector3d::Zero(), b.table).v_W - out.v_W) / 1e-7;
        }
        v_minus -= J.lu().solve(f);
        if (it == 29) ok = false;
      }
      if (!ok || !(v_minus.z() < 0.0)) { ok = false; break; }
      const Eigen::Vector3d w_next = applyImpact(v_minus, w_minus, n, Eigen::Vector3d::Zero(), b.table).w_W;
      if ((w_next - w_plus).norm() < 1e-7) break;
      w_plus = w_next;
    }
    if (!ok) continue;
    if (v_plus.z() < c.min_rise_speed_mps()) continue;
    // The ball must not come down on the table again before the plane.
    if (second_bounce) continue;
    if (apex - table.z_top_m - r > c.max_apex_m()) continue;

    // Backwards from the bounce to the exit plane: clear the net, stay above the table.
    Vec9 y;
    y << bounce, v_minus, w_minus;
    bool plausible = true;
    double prev_y = bounce.y();
    double t_back = 0.0;
    const bool reached = flyToY(b, y, c.exit_plane_y_m(), -kDt, 3.0, t_back, [&](const Vec9& s) {
      const bool over_table = std::abs(s[0]) <= 0.5 * table.width_m + r &&
                              s[1] >= table.y_far_m - r && s[1] <= table.y_near_m + r;
      if (over_table && s[2] < z_contact) plausible = false;
      if (prev_y >= table.y_net_m && s[1] < table.y_net_m &&
          s[2] < table.net.hi.z() + r + c.net_clearance_m()) {
        plausible = false;
      }
      prev_y = s[1];
    });
    if (!reached || !plausible) continue;
    const double z_rel = y[2] - table.z_top_m;
    if (z_rel < c.exit_z_min_m()) continue;
    if (z_rel > c.exit_z_max_m()) continue;

    Serve s;
    s.p_W = y.segment<3>(0);
    s.v_W = y.segment<3>(3);
    s.w_W = y.segment<3>(6);
    s.bounce_W = bounce;
    s.v_hit_W = v_hit;
    s.time_to_bounce_s = -t_back;
    s.time_bounce_to_plane_s = tau;
    s.attempts = attempt;
    return s;
  }
  throw ServeInfeasible("sampleServe(" + c.name() + "): no plausible serve in " +
                        std::to_string(c.max_attempts()) + " draws");
}

PlaneCrossing flyToHittingPlane(BallModel& ball, const Serve& serve, double t0_s, double y_plane_m,
                                double t_max_s) {
  PlaneCrossing out;
  ball.launch(t0_s, serve.p_W, serve.v_W, serve.w_W);
  int robot_bounces = 0;
  // One integrator step per call (frontier just past the integrator's time), so the window
  // [interpolationStart, interpolationEnd] always holds the part of the flight not yet
  // searched for the crossing.
  while (ball.inFlight() && ball.interpolationEnd() < t0_s + t_max_s) {
    const Advance a = ball.advanceToSeconds(ball.integratorTime() + 1e-9);
    if (a.state_event) {
      const ContactRecord& c = ball.contacts().back();
      out.contacts.push_back(c.surface);
      if (c.surface != proto::TABLE_ROBOT_SIDE || ++robot_bounces > 1) return out;
      continue;
    }
    if (robot_bounces != 1) continue;
    double lo = ball.interpolationStart(), hi = ball.interpolationEnd();
    const BallState s_hi = ball.stateAt(hi);
    if (s_hi.p_W.y() < y_plane_m) continue;
    // Safeguarded Newton on the interpolant.
    double tc = hi - (s_hi.p_W.y() - y_plane_m) / s_hi.v_W.y();
    for (int it = 0; it < 60; ++it) {
      if (!(tc > lo && tc < hi)) tc = 0.5 * (lo + hi);
      const BallState sc = ball.stateAt(tc);
      const double f = sc.p_W.y() - y_plane_m;
      if (std::abs(f) < 1e-12) break;
      if (f > 0) hi = tc; else lo = tc;
      tc -= f / sc.v_W.y();
    }
    out.reached = true;
    out.t_s = tc;
    out.state = ball.stateAt(tc);
    return out;
  }
  return out;
}

}  // namespace ttsim::ball
