#include "plugins/player/stroke_finish.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ttsim::player {

StrokeFault firstStrokeFault(const arm::JointTrajectory& stroke, double t0, double t_hit_s,
                             const kinematics::WamKinematics& kin, const Vector7d& qd_max,
                             double velocity_margin, const ClearanceCheck& clear) {
  // planStroke's loop (stroke.cc), with the sample's time kept: the same accumulated t, the
  // table first and then the joints in order at each sample.
  StrokeFault f;
  Vector7d q, qd, qdd;
  const auto& p = kin.params();
  int k = 0;
  for (double t = t0; t <= stroke.endTime_s(); t += 0.005, ++k) {
    stroke.evaluate(t, q, qd, qdd);
    if (clear && k % 2 == 0 && !clear(q, &f.why)) {
      f.why += " at " + std::to_string(t - t_hit_s) + " s from the hit";
      f.found = true;
      f.t_s = t;
      return f;
    }
    for (int i = 0; i < 7; ++i) {
      if (q[i] < p.q_min_rad[i] || q[i] > p.q_max_rad[i]) {
        f.why = "stroke leaves the limits of joint " + std::to_string(i + 1);
      } else if (std::abs(qd[i]) > velocity_margin * qd_max[i]) {
        f.why = "stroke exceeds the velocity limit of joint " + std::to_string(i + 1);
      } else {
        continue;
      }
      f.found = true;
      f.t_s = t;
      return f;
    }
  }
  return f;
}

BrakedStroke::BrakedStroke(std::shared_ptr<const arm::JointTrajectory> stroke, double cut_s,
                           const Vector7d& decel)
    : stroke_(std::move(stroke)), cut_s_(cut_s) {
  if (!stroke_) throw std::invalid_argument("BrakedStroke: null stroke");
  if (!std::isfinite(cut_s_)) throw std::invalid_argument("BrakedStroke: cut_s is not finite");
  for (int i = 0; i < 7; ++i) {
    if (!(decel[i] > 0.0) || !std::isfinite(decel[i])) {
      throw std::invalid_argument("BrakedStroke: deceleration of joint " + std::to_string(i + 1) +
                                  " = " + std::to_string(decel[i]) +
                                  ": expected a finite value > 0");
    }
  }
  Vector7d qdd;
  stroke_->evaluate(cut_s_, q_c_, qd_c_, qdd);
  // The slowest joint to stop sets t_b; the others brake more gently so all stop together
  // and the racket's path stays the straight continuation in joint space.
  for (int i = 0; i < 7; ++i) tb_ = std::max(tb_, std::abs(qd_c_[i]) / decel[i]);
  q_stop_ = q_c_ + 0.5 * tb_ * qd_c_;
}

void BrakedStroke::evaluate(double t, Vector7d& q, Vector7d& qd, Vector7d& qdd) const {
  if (t < cut_s_) {
    stroke_->evaluate(t, q, qd, qdd);
    return;
  }
  // Stopped from endTime_s() on (compared in absolute time, as the arm asks), also when it
  // was already at rest at the cut (t_b = 0).
  const double tau = std::min(t - cut_s_, tb_);
  if (t >= endTime_s() || tau >= tb_) {
    q = q_stop_;
    qd.setZero();
    qdd.setZero();
    return;
  }
  q = q_c_ + qd_c_ * (tau - 0.5 * tau * tau / tb_);
  qd = qd_c_ * (1.0 - tau / tb_);
  qdd = -qd_c_ / tb_;
}

std::shared_ptr<const BrakedStroke> brakeAfterHit(
    std::shared_ptr<const arm::JointTrajectory> stroke, double t_hit_s, double fault_t_s,
    const Vector7d& qdd_max, const FinishOptions& o) {
  const double cut_s = t_hit_s + o.delay_s;
  if (!(fault_t_s > cut_s)) return nullptr;
  return std::make_shared<BrakedStroke>(std::move(stroke), cut_s, o.deceleration * qdd_max);
}

std::shared_ptr<const arm::JointTrajectory> planStrokeOrBrake(
    const HitPlan& hit, double t0, const Vector7d& q0, const Vector7d& qd0, const Vector7d& qdd0,
    const StageTimes& stages, const Vector7d& rest, const kinematics::WamKinematics& kin,
    const Vector7d& qd_max, double velocity_margin, double margin, const Vector7d& qdd_max,
    const FinishOptions& o, std::string* why, bool* braked, const ClearanceCheck& clear) {
  if (braked) *braked = false;
  auto stroke = buildStroke(hit, t0, q0, qd0, qdd0, stages, rest, kin, margin, why);
  if (!stroke) return nullptr;
  const StrokeFault f =
      firstStrokeFault(*stroke, t0, hit.t_hit_s, kin, qd_max, velocity_margin, clear);
  if (!f.found) return stroke;
  const auto when = [&](const StrokeFault& g) {
    // The table reason carries its time already; the joint reasons get it here.
    return g.why.find(" s from the hit") != std::string::npos
               ? g.why
               : g.why + " at " + std::to_string(g.t_s - hit.t_hit_s) + " s from the hit";
  };
  auto finished = brakeAfterHit(stroke, hit.t_hit_s, f.t_s, qdd_max, o);
  if (!finished) {
    if (why) *why = when(f);
    return nullptr;
  }
  const StrokeFault g =
      firstStrokeFault(*finished, t0, hit.t_hit_s, kin, qd_max, velocity_margin, clear);
  if (g.found) {
    if (why) *why = when(f) + "; braking after the hit instead: " + when(g);
    return nullptr;
  }
  if (braked) *braked = true;
  return finished;
}

}  // namespace ttsim::player
