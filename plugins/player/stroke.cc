#include "plugins/player/stroke.h"

#include "plugins/player/stroke_finish.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace ttsim::player {

HitPlanner::HitPlanner(const proto::AnalyticPlayerConfig& config,
                       const kinematics::WamKinematicParams& kin, const CourtModel& court,
                       const Vector7d& qd_max, const Vector7d& rest)
    : cfg_(config), kin_(kin), court_(court), qd_max_(qd_max), rest_(rest) {
  flight_.g_mps2 = cfg_.gravity_mps2();
  flight_.drag_k_per_m = cfg_.drag_k_per_m();
  flight_.step_s = cfg_.flight_step_s();
  if (!(flight_.step_s > 0.0 && flight_.step_s <= 0.05)) {
    throw std::invalid_argument("flight_step_s = " + std::to_string(flight_.step_s) +
                                ": expected a step in (0, 0.05] s");
  }
  if (!(cfg_.flight_time_min_s() > 0 && cfg_.flight_time_max_s() >= cfg_.flight_time_min_s() &&
        cfg_.flight_time_step_s() > 0)) {
    throw std::invalid_argument(
        "flight_time_min_s/max_s/step_s: expected 0 < min <= max and a positive step");
  }
  if (!(cfg_.swing_s() > 0 && cfg_.follow_through_s() > 0 && cfg_.return_s() > 0)) {
    throw std::invalid_argument("swing_s, follow_through_s, return_s: expected positive durations");
  }
  if (!(cfg_.racket_restitution() >= 0 && cfg_.racket_restitution() <= 1)) {
    throw std::invalid_argument("racket_restitution: expected a value in [0, 1]");
  }
}

HitPlan HitPlanner::plan(double t_hit_s, const Eigen::Vector3d& p_ball,
                         const Eigen::Vector3d& v_in, const Vector7d& q_seed,
                         double speed_scale, const Clearance& clearance,
                         double wanted_m, kinematics::IkRunMemo* ik_memo) const {
  HitPlan h = aim(t_hit_s, p_ball, v_in, speed_scale);
  if (h.reason.empty()) reach(h, q_seed, clearance, wanted_m, ik_memo);
  return h;
}

HitPlan HitPlanner::aim(double t_hit_s, const Eigen::Vector3d& p_ball, const Eigen::Vector3d& v_in,
                        double speed_scale, AimMemo* memo) const {
  std::vector<HitPlan> all = aimAll(t_hit_s, p_ball, v_in, speed_scale, memo);
  return all.empty() ? noReturnFlight(t_hit_s, p_ball, v_in) : all.front();
}

bool HitPlanner::keepFlightTime(std::vector<HitPlan>& aims, double flight_time_s) {
  // The candidate flight times are one grid (flight_time_min_s + k step), so the committed
  // one is met again exactly, up to the rounding of its sum.
  const auto same = std::find_if(aims.begin(), aims.end(), [flight_time_s](const HitPlan& h) {
    return std::abs(h.flight_time_s - flight_time_s) < 1e-9;
  });
  if (same == aims.end()) return false;
  std::rotate(aims.begin(), same, same + 1);
  return true;
}

HitPlan HitPlanner::noReturnFlight(double t_hit_s, const Eigen::Vector3d& p_ball,
                                   const Eigen::Vector3d& v_in) {
  HitPlan h;
  h.t_hit_s = t_hit_s;
  h.p_ball_W = p_ball;
  h.v_in_W = v_in;
  h.reason = "no return flight clears the net";
  return h;
}

