#include "plugins/primitives/quintic.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ttsim::primitives {

void QuinticTarget::plan(double t0_s, double duration_s, const TargetState& from,
                         const TargetState& to) {
  if (!(duration_s > 0.0) || !std::isfinite(duration_s)) {
    throw std::invalid_argument("quintic duration_s: expected > 0, got " +
                                std::to_string(duration_s));
  }
  const double h = duration_s;
  const double h2 = h * h;
  const double h3 = h2 * h;
  const double dp = to.position - from.position;
  const double v0 = from.velocity, v1 = to.velocity;
  const double a0 = from.acceleration, a1 = to.acceleration;
  // Closed-form solution of the six boundary conditions (Eq. 8, "bounding conditions").
  b_[0] = from.position;
  b_[1] = v0;
  b_[2] = 0.5 * a0;
  b_[3] = (20.0 * dp - (8.0 * v1 + 12.0 * v0) * h - (3.0 * a0 - a1) * h2) / (2.0 * h3);
  b_[4] = (-30.0 * dp + (14.0 * v1 + 16.0 * v0) * h + (3.0 * a0 - 2.0 * a1) * h2) / (2.0 * h3 * h);
  b_[5] = (12.0 * dp - 6.0 * (v1 + v0) * h - (a0 - a1) * h2) / (2.0 * h3 * h2);
  t0_ = t0_s;
  h_ = h;
}

TargetState QuinticTarget::evaluateLocal(double s) const {
  TargetState out;
  out.position = b_[0] + s * (b_[1] + s * (b_[2] + s * (b_[3] + s * (b_[4] + s * b_[5]))));
  out.velocity = b_[1] + s * (2.0 * b_[2] + s * (3.0 * b_[3] + s * (4.0 * b_[4] + s * 5.0 * b_[5])));
  out.acceleration = 2.0 * b_[2] + s * (6.0 * b_[3] + s * (12.0 * b_[4] + s * 20.0 * b_[5]));
  return out;
}

TargetState QuinticTarget::evaluate(double t_s) const {
  const double s = t_s - t0_;
  if (s >= 0.0 && s <= h_) return evaluateLocal(s);
  // Outside [0, h]: constant acceleration from the nearest boundary.
  const double edge = s < 0.0 ? 0.0 : h_;
  const TargetState b = evaluateLocal(edge);
  const double d = s - edge;
  TargetState out;
  out.acceleration = b.acceleration;
  out.velocity = b.velocity + b.acceleration * d;
  out.position = b.position + b.velocity * d + 0.5 * b.acceleration * d * d;
  return out;
}

}  // namespace ttsim::primitives
