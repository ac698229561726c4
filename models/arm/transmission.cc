#include "models/arm/transmission.h"

#include <Eigen/LU>

#include "models/arm/arm_params.h"

namespace ttsim::arm {

CableTransmission::CableTransmission(const proto::ArmParams& p) {
  if (p.j2mp_size() != kDof * kDof || p.motor_torque_max_nm_size() != kDof ||
      p.motor_rotor_inertia_kgm2_size() != kDof) {
    throw ArmParamsError("CableTransmission: parameters not validated (j2mp needs 49 entries, "
                         "motor_torque_max_nm and motor_rotor_inertia_kgm2 7 each)");
  }
  for (int r = 0; r < kDof; ++r) {
    for (int c = 0; c < kDof; ++c) j2mp_(r, c) = p.j2mp(r * kDof + c);
    motor_max_[r] = p.motor_torque_max_nm(r);
    rotor_[r] = p.motor_rotor_inertia_kgm2(r);
  }
  m2jp_ = j2mp_.fullPivLu().inverse();
  j2mt_ = m2jp_.transpose();
  reflected_ = j2mp_.transpose() * rotor_.asDiagonal() * j2mp_;
  // Exactly symmetric (the product is symmetric up to roundoff).
  reflected_ = (0.5 * (reflected_ + reflected_.transpose())).eval();
}

bool CableTransmission::saturate(Vector7& tau) const {
  const Vector7 tau_m = j2mt_ * tau;
  if (((tau_m.array().abs()) <= motor_max_.array()).all()) return false;
  const Vector7 clipped = tau_m.cwiseMax(-motor_max_).cwiseMin(motor_max_);
  tau.noalias() = j2mp_.transpose() * clipped;
  return true;
}

}  // namespace ttsim::arm
