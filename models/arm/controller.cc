#include "models/arm/controller.h"

#include <cmath>
#include <stdexcept>

#include "models/arm/arm_params.h"
#include "models/arm/wam_plant.h"

namespace ttsim::arm {

ComputedTorqueController::ComputedTorqueController(const proto::ArmParams& p, FeedForwardAt ff,
                                                   double eps, bool cable_transmission)
    : ff_(ff), fric_eps_(eps) {
  if (cable_transmission) transmission_.emplace(p);
  if (!(eps >= 0.0)) {
    throw std::invalid_argument("ComputedTorqueController: friction_smoothing_radps must be >= 0");
  }
  for (int i = 0; i < kDof; ++i) {
    fric_b_[i] = eps > 0.0 ? p.joint(i).viscous_friction_nms_per_rad() : 0.0;
    fric_c_[i] = eps > 0.0 ? p.joint(i).coulomb_friction_nm() : 0.0;
    kp_[i] = p.joint(i).kp_nm_per_rad();
    kd_[i] = p.joint(i).kd_nms_per_rad();
    torque_max_[i] = p.joint(i).torque_max_nm();
  }
}

bool ComputedTorqueController::saturate(Vector7d& tau) const {
  const Vector7d clipped = tau.cwiseMax(-torque_max_).cwiseMin(torque_max_);
  bool any = (clipped.array() != tau.array()).any();
  tau = clipped;
  if (transmission_ && transmission_->saturate(tau)) any = true;
  return any;
}

bool ComputedTorqueController::feedback(const Vector7d& tau_ff, const Vector7d& q,
                                        const Vector7d& qd, const Vector7d& q_d,
                                        const Vector7d& qd_d, Vector7d& tau) const {
  tau = tau_ff + kp_.cwiseProduct(q_d - q) + kd_.cwiseProduct(qd_d - qd);
  return saturate(tau);
}

bool ComputedTorqueController::compute(const WamPlant& model, const Vector7d& q,
                                       const Vector7d& qd, const Vector7d& q_d,
                                       const Vector7d& qd_d, const Vector7d& qdd_d,
                                       Vector7d& tau) const {
  Vector7d tau_ff;
  if (ff_ == FeedForwardAt::kMeasuredState) {
    model.inverseDynamicsAtState(qdd_d, tau_ff);
  } else {
    model.inverseDynamics(q_d, qd_d, qdd_d, tau_ff);
  }
  if (fric_eps_ > 0.0) {
    const Vector7d& v = ff_ == FeedForwardAt::kMeasuredState ? qd : qd_d;
    for (int i = 0; i < kDof; ++i) tau_ff[i] += fric_b_[i] * v[i] + fric_c_[i] * std::tanh(v[i] / fric_eps_);
  }
  return feedback(tau_ff, q, qd, q_d, qd_d, tau);
}

}  // namespace ttsim::arm
