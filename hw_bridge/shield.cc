#include "hw_bridge/shield.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ttsim::hwb {
namespace {

bool readVec(const google::protobuf::RepeatedField<double>& f, int offset, Vector7d& v) {
  if (f.size() < offset + kDof) return false;
  for (int i = 0; i < kDof; ++i) v[i] = f.Get(offset + i);
  return true;
}
void addVec(google::protobuf::RepeatedField<double>* f, const Vector7d& v) {
  for (int i = 0; i < kDof; ++i) f->Add(v[i]);
}

}  // namespace

JointLimits JointLimits::fromParams(const proto::ArmParams& p) {
  JointLimits l;
  for (int i = 0; i < kDof; ++i) {
    l.q_min_rad[i] = p.joint(i).q_min_rad();
    l.q_max_rad[i] = p.joint(i).q_max_rad();
    l.qd_max_radps[i] = p.joint(i).velocity_max_radps();
    l.tau_max_nm[i] = p.joint(i).torque_max_nm();
    if (p.joint(i).acceleration_max_radps2() > 0) {
      l.qdd_max_radps2[i] = p.joint(i).acceleration_max_radps2();
    }
  }
  return l;
}

Limits JointLimits::toProto() const {
  Limits l;
  addVec(l.mutable_q_min_rad(), q_min_rad);
  addVec(l.mutable_q_max_rad(), q_max_rad);
  addVec(l.mutable_qd_max_radps(), qd_max_radps);
  addVec(l.mutable_tau_max_nm(), tau_max_nm);
  return l;
}

bool JointLimits::tighten(const Limits& r, std::string& error) {
  JointLimits next = *this;
  struct Field {
    const char* name;
    const google::protobuf::RepeatedField<double>& values;
    Vector7d& target;
    bool lower_is_tighter;  // q_min: higher is tighter
  };
  Field fields[] = {{"q_min_rad", r.q_min_rad(), next.q_min_rad, false},
                    {"q_max_rad", r.q_max_rad(), next.q_max_rad, true},
                    {"qd_max_radps", r.qd_max_radps(), next.qd_max_radps, true},
                    {"tau_max_nm", r.tau_max_nm(), next.tau_max_nm, true}};
  for (auto& f : fields) {
    if (f.values.empty()) continue;
    if (f.values.size() != kDof) {
      error = std::string("limits.") + f.name + ": expected 7 values, got " +
              std::to_string(f.values.size());
      return false;
    }
    for (int i = 0; i < kDof; ++i) {
      const double v = f.values.Get(i), cur = f.target[i];
      const bool tighter = std::isfinite(v) && (f.lower_is_tighter ? v <= cur : v >= cur);
      if (!tighter) {
        std::ostringstream os;
        os << "limits." << f.name << "[" << i << "] = " << v << ": may only tighten the current "
           << cur << " (" << (f.lower_is_tighter ? "<=" : ">=") << ")";
        error = os.str();
        return false;
      }
      f.target[i] = v;
    }
  }
  for (int i = 0; i < kDof; ++i) {
    if (!(next.q_min_rad[i] < next.q_max_rad[i]) || !(next.qd_max_radps[i] > 0) ||
        !(next.tau_max_nm[i] > 0)) {
      error = "limits of joint " + std::to_string(i + 1) +
              ": expected q_min < q_max and positive rates and torques";
      return false;
    }
  }
  *this = next;
  return true;
}

bool Segment::evaluate(std::int64_t tick, double dt_s, Vector7d& q_out, Vector7d& qd_out) const {
  if (n <= 0) return false;
  if (tick <= t0_tick || n == 1) {
    q_out = q[0];
    qd_out = qd[0];
    return n > 1 || tick <= t0_tick;
  }
  if (tick > endTick()) {
    q_out = q[n - 1];
    qd_out = qd[n - 1];
    return false;
  }
  const std::int64_t rel = tick - t0_tick;
  const int j = static_cast<int>(rel / dt_ticks);
  if (j >= n - 1) {
    q_out = q[n - 1];
    qd_out = qd[n - 1];
    return true;
  }
  const double h = dt_s * dt_ticks;
  const double s = static_cast<double>(rel - static_cast<std::int64_t>(j) * dt_ticks) / dt_ticks;
  const double s2 = s * s, s3 = s2 * s;
  q_out = (2 * s3 - 3 * s2 + 1) * q[j] + (s3 - 2 * s2 + s) * h * qd[j] + (-2 * s3 + 3 * s2) * q[j + 1] +
          (s3 - s2) * h * qd[j + 1];
  qd_out = (6 * s2 - 6 * s) / h * q[j] + (3 * s2 - 4 * s + 1) * qd[j] + (-6 * s2 + 6 * s) / h * q[j + 1] +
           (3 * s2 - 2 * s) * qd[j + 1];
  return true;
}

