// The safety shield both sides run (hil_style.md A.10 "Safety clamps"): the host checks a
// command before it is sent (so it can log the context), the robot side checks it again and
// trusts nothing. Eigen only; nothing here allocates.
//
// Checks, in order:
//   1. every number finite (a NaN/Inf rejects the whole command);
//   2. sizes and mode consistent;
//   3. position window with a stopping margin: q_min + m ≤ q ≤ q_max − m with
//      m_i = max(1°, qd_max_i · dt). A point at most clamp_tolerance past the joint limit is
//      clamped into the window and flagged; anything further is rejected (→ HOLD);
//   4. |qd| ≤ qd_max, and the desired step between ticks ≤ qd_max·dt·(1 + lost ticks);
//   5. feed-forward torque saturated at tau_max.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>

#include "arm.pb.h"
#include "hw_bridge.pb.h"
#include "models/arm/arm_interface.h"

namespace ttsim::hwb {

using arm::Vector7d;
inline constexpr int kDof = 7;
inline constexpr int kMaxPoints = 8;
inline constexpr double kDegree = 0.017453292519943295;

struct JointLimits {
  Vector7d q_min_rad, q_max_rad, qd_max_radps, tau_max_nm;
  /// Bound on the acceleration feed-forward the agent hands its plant (not on the wire).
  Vector7d qdd_max_radps2 = Vector7d::Constant(std::numeric_limits<double>::infinity());
  /// The joint limits of validated arm parameters.
  static JointLimits fromParams(const proto::ArmParams& params);
  Limits toProto() const;
  /// `requested` applied over these limits if it only tightens them (every given vector has
  /// 7 finite entries, q_min not lower, q_max not higher, rates not higher, q_min < q_max).
  /// Empty vectors keep the current values.
  /// @returns false with `error` naming the joint, the value and the current limit.
  bool tighten(const Limits& requested, std::string& error);
};

/// A short trajectory segment: n points `dt_ticks` apart from robot tick `t0_tick`, cubic
/// Hermite in between (a one-point segment is a plain setpoint).
struct Segment {
  std::int64_t t0_tick = 0;
  std::uint32_t dt_ticks = 1;
  int n = 0;
  std::array<Vector7d, kMaxPoints> q{}, qd{};
  Vector7d tau_ff = Vector7d::Zero();
  bool torque_mode = false;

  std::int64_t endTick() const { return t0_tick + static_cast<std::int64_t>(dt_ticks) * (n - 1); }
  /// Desired state at `tick` (clamped to the first point before t0); false past the end
  /// (then q, qd are the last point's).
  bool evaluate(std::int64_t tick, double dt_s, Vector7d& q_out, Vector7d& qd_out) const;
  /// As above, with an acceleration: the change of the point velocities over the piece
  /// (zero for a setpoint, before t0 and past the end).
  bool evaluate(std::int64_t tick, double dt_s, Vector7d& q_out, Vector7d& qd_out,
                Vector7d& qdd_out) const;
};

/// Decode a CMD body into a segment. false with `error` if sizes or counts are wrong.
bool segmentFromProto(const Command& c, Segment& seg, std::string& error);
void segmentToProto(const Segment& seg, Command& c);

struct ShieldConfig {
  double dt_s = 0.002;
  double margin_min_rad = kDegree;        ///< the stopping margin's floor
  double clamp_tolerance_rad = 2 * kDegree;  ///< clamp up to this far past a limit
};

struct ShieldResult {
  bool ok = true;
  std::uint32_t clamp_flags = 0;   ///< ClampFlag bits
  bool nonfinite = false;
  std::string reason;              ///< why it was rejected (empty if ok)
};

class SafetyShield {
 public:
  SafetyShield(JointLimits limits, ShieldConfig config);
  const JointLimits& limits() const { return limits_; }
  JointLimits& mutableLimits() { return limits_; }
  const ShieldConfig& config() const { return config_; }
  /// The margined window's bounds.
  double lo(int i) const;
  double hi(int i) const;

  /// Checks 1, 3, 4 (velocity) and 5 on a segment, clamping in place.
  ShieldResult checkSegment(Segment& seg) const;
  /// Clamp one desired position into the window (check 3); false if too far out.
  bool clampPosition(Vector7d& q, std::uint32_t& flags, std::string* reason) const;
  /// As above for a desired state: a joint clamped to the window's edge keeps no velocity
  /// (a setpoint on the edge moving outward would carry the arm across).
  bool clampState(Vector7d& q, Vector7d& qd, std::uint32_t& flags, std::string* reason) const;
  /// `q` moved into the window (a posture to hold: the measured one may be past it).
  Vector7d intoWindow(const Vector7d& q) const;
  /// The braking envelope: the next desired state, reached from the previous one (q_prev),
  /// moves toward a window edge no faster than the arm can still stop before it at
  /// qdd_max: per tick at most sqrt(2·qdd_max·d)·dt, d the distance from q_prev to the edge.
  /// A joint held back keeps that velocity and no acceleration outward. Clamping a moving
  /// reference to the edge instead would ask the servo for an instant stop, which it
  /// overshoots. True (and CLAMP_POSITION in `flags`) if any joint was held back.
  bool brakeBeforeEdges(const Vector7d& q_prev, Vector7d& q, Vector7d& qd, Vector7d& qdd,
                        std::uint32_t& flags) const;
  /// Check 4: the step from `prev` to `next` over `ticks` ticks.
  bool stepOk(const Vector7d& prev, const Vector7d& next, std::int64_t ticks,
              std::string* reason) const;

 private:
  JointLimits limits_;
  ShieldConfig config_;
};

}  // namespace ttsim::hwb