std::vector<HitPlan> HitPlanner::aimAll(double t_hit_s, const Eigen::Vector3d& p_ball,
                                        const Eigen::Vector3d& v_in, double speed_scale,
                                        AimMemo* memo) const {
  std::vector<HitPlan> all;
  const double eps = cfg_.racket_restitution();
  const double clear_z = court_.net_top_z_m + cfg_.ball_radius_m() + cfg_.net_clearance_m();
  // The return flights: every candidate flight time that clears the net, slowest racket first.
  const int n = static_cast<int>(
      std::floor((cfg_.flight_time_max_s() - cfg_.flight_time_min_s()) / cfg_.flight_time_step_s() +
                 1e-9));
  // With drag, each flight time's shooting starts from the memo's answer for it, else from
  // its ballistic velocity plus the previous flight time's drag correction (which changes
  // slowly with T), and reads the net height off its own last flight.
  const bool drag = flight_.drag_k_per_m != 0.0;
  if (memo && drag) {
    memo->v_out.resize(n + 1, Eigen::Vector3d::Constant(std::nan("")));
    memo->jacobian.resize(n + 1, Eigen::Matrix3d::Constant(std::nan("")));
  }
  Eigen::Vector3d correction = Eigen::Vector3d::Zero();
  for (int i = 0; i <= n; ++i) {
    const double T = cfg_.flight_time_min_s() + i * cfg_.flight_time_step_s();
    Eigen::Vector3d v_out;
    double z_net;
    if (drag) {
      const Eigen::Vector3d v0 = ballisticVelocity(flight_, p_ball, court_.target_W, T);
      const bool warm = memo && memo->v_out[i].allFinite() && memo->jacobian[i].allFinite();
      const Eigen::Vector3d start =
          warm ? Eigen::Vector3d(memo->v_out[i] -
                                 memo->jacobian[i].partialPivLu().solve(p_ball - memo->p_ball_W))
               : Eigen::Vector3d(v0 + correction);
      const ReturnFlight r = solveReturnFlight(flight_, p_ball, court_.target_W, T,
                                               court_.net_y_m, start,
                                               memo ? &memo->jacobian[i] : nullptr);
      if (memo && !r.ok) {
        memo->v_out[i] = Eigen::Vector3d::Constant(std::nan(""));
        memo->jacobian[i] = Eigen::Matrix3d::Constant(std::nan(""));
      } else if (memo) {
        memo->v_out[i] = r.v_out;
      }
      if (!r.ok) continue;
      correction = r.v_out - v0;
      v_out = r.v_out;
      z_net = r.z_at_plane_m;
    } else {
      if (!solveOutgoingVelocity(flight_, p_ball, court_.target_W, T, v_out)) continue;
      z_net = heightAtPlane(flight_, p_ball, v_out, court_.net_y_m, T + 0.1);
    }
    if (!(z_net >= clear_z)) continue;
    if ((v_out - v_in).norm() == 0.0) continue;
    HitPlan h;
    h.t_hit_s = t_hit_s;
    h.p_ball_W = p_ball;
    h.v_in_W = v_in;
    h.flight_time_s = T;
    h.v_out_W = v_out;
    h.racket = racketFor(v_in, v_out, eps);
    all.push_back(h);
  }
  if (memo && drag) memo->p_ball_W = p_ball;
  // Slowest racket first; among equal speeds the shorter flight (a stable sort of the flight
  // times' order).
  std::stable_sort(all.begin(), all.end(), [](const HitPlan& a, const HitPlan& b) {
    return a.racket.v_W.norm() < b.racket.v_W.norm();
  });
  for (HitPlan& h : all) {
    h.racket.v_W *= speed_scale;
    // The racket centre sits behind the ball along the normal at the moment of contact.
    h.p_racket_W = p_ball - (cfg_.ball_radius_m() + 0.5 * cfg_.racket_thickness_m()) * h.racket.n_W;
  }
  return all;
}

void HitPlanner::reach(HitPlan& h, const Vector7d& q_seed, const Clearance& clearance,
                       double wanted_m, kinematics::IkRunMemo* ik_memo, int ik_restarts) const {
  kinematics::IkOptions o;
  o.posture = rest_;
  o.limit_margin_rad = cfg_.limit_margin_rad();
  if (ik_restarts >= 0) o.restarts = ik_restarts;
  kinematics::IkResult ik =
      kin_.solveIk(h.p_racket_W, h.racket.n_W, q_seed, o, h.q_hit, ik_memo);
  if (clearance && (!ik.converged || clearance(h.q_hit) < wanted_m)) {
    double best = ik.converged ? clearance(h.q_hit) : -std::numeric_limits<double>::infinity();
    // The IK's restarts after its seed (the posture, the middle of the limits, the fixed
    // sequence) do not depend on the seed, and the posture and target are the same for every
    // call here. If the first call got past its seed, those restarts were tried already: each
    // failed, or the first to converge gave q_hit itself, whose clearance cannot beat `best`.
    // So the further seeds need only their own start: the result is the same, bit for bit.
    kinematics::IkOptions o_seed_only = o;
    if (ik.starts > 1) o_seed_only.restarts = 0;
    for (int j : {0, 2}) {
      for (double turn : {-0.5, 0.5}) {
        Vector7d seed = rest_, q;
        seed[j] += turn;
        const kinematics::IkResult r =
            kin_.solveIk(h.p_racket_W, h.racket.n_W, seed, o_seed_only, q, ik_memo);
        if (!r.converged) continue;
        const double c = clearance(q);
        if (c > best) {
          best = c;
          ik = r;
          h.q_hit = q;
        }
      }
    }
  }
  if (!ik.converged) {
    std::ostringstream os;
    os << "unreachable: IK residual " << ik.position_error_m << " m, " << ik.angle_error_rad
       << " rad";
    h.reason = os.str();
    return;
  }
  // Joint velocity at the hit: the least-norm q̇ with racket velocity v_R and no rotation.
  Eigen::Isometry3d X;
  kinematics::Matrix67d J;
  kin_.racketJacobian(h.q_hit, X, J);
  Eigen::Matrix<double, 6, 1> b;
  b << h.racket.v_W, Eigen::Vector3d::Zero();
  const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose();
  h.qd_hit = J.transpose() * JJt.ldlt().solve(b);
  for (int i = 0; i < 7; ++i) {
    if (!(std::abs(h.qd_hit[i]) <= cfg_.velocity_margin() * qd_max_[i])) {
      std::ostringstream os;
      os << "unreachable: joint " << i + 1 << " would need " << h.qd_hit[i] << " rad/s at the hit";
      h.reason = os.str();
      return;
    }
  }
  h.ok = true;
}