bool Segment::evaluate(std::int64_t tick, double dt_s, Vector7d& q_out, Vector7d& qd_out,
                       Vector7d& qdd_out) const {
  const bool inside = evaluate(tick, dt_s, q_out, qd_out);
  qdd_out.setZero();
  if (n <= 1 || tick < t0_tick || tick > endTick()) return inside;
  const std::int64_t rel = tick - t0_tick;
  int j = static_cast<int>(rel / dt_ticks);
  double s = static_cast<double>(rel - static_cast<std::int64_t>(j) * dt_ticks) / dt_ticks;
  if (j >= n - 1) {  // the last point: the end of the last piece
    j = n - 2;
    s = 1.0;
  }
  // The change of the points' velocities over the piece: robust where the shield moved a
  // point's position (its velocity then no longer matches the positions' differences, and
  // the Hermite second derivative would be large and meaningless).
  (void)s;
  const double h = dt_s * dt_ticks;
  qdd_out = (qd[j + 1] - qd[j]) / h;
  return inside;
}

bool segmentFromProto(const Command& c, Segment& seg, std::string& error) {
  if (c.n_points() < 1 || c.n_points() > static_cast<unsigned>(kMaxPoints)) {
    error = "n_points = " + std::to_string(c.n_points()) + ": expected 1..8";
    return false;
  }
  if (c.dt_ticks() < 1) {
    error = "dt_ticks = 0: expected >= 1";
    return false;
  }
  const int n = static_cast<int>(c.n_points());
  if (c.q_rad_size() != n * kDof || c.qd_radps_size() != n * kDof || c.tau_ff_nm_size() != kDof) {
    error = "sizes: expected " + std::to_string(n * kDof) + " q, " + std::to_string(n * kDof) +
            " qd and 7 tau_ff values, got " + std::to_string(c.q_rad_size()) + ", " +
            std::to_string(c.qd_radps_size()) + ", " + std::to_string(c.tau_ff_nm_size());
    return false;
  }
  seg.t0_tick = c.t0_tick();
  seg.dt_ticks = c.dt_ticks();
  seg.n = n;
  for (int j = 0; j < n; ++j) {
    readVec(c.q_rad(), j * kDof, seg.q[j]);
    readVec(c.qd_radps(), j * kDof, seg.qd[j]);
  }
  readVec(c.tau_ff_nm(), 0, seg.tau_ff);
  seg.torque_mode = c.control() == Command::CONTROL_TORQUE;
  return true;
}

void segmentToProto(const Segment& seg, Command& c) {
  c.set_t0_tick(seg.t0_tick);
  c.set_dt_ticks(seg.dt_ticks);
  c.set_n_points(static_cast<std::uint32_t>(seg.n));
  c.clear_q_rad();
  c.clear_qd_radps();
  c.clear_tau_ff_nm();
  for (int j = 0; j < seg.n; ++j) {
    addVec(c.mutable_q_rad(), seg.q[j]);
    addVec(c.mutable_qd_radps(), seg.qd[j]);
  }
  addVec(c.mutable_tau_ff_nm(), seg.tau_ff);
  c.set_control(seg.torque_mode ? Command::CONTROL_TORQUE : Command::CONTROL_TRACK);
}

SafetyShield::SafetyShield(JointLimits limits, ShieldConfig config)
    : limits_(std::move(limits)), config_(config) {}

double SafetyShield::lo(int i) const {
  return limits_.q_min_rad[i] + std::max(config_.margin_min_rad, limits_.qd_max_radps[i] * config_.dt_s);
}
double SafetyShield::hi(int i) const {
  return limits_.q_max_rad[i] - std::max(config_.margin_min_rad, limits_.qd_max_radps[i] * config_.dt_s);
}

bool SafetyShield::clampPosition(Vector7d& q, std::uint32_t& flags, std::string* reason) const {
  for (int i = 0; i < kDof; ++i) {
    const double tol = config_.clamp_tolerance_rad;
    if (q[i] < limits_.q_min_rad[i] - tol || q[i] > limits_.q_max_rad[i] + tol) {
      if (reason) {
        std::ostringstream os;
        os << "joint " << i + 1 << " q_des = " << q[i] << " rad beyond its limits ["
           << limits_.q_min_rad[i] << ", " << limits_.q_max_rad[i] << "] by more than "
           << tol << " rad";
        *reason = os.str();
      }
      return false;
    }
    if (q[i] < lo(i) || q[i] > hi(i)) {
      q[i] = std::clamp(q[i], lo(i), hi(i));
      flags |= CLAMP_POSITION;
    }
  }
  return true;
}

