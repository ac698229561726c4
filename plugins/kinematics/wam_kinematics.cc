#include "plugins/kinematics/wam_kinematics.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace ttsim::kinematics {
namespace {

void requireFinite(double v, const char* what) {
  if (!std::isfinite(v)) {
    throw std::invalid_argument(std::string("WamKinematics: ") + what + " is not finite");
  }
}

// Bitwise equality (−0 and +0, or two NaNs, are told apart as the arithmetic might).
bool sameBits(const double* a, const double* b, int n) {
  return std::memcmp(a, b, sizeof(double) * static_cast<std::size_t>(n)) == 0;
}
bool sameBits(double a, double b) { return sameBits(&a, &b, 1); }

// Everything a single DLS run depends on besides its start, target and posture.
bool sameRunOptions(const IkOptions& a, const IkOptions& b) {
  return a.max_iterations == b.max_iterations && sameBits(a.damping, b.damping) &&
         sameBits(a.position_tolerance_m, b.position_tolerance_m) &&
         sameBits(a.angle_tolerance_rad, b.angle_tolerance_rad) &&
         sameBits(a.max_step_rad, b.max_step_rad) && sameBits(a.posture_gain, b.posture_gain) &&
         sameBits(a.posture_fade_error, b.posture_fade_error) &&
         sameBits(a.limit_margin_rad, b.limit_margin_rad);
}

}  // namespace

WamKinematics::WamKinematics(const WamKinematicParams& params) : params_(params) {
  for (int i = 0; i < kDof; ++i) {
    requireFinite(params.dh[i].a_m, "dh.a_m");
    requireFinite(params.dh[i].alpha_rad, "dh.alpha_rad");
    requireFinite(params.dh[i].d_m, "dh.d_m");
    requireFinite(params.dh[i].theta_offset_rad, "dh.theta_offset_rad");
    requireFinite(params.q_min_rad[i], "q_min_rad");
    requireFinite(params.q_max_rad[i], "q_max_rad");
    if (!(params.q_min_rad[i] < params.q_max_rad[i])) {
      throw std::invalid_argument("WamKinematics: joint " + std::to_string(i + 1) +
                                  ": expected q_min_rad < q_max_rad, got " +
                                  std::to_string(params.q_min_rad[i]) + " >= " +
                                  std::to_string(params.q_max_rad[i]));
    }
  }
  if (!params.X_W0.matrix().allFinite() || !params.p_7R_m.allFinite() ||
      !params.n_7R.allFinite()) {
    throw std::invalid_argument("WamKinematics: base pose or racket offset is not finite");
  }
  const double nn = params.n_7R.norm();
  if (std::abs(nn - 1.0) > 1e-12) {
    throw std::invalid_argument("WamKinematics: n_7R must be a unit vector, got norm " +
                                std::to_string(nn));
  }
  // x_R: the flange z axis made orthogonal to the normal (the handle direction).
  const Eigen::Vector3d z7 = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d x = z7 - params.n_7R.dot(z7) * params.n_7R;
  if (x.norm() < 1e-9) {
    throw std::invalid_argument("WamKinematics: n_7R must not be parallel to the flange z axis");
  }
  x.normalize();
  R_7R_.col(0) = x;
  R_7R_.col(2) = params.n_7R;
  R_7R_.col(1) = params.n_7R.cross(x);
  for (int i = 0; i < kDof; ++i) {
    cos_alpha_[i] = std::cos(params.dh[i].alpha_rad);
    sin_alpha_[i] = std::sin(params.dh[i].alpha_rad);
  }
}

// The chain frames 0..7 as rotations and origins. Column form of R_i = R_{i-1} Rz(θ) Rx(α):
// with c0, c1, c2 the columns of R_{i-1} and w = −sθ c0 + cθ c1,
//   R_i = [cθ c0 + sθ c1,  cα w + sα c2,  −sα w + cα c2],  o_i = o_{i-1} + a x_i + d c2.
void WamKinematics::chain(const Eigen::Ref<const Vector7d>& q, Chain& c) const {
  c.R[0] = params_.X_W0.linear();
  c.o[0] = params_.X_W0.translation();
  for (int i = 0; i < kDof; ++i) {
    const double th = q[i] + params_.dh[i].theta_offset_rad;
    const double ct = std::cos(th), st = std::sin(th);
    const double ca = cos_alpha_[i], sa = sin_alpha_[i];
    const Eigen::Matrix3d& P = c.R[i];
    Eigen::Matrix3d& R = c.R[i + 1];
    const Eigen::Vector3d w = -st * P.col(0) + ct * P.col(1);
    R.col(0) = ct * P.col(0) + st * P.col(1);
    R.col(1) = ca * w + sa * P.col(2);
    R.col(2) = ca * P.col(2) - sa * w;
    c.o[i + 1] = c.o[i] + params_.dh[i].a_m * R.col(0) + params_.dh[i].d_m * P.col(2);
  }
  c.R_WR = c.R[kDof] * R_7R_;
  c.p_WR = c.o[kDof] + c.R[kDof] * params_.p_7R_m;
}