StrokeTrajectory::StrokeTrajectory(std::vector<arm::QuinticTrajectory> segments)
    : segments_(std::move(segments)) {
  if (segments_.empty()) throw std::invalid_argument("StrokeTrajectory: no segments");
}

void StrokeTrajectory::evaluate(double t, Vector7d& q, Vector7d& qd, Vector7d& qdd) const {
  for (std::size_t i = 0; i + 1 < segments_.size(); ++i) {
    if (t < segments_[i].endTime_s()) {
      segments_[i].evaluate(t, q, qd, qdd);
      return;
    }
  }
  segments_.back().evaluate(t, q, qd, qdd);
}

namespace {

Vector7d clampInto(const Vector7d& q, const kinematics::WamKinematics& kin, double margin) {
  const auto& p = kin.params();
  return q.cwiseMax(p.q_min_rad + Vector7d::Constant(margin))
      .cwiseMin(p.q_max_rad - Vector7d::Constant(margin));
}

}  // namespace

std::shared_ptr<const StrokeTrajectory> planStroke(
    const HitPlan& hit, double t0, const Vector7d& q0, const Vector7d& qd0, const Vector7d& qdd0,
    const StageTimes& st, const Vector7d& rest, const kinematics::WamKinematics& kin,
    const Vector7d& qd_max, double velocity_margin, double margin, std::string* why,
    const ClearanceCheck& clear) {
  auto stroke = buildStroke(hit, t0, q0, qd0, qdd0, st, rest, kin, margin, why);
  if (!stroke) return nullptr;
  // Feasibility, sampled: inside the limits, below the velocity limits, clear of the table.
  StrokeFault fault = firstStrokeFault(*stroke, t0, hit.t_hit_s, kin, qd_max, velocity_margin, clear);
  if (!fault.found) return stroke;
  if (why) *why = std::move(fault.why);
  return nullptr;
}

std::shared_ptr<const StrokeTrajectory> buildStroke(
    const HitPlan& hit, double t0, const Vector7d& q0, const Vector7d& qd0, const Vector7d& qdd0,
    const StageTimes& st, const Vector7d& rest, const kinematics::WamKinematics& kin,
    double margin, std::string* why) {
  const double lead = hit.t_hit_s - t0;
  if (lead < 0.08) {
    if (why) *why = "too late: " + std::to_string(lead) + " s before the hit";
    return nullptr;
  }
  const Vector7d zero = Vector7d::Zero();
  std::vector<arm::QuinticTrajectory> seg;
  const double prepare_s = lead - st.swing_s;
  if (prepare_s >= 0.1) {
    const Vector7d q_back =
        clampInto(hit.q_hit - st.backswing_fraction * st.swing_s * hit.qd_hit, kin, margin);
    seg.emplace_back(t0, prepare_s, q0, qd0, qdd0, q_back, zero, zero);
    seg.emplace_back(t0 + prepare_s, st.swing_s, q_back, zero, zero, hit.q_hit, hit.qd_hit, zero);
  } else {
    seg.emplace_back(t0, lead, q0, qd0, qdd0, hit.q_hit, hit.qd_hit, zero);
  }
  // Follow-through: a quintic from the hit velocity to rest covers half of v·T.
  const Vector7d q_ft = clampInto(hit.q_hit + 0.5 * st.follow_through_s * hit.qd_hit, kin, margin);
  seg.emplace_back(hit.t_hit_s, st.follow_through_s, hit.q_hit, hit.qd_hit, zero, q_ft, zero, zero);
  seg.emplace_back(hit.t_hit_s + st.follow_through_s, st.return_s, q_ft, zero, zero, rest, zero,
                   zero);
  return std::make_shared<StrokeTrajectory>(std::move(seg));
}

}  // namespace ttsim::player