bool SafetyShield::clampState(Vector7d& q, Vector7d& qd, std::uint32_t& flags,
                              std::string* reason) const {
  const Vector7d before = q;
  if (!clampPosition(q, flags, reason)) return false;
  for (int i = 0; i < kDof; ++i) {
    if (q[i] != before[i]) qd[i] = 0.0;  // held at the edge: not moving
  }
  return true;
}

Vector7d SafetyShield::intoWindow(const Vector7d& q) const {
  Vector7d out = q;
  for (int i = 0; i < kDof; ++i) out[i] = std::clamp(q[i], lo(i), hi(i));
  return out;
}

bool SafetyShield::brakeBeforeEdges(const Vector7d& q_prev, Vector7d& q, Vector7d& qd,
                                    Vector7d& qdd, std::uint32_t& flags) const {
  bool acted = false;
  for (int i = 0; i < kDof; ++i) {
    const double a = limits_.qdd_max_radps2[i];
    if (!std::isfinite(a)) continue;  // no acceleration bound: the plain window only
    const double up = std::sqrt(2 * a * std::max(0.0, hi(i) - q_prev[i]));
    const double down = std::sqrt(2 * a * std::max(0.0, q_prev[i] - lo(i)));
    const double q_up = std::min(hi(i), q_prev[i] + up * config_.dt_s);
    const double q_down = std::max(lo(i), q_prev[i] - down * config_.dt_s);
    if (q[i] > q_up && q[i] > q_prev[i]) {
      q[i] = q_up;
      qd[i] = std::min(qd[i], up);
      qdd[i] = std::min(qdd[i], 0.0);
      acted = true;
    } else if (q[i] < q_down && q[i] < q_prev[i]) {
      q[i] = q_down;
      qd[i] = std::max(qd[i], -down);
      qdd[i] = std::max(qdd[i], 0.0);
      acted = true;
    }
  }
  for (int i = 0; i < kDof; ++i) {
    // The velocity handed to the servo obeys the same envelope at the new position.
    const double a = limits_.qdd_max_radps2[i];
    if (!std::isfinite(a)) continue;
    const double up = std::sqrt(2 * a * std::max(0.0, hi(i) - q[i]));
    const double down = std::sqrt(2 * a * std::max(0.0, q[i] - lo(i)));
    if (qd[i] > up || qd[i] < -down) {
      qd[i] = std::clamp(qd[i], -down, up);
      qdd[i] = 0.0;
      acted = true;
    }
  }
  if (acted) flags |= CLAMP_POSITION;
  return acted;
}

bool SafetyShield::stepOk(const Vector7d& prev, const Vector7d& next, std::int64_t ticks,
                          std::string* reason) const {
  const double n = static_cast<double>(std::max<std::int64_t>(ticks, 1));
  for (int i = 0; i < kDof; ++i) {
    const double bound = limits_.qd_max_radps[i] * config_.dt_s * n;
    if (!(std::abs(next[i] - prev[i]) <= bound)) {
      if (reason) {
        std::ostringstream os;
        os << "joint " << i + 1 << " desired step " << std::abs(next[i] - prev[i])
           << " rad over " << ticks << " ticks exceeds qd_max*dt*ticks = " << bound;
        *reason = os.str();
      }
      return false;
    }
  }
  return true;
}

ShieldResult SafetyShield::checkSegment(Segment& seg) const {
  ShieldResult r;
  bool finite = seg.tau_ff.allFinite();
  for (int j = 0; j < seg.n; ++j) finite = finite && seg.q[j].allFinite() && seg.qd[j].allFinite();
  if (!finite) {
    r.ok = false;
    r.nonfinite = true;
    r.reason = "non-finite value in the command";
    return r;
  }
  if (!seg.torque_mode) {
    for (int j = 0; j < seg.n; ++j) {
      if (!clampState(seg.q[j], seg.qd[j], r.clamp_flags, &r.reason)) {
        r.ok = false;
        r.reason = "point " + std::to_string(j) + ": " + r.reason;
        return r;
      }
      for (int i = 0; i < kDof; ++i) {
        if (!(std::abs(seg.qd[j][i]) <= limits_.qd_max_radps[i])) {
          std::ostringstream os;
          os << "point " << j << ": joint " << i + 1 << " |qd| = " << std::abs(seg.qd[j][i])
             << " rad/s above " << limits_.qd_max_radps[i];
          r.ok = false;
          r.reason = os.str();
          return r;
        }
      }
    }
  }
  for (int i = 0; i < kDof; ++i) {
    const double t = limits_.tau_max_nm[i];
    if (std::abs(seg.tau_ff[i]) > t) {
      seg.tau_ff[i] = std::clamp(seg.tau_ff[i], -t, t);
      r.clamp_flags |= CLAMP_TORQUE;
    }
  }
  return r;
}

}  // namespace ttsim::hwb