void WamKinematics::frames(const Eigen::Ref<const Vector7d>& q,
                           std::array<Eigen::Isometry3d, 8>& X_W) const {
  Chain c;
  chain(q, c);
  for (int i = 0; i <= kDof; ++i) {
    X_W[i].setIdentity();
    X_W[i].linear() = c.R[i];
    X_W[i].translation() = c.o[i];
  }
}

Eigen::Isometry3d WamKinematics::racketPose(const Eigen::Ref<const Vector7d>& q) const {
  Chain c;
  chain(q, c);
  Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();
  X_WR.linear() = c.R_WR;
  X_WR.translation() = c.p_WR;
  return X_WR;
}

void WamKinematics::racketJacobian(const Eigen::Ref<const Vector7d>& q, Eigen::Isometry3d& X_WR,
                                   Matrix67d& J) const {
  Chain c;
  chain(q, c);
  X_WR.setIdentity();
  X_WR.linear() = c.R_WR;
  X_WR.translation() = c.p_WR;
  for (int i = 0; i < kDof; ++i) {
    const Eigen::Vector3d z = c.R[i].col(2);
    J.col(i).head<3>() = z.cross(c.p_WR - c.o[i]);
    J.col(i).tail<3>() = z;
  }
}

bool WamKinematics::withinLimits(const Eigen::Ref<const Vector7d>& q, double margin) const {
  for (int i = 0; i < kDof; ++i) {
    if (!(q[i] >= params_.q_min_rad[i] + margin && q[i] <= params_.q_max_rad[i] - margin)) {
      return false;
    }
  }
  return true;
}

// One damped-least-squares run. The task has 5 rows: the racket centre (3, in m) and the
// two components of the normal's rotation error orthogonal to the current normal (in rad;
// the rotation about the normal is free). Step:
//   Δq = J⁺ e + (I − J⁺ J) k (q_posture − q),   J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹,
// clipped to max_step_rad and clamped inside the limits.
bool WamKinematics::runDls(const Eigen::Vector3d& p_t, const Eigen::Vector3d& n_t,
                           const Vector7d& posture, const IkOptions& o, Vector7d& q,
                           int& iterations, double& e_p, double& e_a) const {
  using Matrix57d = Eigen::Matrix<double, 5, kDof>;
  using Matrix5d = Eigen::Matrix<double, 5, 5>;
  using Vector5d = Eigen::Matrix<double, 5, 1>;
  const Vector7d lo = params_.q_min_rad.array() + o.limit_margin_rad;
  const Vector7d hi = params_.q_max_rad.array() - o.limit_margin_rad;
  Chain c;
  for (int it = 0;; ++it) {
    chain(q, c);  // the one forward-kinematics pass of this iteration
    const Eigen::Vector3d& p = c.p_WR;
    const Eigen::Vector3d n = c.R_WR.col(2);
    const Eigen::Vector3d dp = p_t - p;
    const Eigen::Vector3d axis = n.cross(n_t);
    const double s = axis.norm();
    const double angle = std::atan2(s, n.dot(n_t));
    e_p = dp.norm();
    e_a = angle;
    if (e_p <= o.position_tolerance_m && e_a <= o.angle_tolerance_rad) return true;
    if (it >= o.max_iterations) return false;
    ++iterations;
    // Rotation error as an angle-axis vector ⟂ n; basis u1, u2 of the plane ⟂ n.
    const Eigen::Vector3d u1 = c.R_WR.col(0), u2 = c.R_WR.col(1);
    Eigen::Vector3d w_err = Eigen::Vector3d::Zero();
    if (s > 1e-15) {
      w_err = axis * (angle / s);
    } else if (n.dot(n_t) < 0.0) {
      w_err = u1 * M_PI;  // antiparallel: turn about any axis ⟂ n
    }
    // The 5-row task Jacobian straight from the frames: J_i = [z_{i-1} × (p − o_{i-1});
    // u1·z_{i-1}; u2·z_{i-1}].
    Matrix57d J;
    for (int i = 0; i < kDof; ++i) {
      const Eigen::Vector3d z = c.R[i].col(2);
      J.col(i).head<3>() = z.cross(p - c.o[i]);
      J(3, i) = u1.dot(z);
      J(4, i) = u2.dot(z);
    }
    Vector5d e;
    e.head<3>() = dp;
    e[3] = u1.dot(w_err);
    e[4] = u2.dot(w_err);
    Matrix5d A;
    A.noalias() = J * J.transpose();
    A.diagonal().array() += o.damping * o.damping;
    // The damped projector (I − J⁺J) is not an exact null-space projector: the posture pull
    // leaks into the task by ~λ²/(σ²+λ²). Fading it with the task error removes that bias,
    // so the iteration converges to the target instead of to a compromise.
    const double fade = std::min(1.0, e.norm() / o.posture_fade_error);
    const Vector7d z = (o.posture_gain * fade) * (posture - q);
    // J⁺e + (I − J⁺J) z = z + Jᵀ (J Jᵀ + λ²I)⁻¹ (e − J z): one Cholesky solve of a
    // 5-vector (J Jᵀ + λ²I is symmetric positive definite for λ > 0), no inverse.
    const Eigen::LLT<Matrix5d, Eigen::Lower> llt(A);
    const Vector5d y = llt.solve(e - J * z);
    Vector7d dq = z + J.transpose() * y;
    const double m = dq.cwiseAbs().maxCoeff();
    if (m > o.max_step_rad) dq *= o.max_step_rad / m;
    q = (q + dq).cwiseMax(lo).cwiseMin(hi);
  }
}

