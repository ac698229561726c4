// Fifth-order polynomial moving target of the modified hitting primitive (Eq. 8).
//
//   g(s) = Σ_{i=0..5} b_i s^i,  s = t − t0 ∈ [0, h]   (local time: learning.md §4.2 — solving in
//   absolute time with t0 ~ 10³ s makes the 6×6 system ill-conditioned)
// Boundary conditions: g, ġ, g̈ at s = 0 (the *actual* state the target starts from) and at s = h
// (g_f, ġ_f, g̈_f). Closed-form coefficients, no linear solve.
// Outside [0, h] the target continues with constant acceleration (its boundary value): with
// g̈_f = 0 (the paper's choice) velocity and acceleration are then both constant after T_f, as
// §2.3.2 prescribes ("the velocity and acceleration is set constant outside the interval").
#pragma once

#include <array>

namespace ttsim::primitives {

// Position [rad], velocity [rad/s], acceleration [rad/s²] of a target at one instant.
struct TargetState {
  double position = 0.0;
  double velocity = 0.0;
  double acceleration = 0.0;
};

class QuinticTarget {
 public:
  QuinticTarget() = default;

  // Plans from `from` at absolute time t0_s to `to` at t0_s + duration_s.
  // \throws std::invalid_argument unless duration_s > 0 and finite.
  void plan(double t0_s, double duration_s, const TargetState& from, const TargetState& to);

  // g, ġ, g̈ at absolute time t_s (extrapolated with constant acceleration outside the interval).
  TargetState evaluate(double t_s) const;

  // b_0 … b_5 in local time s = t − t0.
  const std::array<double, 6>& coefficients() const { return b_; }
  double startTimeS() const { return t0_; }
  double durationS() const { return h_; }

 private:
  TargetState evaluateLocal(double s) const;

  std::array<double, 6> b_{};
  double t0_ = 0.0;
  double h_ = 1.0;
};

}  // namespace ttsim::primitives
