#include "models/arm/controller.h"

#include "models/arm/arm_params.h"
#include "models/arm/wam_plant.h"

namespace ttsim::arm {

ComputedTorqueController::ComputedTorqueController(const proto::ArmParams& p, FeedForwardAt ff)
    : ff_(ff) {
  for (int i = 0; i < kDof; ++i) {
    kp_[i] = p.joint(i).kp_nm_per_rad();
    kd_[i] = p.joint(i).kd_nms_per_rad();
    torque_max_[i] = p.joint(i).torque_max_nm();
  }
}

bool ComputedTorqueController::saturate(Vector7d& tau) const {
  const Vector7d clipped = tau.cwiseMax(-torque_max_).cwiseMin(torque_max_);
  const bool any = (clipped.array() != tau.array()).any();
  tau = clipped;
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
  return feedback(tau_ff, q, qd, q_d, qd_d, tau);
}

}  // namespace ttsim::arm
