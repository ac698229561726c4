#include "plugins/kinematics/wam_kinematics_proto.h"

namespace ttsim::kinematics {

WamKinematicParams kinematicParamsFromProto(const proto::ArmParams& p) {
  if (p.joint_size() != kDof || !p.has_racket()) {
    throw std::invalid_argument("kinematicParamsFromProto: expected 7 joints and a racket, got " +
                                std::to_string(p.joint_size()) + " joints");
  }
  WamKinematicParams k;
  for (int i = 0; i < kDof; ++i) {
    const auto& j = p.joint(i);
    k.dh[i] = DhLink{j.dh_a_m(), j.dh_alpha_rad(), j.dh_d_m(), j.dh_theta_offset_rad()};
    k.q_min_rad[i] = j.q_min_rad();
    k.q_max_rad[i] = j.q_max_rad();
  }
  // X_W0 = [R_base, 0] · Tz(base_to_shoulder_m).
  const Eigen::Quaterniond q_base(p.base_qw(), p.base_qx(), p.base_qy(), p.base_qz());
  k.X_W0 = Eigen::Isometry3d::Identity();
  k.X_W0.linear() = q_base.toRotationMatrix();
  k.X_W0.translation() = k.X_W0.linear() * Eigen::Vector3d(0.0, 0.0, p.base_to_shoulder_m());
  const auto& c = p.racket().center_in_flange_m();
  const auto& n = p.racket().normal_in_flange();
  k.p_7R_m = Eigen::Vector3d(c.x(), c.y(), c.z());
  k.n_7R = Eigen::Vector3d(n.x(), n.y(), n.z());
  return k;
}

}  // namespace ttsim::kinematics
