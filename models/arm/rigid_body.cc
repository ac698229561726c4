#include "models/arm/rigid_body.h"

#include <cmath>

namespace ttsim::arm {
namespace {

Eigen::Matrix3d rotX(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d rotZ(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}
Eigen::Vector3d vec3(const proto::Vec3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

// I + m (|p|² E − p pᵀ): the inertia about a point displaced by −p from the COM (parallel axes).
Eigen::Matrix3d shifted(const Eigen::Matrix3d& I, const Eigen::Vector3d& p, double m) {
  return I + m * (p.squaredNorm() * Eigen::Matrix3d::Identity() - p * p.transpose());
}

}  // namespace

RigidBodyChain::RigidBodyChain(const proto::ArmParams& p) {
  Eigen::Quaterniond q_W0(p.base_qw(), p.base_qx(), p.base_qy(), p.base_qz());
  q_W0.normalize();
  const Eigen::Matrix3d R_W0 = q_W0.toRotationMatrix();
  X_W0_.setIdentity();
  X_W0_.linear() = R_W0;
  X_W0_.translation() = R_W0 * Eigen::Vector3d(0.0, 0.0, p.base_to_shoulder_m());
  gravity_W_ = Eigen::Vector3d(0.0, 0.0, -p.gravity_mps2());

  // Racket frame in the flange frame (as WamPlant's Simbody model and plugins/kinematics).
  const Eigen::Vector3d n = vec3(p.racket().normal_in_flange());
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ() - n.dot(Eigen::Vector3d::UnitZ()) * n;
  x /= x.norm();
  const Eigen::Vector3d y = n.cross(x);
  Eigen::Matrix3d R_7R;
  R_7R.col(0) = x;
  R_7R.col(1) = y;
  R_7R.col(2) = n;
  const Eigen::Vector3d p_7R = vec3(p.racket().center_in_flange_m());
  X_7R_.setIdentity();
  X_7R_.linear() = R_7R;
  X_7R_.translation() = p_7R;

  total_mass_ = 0.0;
  for (int i = 0; i < kLinks; ++i) {
    const auto& j = p.joint(i);
    R_off_[i] = rotZ(j.dh_theta_offset_rad());
    R_alpha_[i] = rotX(j.dh_alpha_rad());
    p_dh_[i] = Eigen::Vector3d(j.dh_a_m(), 0.0, j.dh_d_m());
    const auto& c = j.inertia_kgm2();
    Eigen::Matrix3d I;
    I << c.ixx(), c.ixy(), c.ixz(), c.ixy(), c.iyy(), c.iyz(), c.ixz(), c.iyz(), c.izz();
    double m = j.mass_kg();
    Eigen::Vector3d com = vec3(j.com_m());
    if (i == kLinks - 1) {
      // The racket: a uniform disc (axis = normal) merged into link 7, about the common COM.
      const auto& rk = p.racket();
      const double mr = rk.mass_kg(), r = rk.radius_m(), h = rk.thickness_m();
      const double Ia = 0.5 * mr * r * r, Id = 0.25 * mr * r * r + mr * h * h / 12.0;
      const Eigen::Matrix3d I_R = R_7R * Eigen::Vector3d(Id, Id, Ia).asDiagonal() * R_7R.transpose();
      const double mt = m + mr;
      const Eigen::Vector3d ct = (m * com + mr * p_7R) / mt;
      I = shifted(I, com - ct, m) + shifted(I_R, p_7R - ct, mr);
      m = mt;
      com = ct;
    }
    m_[i] = m;
    com_[i] = com;
    Ic_[i] = I;
    total_mass_ += m;
  }
}

void RigidBodyChain::kinematics(const Vector7d& q, Kinematics& k) const {
  Eigen::Matrix3d R_parent = X_W0_.linear();
  Eigen::Vector3d p_parent = X_W0_.translation();
  for (int i = 0; i < kLinks; ++i) {
    // Frame F: the parent frame turned by the offset; the joint turns about its z.
    const Eigen::Matrix3d R_F = R_parent * R_off_[i];
    const Eigen::Matrix3d R_Fq = R_F * rotZ(q[i]);
    k.z[i] = R_F.col(2);
    k.o[i] = p_parent;
    k.R[i] = R_Fq * R_alpha_[i];
    k.p[i] = p_parent + R_Fq * p_dh_[i];
    k.c[i] = k.p[i] + k.R[i] * com_[i];
    k.I[i] = k.R[i] * Ic_[i] * k.R[i].transpose();
    R_parent = k.R[i];
    p_parent = k.p[i];
  }
}

void RigidBodyChain::inverseDynamics(const Kinematics& k, const Vector7d& qd, const Vector7d& qdd,
                                     bool gravity, Vector7d& tau) const {
  // Forward: angular velocity and acceleration of each link, linear acceleration of its axis
  // point o_i and of its COM. The base's acceleration −g stands for gravity.
  std::array<Eigen::Vector3d, kLinks> F, N;
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), dw = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_o = gravity ? Eigen::Vector3d(-gravity_W_) : Eigen::Vector3d::Zero();
  for (int i = 0; i < kLinks; ++i) {
    if (i > 0) {
      const Eigen::Vector3d r = k.o[i] - k.o[i - 1];
      a_o += dw.cross(r) + w.cross(w.cross(r));  // o_i as a point of link i−1
    }
    const Eigen::Vector3d wz = k.z[i] * qd[i];
    dw += k.z[i] * qdd[i] + w.cross(wz);
    w += wz;
    const Eigen::Vector3d rc = k.c[i] - k.o[i];
    F[i] = m_[i] * (a_o + dw.cross(rc) + w.cross(w.cross(rc)));
    N[i] = k.I[i] * dw + w.cross(k.I[i] * w);
  }
  // Backward: force and moment (about o_i) that link i−1 exerts on the subtree i..7.
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
  for (int i = kLinks - 1; i >= 0; --i) {
    if (i < kLinks - 1) n += (k.o[i + 1] - k.o[i]).cross(f);  // the child's moment, moved to o_i
    n += N[i] + (k.c[i] - k.o[i]).cross(F[i]);
    f += F[i];
    tau[i] = k.z[i].dot(n);
  }
}

void RigidBodyChain::massMatrix(const Kinematics& k, Matrix7d& M) const {
  // Composite bodies j..7: mass, first moment Σ m c and inertia about the W origin.
  double mc = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  for (int j = kLinks - 1; j >= 0; --j) {
    mc += m_[j];
    h += m_[j] * k.c[j];
    J += shifted(k.I[j], k.c[j], m_[j]);
    // Unit rate about joint j's axis: v(x) = z × (x − o). Linear momentum L and angular
    // momentum about the W origin H of the composite.
    const Eigen::Vector3d& z = k.z[j];
    const Eigen::Vector3d L = z.cross(h - mc * k.o[j]);
    const Eigen::Vector3d H = J * z - h.cross(z.cross(k.o[j]));
    for (int i = 0; i <= j; ++i) {
      M(i, j) = k.z[i].dot(H - k.o[i].cross(L));
      M(j, i) = M(i, j);
    }
  }
}

void RigidBodyChain::forwardDynamics(const Kinematics& k, const Vector7d& qd,
                                     const Vector7d& tau, Vector7d& qdd) const {
  Vector7d bias;
  inverseDynamics(k, qd, Vector7d::Zero(), true, bias);
  Matrix7d M;
  massMatrix(k, M);
  const Eigen::LLT<Matrix7d> llt(M);
  qdd = llt.solve(tau - bias);
}

void RigidBodyChain::linkFrames(const Kinematics& k, std::array<Eigen::Isometry3d, 8>& X_W) const {
  X_W[0] = X_W0_;
  for (int i = 0; i < kLinks; ++i) {
    X_W[i + 1].setIdentity();
    X_W[i + 1].linear() = k.R[i];
    X_W[i + 1].translation() = k.p[i];
  }
}

Eigen::Isometry3d RigidBodyChain::racketPose(const Kinematics& k) const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = k.R[kLinks - 1] * X_7R_.linear();
  X.translation() = k.p[kLinks - 1] + k.R[kLinks - 1] * X_7R_.translation();
  return X;
}

RacketState RigidBodyChain::racketState(const Kinematics& k, const Vector7d& qd) const {
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), v_o = Eigen::Vector3d::Zero();
  for (int i = 0; i < kLinks; ++i) {
    if (i > 0) v_o += w.cross(k.o[i] - k.o[i - 1]);
    w += k.z[i] * qd[i];
  }
  const Eigen::Isometry3d X = racketPose(k);
  RacketState r;
  r.p_W_m = X.translation();
  r.n_W = X.linear().col(2);
  r.v_W_mps = v_o + w.cross(r.p_W_m - k.o[kLinks - 1]);
  r.w_W_radps = w;
  return r;
}

double RigidBodyChain::kineticEnergy(const Kinematics& k, const Vector7d& qd) const {
  Matrix7d M;
  massMatrix(k, M);
  return 0.5 * qd.dot(M * qd);
}

double RigidBodyChain::potentialEnergy(const Kinematics& k) const {
  double e = 0.0;
  for (int i = 0; i < kLinks; ++i) e -= m_[i] * gravity_W_.dot(k.c[i]);
  return e;
}

}  // namespace ttsim::arm