IkResult WamKinematics::solveIk(const Eigen::Vector3d& p_t, const Eigen::Vector3d& n_target,
                                const Eigen::Ref<const Vector7d>& q_seed, const IkOptions& o,
                                Vector7d& q_out, IkRunMemo* memo) const {
  if (!p_t.allFinite() || !n_target.allFinite()) {
    throw std::invalid_argument("WamKinematics::solveIk: target is not finite");
  }
  const double nn = n_target.norm();
  if (!(nn > 0.0)) throw std::invalid_argument("WamKinematics::solveIk: zero target normal");
  const Eigen::Vector3d n_t = n_target / nn;
  const Vector7d lo = params_.q_min_rad.array() + o.limit_margin_rad;
  const Vector7d hi = params_.q_max_rad.array() - o.limit_margin_rad;
  const Vector7d posture =
      o.posture.allFinite() ? o.posture : Vector7d(q_seed.cwiseMax(lo).cwiseMin(hi));

  // The runs this call may reuse: the caller's memo when it was made for this target,
  // posture and options, else this call's own (so a start repeated within the call is not
  // run twice).
  IkRunMemo local;
  if (memo && !memo->bound_) {
    memo->bound_ = true;
    memo->p_t_ = p_t;
    memo->n_t_ = n_t;
    memo->posture_ = posture;
    memo->options_ = o;
  }
  IkRunMemo& runs = memo && sameBits(memo->p_t_.data(), p_t.data(), 3) &&
                            sameBits(memo->n_t_.data(), n_t.data(), 3) &&
                            sameBits(memo->posture_.data(), posture.data(), kDof) &&
                            sameRunOptions(memo->options_, o)
                        ? *memo
                        : local;

  IkResult r;
  double best = std::numeric_limits<double>::infinity();
  Vector7d q_best = q_seed.cwiseMax(lo).cwiseMin(hi);
  const Vector7d mid = 0.5 * (params_.q_min_rad + params_.q_max_rad);
  const Vector7d half = 0.5 * (hi - lo);
  for (int start = 0; start <= o.restarts; ++start) {
    Vector7d q;
    if (start == 0) {
      q = q_seed;
    } else if (start == 1) {
      q = posture;
    } else if (start == 2) {
      q = mid;
    } else {
      // A fixed additive-recurrence (Kronecker) sequence over the box: deterministic,
      // spread out, and independent of any RNG stream.
      static constexpr double kPrimes[kDof] = {2, 3, 5, 7, 11, 13, 17};
      for (int i = 0; i < kDof; ++i) {
        const double u = std::fmod(std::sqrt(kPrimes[i]) * (start - 2), 1.0);
        q[i] = mid[i] + half[i] * 0.8 * (2.0 * u - 1.0);
      }
    }
    q = q.cwiseMax(lo).cwiseMin(hi);
    double e_p = 0.0, e_a = 0.0;
    ++r.starts;
    const IkRunMemo::Run* known = nullptr;
    for (int k = 0; k < runs.count_ && !known; ++k) {
      if (sameBits(runs.runs_[k].start.data(), q.data(), kDof)) known = &runs.runs_[k];
    }
    bool ok = false;
    if (known) {
      ++runs.hits_;
      q = known->q;
      ok = known->converged;
      r.iterations += known->iterations;
      e_p = known->e_p;
      e_a = known->e_a;
    } else {
      IkRunMemo::Run run;
      run.start = q;
      ok = runDls(p_t, n_t, posture, o, q, run.iterations, e_p, e_a);
      r.iterations += run.iterations;
      if (runs.count_ < IkRunMemo::kCapacity) {
        run.q = q;
        run.converged = ok;
        run.e_p = e_p;
        run.e_a = e_a;
        runs.runs_[runs.count_++] = run;
      }
    }
    // Rank candidates by error in a common scale (1 mm ~ 1 mrad).
    const double score = e_p + e_a * 1.0;  // [m] + [rad] · 1 m/rad
    if (ok) {
      q_out = q;
      r.converged = true;
      r.position_error_m = e_p;
      r.angle_error_rad = e_a;
      return r;
    }
    if (score < best) {
      best = score;
      q_best = q;
      r.position_error_m = e_p;
      r.angle_error_rad = e_a;
    }
  }
  q_out = q_best;
  return r;
}

}  // namespace ttsim::kinematics
