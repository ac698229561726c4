// The WAM's joint controller at 500 Hz: computed torque (inverse-dynamics feed-forward plus
// PD), per-joint torque saturation. The torque it returns is held for one control period
// (zero-order hold) by the plant.
//
//   τ = ID(q, q̇, q̈_d) [+ τ_friction] + Kp (q_d − q) + Kd (q̇_d − q̇),  τ_i ← clamp(τ_i, ±τmax_i)
//   [with the cable transmission: τ ← J2MPᵀ clamp(J2MT τ, ±τmax_m), per motor (transmission.h)]
//
// The inverse dynamics is evaluated at the measured state (q, q̇) by default — textbook
// computed torque, and the cheapest: it shares the plant's realization with its next step —
// or at the desired state (q_d, q̇_d), as SL's feed-forward controllers do. The PD gains
// are libbarrett's (wam7w.conf). The model is the WamPlant passed in: the true plant, or a
// plant built from other parameters to study mismatch (then use kDesiredState, which does
// not read that model's integrated state).
#pragma once

#include <optional>

#include "arm.pb.h"
#include "models/arm/arm_interface.h"
#include "models/arm/transmission.h"

namespace ttsim::arm {

class WamPlant;

/// Where the feed-forward inverse dynamics is evaluated.
enum class FeedForwardAt : std::uint8_t {
  kMeasuredState = 0,  ///< ID(q, q̇, q̈_d) on the model's integrated state (must be (q, q̇))
  kDesiredState = 1,   ///< ID(q_d, q̇_d, q̈_d) on a scratch state
};

class ComputedTorqueController {
 public:
  /// Gains and torque limits from validated parameters.
  /// With `friction_smoothing_radps` > 0 the feed-forward also cancels the parameters' joint
  /// friction, b q̇ + c tanh(q̇ / ε), at the feed-forward's velocity (WamPlant's law).
  /// With `cable_transmission` the torque is also saturated on the motor side (the pucks'
  /// per-motor limits through J2MT, which couples the differential joints' limits).
  explicit ComputedTorqueController(const proto::ArmParams& params,
                                    FeedForwardAt feed_forward = FeedForwardAt::kMeasuredState,
                                    double friction_smoothing_radps = 0.0,
                                    bool cable_transmission = false);
  FeedForwardAt feedForwardAt() const { return ff_; }

  /// The saturated torque for one tick into `torque_Nm`; returns true if any joint was
  /// clipped. `model` provides the inverse dynamics; with kMeasuredState its integrated
  /// state must be (q, qd).
  bool compute(const WamPlant& model, const Vector7d& q, const Vector7d& qd, const Vector7d& q_d,
               const Vector7d& qd_d, const Vector7d& qdd_d, Vector7d& torque_Nm) const;

  /// The feedback and saturation part alone (pure Eigen, allocation-free):
  /// τ = τ_ff + Kp (q_d − q) + Kd (q̇_d − q̇), clipped. Returns true if clipped.
  bool feedback(const Vector7d& torque_ff, const Vector7d& q, const Vector7d& qd,
                const Vector7d& q_d, const Vector7d& qd_d, Vector7d& torque_Nm) const;

  /// Clip each |τ_i| to τmax_i, then (with the cable transmission) each motor's torque to its
  /// limit; returns true if anything was clipped.
  bool saturate(Vector7d& torque_Nm) const;
  /// The transmission, if the option is on.
  const CableTransmission* transmission() const { return transmission_ ? &*transmission_ : nullptr; }

  const Vector7d& kp() const { return kp_; }
  const Vector7d& kd() const { return kd_; }
  const Vector7d& torqueMax_Nm() const { return torque_max_; }

 private:
  Vector7d kp_, kd_, torque_max_;
  FeedForwardAt ff_;
  Vector7d fric_b_, fric_c_;
  double fric_eps_;
  std::optional<CableTransmission> transmission_;
};

}  // namespace ttsim::arm
