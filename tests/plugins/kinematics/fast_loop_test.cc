// The IK's fast inner loop (one forward pass per iteration, the Jacobian from its frames, a
// Cholesky solve against the error vector) against the textbook form it replaced: frames as
// products of DH isometries, a second pass for the Jacobian, and J⁺ = Jᵀ (J Jᵀ + λ²I)⁻¹ built
// from an explicit inverse. Both are the same iteration in exact arithmetic, so from the same
// start they must reach the same configuration up to rounding.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <iostream>
#include <limits>
#include <random>

#include "models/arm/arm_params.h"
#include "plugins/kinematics/wam_kinematics.h"
#include "plugins/kinematics/wam_kinematics_proto.h"

namespace ttsim::kinematics {
namespace {

// ---- The reference: the previous implementation, written as it was. ----
Eigen::Isometry3d dhTransform(const DhLink& l, double q) {
  const double th = q + l.theta_offset_rad;
  const double ct = std::cos(th), st = std::sin(th);
  const double ca = std::cos(l.alpha_rad), sa = std::sin(l.alpha_rad);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() << ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca;
  X.translation() << l.a_m * ct, l.a_m * st, l.d_m;
  return X;
}

struct Reference {
  WamKinematicParams p;
  Eigen::Matrix3d R_7R;

  explicit Reference(const WamKinematicParams& params) : p(params) {
    const Eigen::Vector3d z7 = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d x = (z7 - p.n_7R.dot(z7) * p.n_7R).normalized();
    R_7R.col(0) = x;
    R_7R.col(2) = p.n_7R;
    R_7R.col(1) = p.n_7R.cross(x);
  }

  void racketJacobian(const Vector7d& q, Eigen::Isometry3d& X_WR, Matrix67d& J) const {
    std::array<Eigen::Isometry3d, 8> X;
    X[0] = p.X_W0;
    for (int i = 0; i < kDof; ++i) X[i + 1] = X[i] * dhTransform(p.dh[i], q[i]);
    X_WR.linear() = X[7].linear() * R_7R;
    X_WR.translation() = X[7] * p.p_7R_m;
    X_WR.makeAffine();
    const Eigen::Vector3d pr = X_WR.translation();
    for (int i = 0; i < kDof; ++i) {
      const Eigen::Vector3d z = X[i].linear().col(2);
      J.col(i).head<3>() = z.cross(pr - X[i].translation());
      J.col(i).tail<3>() = z;
    }
  }

  bool runDls(const Eigen::Vector3d& p_t, const Eigen::Vector3d& n_t, const Vector7d& posture,
              const IkOptions& o, Vector7d& q, int& iterations) const {
    using Matrix57d = Eigen::Matrix<double, 5, kDof>;
    using Matrix5d = Eigen::Matrix<double, 5, 5>;
    const Vector7d lo = p.q_min_rad.array() + o.limit_margin_rad;
    const Vector7d hi = p.q_max_rad.array() - o.limit_margin_rad;
    Eigen::Isometry3d X;
    Matrix67d J6;
    for (int it = 0;; ++it) {
      racketJacobian(q, X, J6);
      const Eigen::Vector3d pr = X.translation();
      const Eigen::Vector3d n = X.linear().col(2);
      const Eigen::Vector3d dp = p_t - pr;
      const Eigen::Vector3d axis = n.cross(n_t);
      const double s = axis.norm();
      const double angle = std::atan2(s, n.dot(n_t));
      if (dp.norm() <= o.position_tolerance_m && angle <= o.angle_tolerance_rad) return true;
      if (it >= o.max_iterations) return false;
      ++iterations;
      Eigen::Vector3d u1 = X.linear().col(0), u2 = X.linear().col(1);
      Eigen::Vector3d w_err = Eigen::Vector3d::Zero();
      if (s > 1e-15) {
        w_err = axis * (angle / s);
      } else if (n.dot(n_t) < 0.0) {
        w_err = u1 * M_PI;
      }
      Matrix57d J;
      J.topRows<3>() = J6.topRows<3>();
      J.row(3) = u1.transpose() * J6.bottomRows<3>();
      J.row(4) = u2.transpose() * J6.bottomRows<3>();
      Eigen::Matrix<double, 5, 1> e;
      e.head<3>() = dp;
      e[3] = u1.dot(w_err);
      e[4] = u2.dot(w_err);
      Matrix5d A = J * J.transpose();
      A.diagonal().array() += o.damping * o.damping;
      const Eigen::LDLT<Matrix5d> ldlt(A);
      const Eigen::Matrix<double, kDof, 5> Jpinv = J.transpose() * ldlt.solve(Matrix5d::Identity());
      Vector7d dq = Jpinv * e;
      const double fade = std::min(1.0, e.norm() / o.posture_fade_error);
      const Vector7d z = (o.posture_gain * fade) * (posture - q);
      dq += z - Jpinv * (J * z);
      const double m = dq.cwiseAbs().maxCoeff();
      if (m > o.max_step_rad) dq *= o.max_step_rad / m;
      q = (q + dq).cwiseMax(lo).cwiseMin(hi);
    }
  }
};

TEST(WamKinematicsFastLoop, FramesAndJacobianMatchTheProductFormTo1e12) {
  const WamKinematicParams p = kinematicParamsFromProto(arm::wam7wParams());
  const WamKinematics k(p);
  const Reference ref(p);
  std::mt19937_64 rng(61);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int n = 0; n < 200; ++n) {
    Vector7d q;
    for (int i = 0; i < kDof; ++i) q[i] = p.q_min_rad[i] + (p.q_max_rad[i] - p.q_min_rad[i]) * u(rng);
    Eigen::Isometry3d X, Y;
    Matrix67d J, K;
    k.racketJacobian(q, X, J);
    ref.racketJacobian(q, Y, K);
    EXPECT_LT((X.matrix() - Y.matrix()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((J - K).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// Reachable targets: the racket pose of a random configuration in the hitting area; the start
// is that configuration moved by up to ±0.4 rad per joint, or the rest posture. One start each
// (no restarts), so the two iterations are compared step for step to convergence.
TEST(WamKinematicsFastLoop, ConvergesToTheSameConfigurationAsTheExplicitInverseFrom2000Starts) {
  const WamKinematicParams p = kinematicParamsFromProto(arm::wam7wParams());
  const WamKinematics k(p);
  const Reference ref(p);
  Vector7d q_rest;
  for (int i = 0; i < kDof; ++i) q_rest[i] = arm::wam7wParams().rest_q_rad(i);
  IkOptions o;
  o.posture = q_rest;
  o.restarts = 0;
  std::mt19937_64 rng(62);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d lo(-0.2, -0.9, -0.75), hi(0.8, -0.3, -0.35);
  int tried = 0, both_converged = 0, neither = 0, total_iterations = 0;
  double worst = 0.0;
  while (tried < 2000) {
    Vector7d q_true;
    for (int i = 0; i < kDof; ++i) {
      q_true[i] = p.q_min_rad[i] + 0.05 + (p.q_max_rad[i] - p.q_min_rad[i] - 0.1) * u(rng);
    }
    const Eigen::Isometry3d X = k.racketPose(q_true);
    const Eigen::Vector3d t = X.translation();
    if ((t.array() < lo.array()).any() || (t.array() > hi.array()).any()) continue;
    Vector7d seed = q_rest;
    if (tried % 2 == 0) {
      for (int i = 0; i < kDof; ++i) seed[i] = q_true[i] + 0.8 * (u(rng) - 0.5);
    }
    ++tried;
    const Vector7d lo_q = p.q_min_rad.array() + o.limit_margin_rad;
    const Vector7d hi_q = p.q_max_rad.array() - o.limit_margin_rad;
    Vector7d q_ref = seed.cwiseMax(lo_q).cwiseMin(hi_q), q_new;
    int it_ref = 0;
    const bool ok_ref = ref.runDls(t, X.linear().col(2), q_rest, o, q_ref, it_ref);
    const IkResult r = k.solveIk(t, X.linear().col(2), seed, o, q_new);
    ASSERT_EQ(r.converged, ok_ref) << "start " << tried;
    if (ok_ref) {
      ++both_converged;
      EXPECT_EQ(r.iterations, it_ref) << "start " << tried;
      const double d = (q_new - q_ref).cwiseAbs().maxCoeff();
      EXPECT_LT(d, 1e-9) << "start " << tried;
      worst = std::max(worst, d);
      total_iterations += it_ref;
    } else {
      ++neither;
    }
  }
  // The comparison must cover most starts (a single start without restarts from the rest
  // posture fails on some targets; both forms then fail alike, as asserted above).
  EXPECT_GT(both_converged, tried / 2) << "neither converged: " << neither;
  std::cout << "converged " << both_converged << "/2000, worst |dq| " << worst
            << " rad, mean iterations " << total_iterations / std::max(1, both_converged) << "\n";
}

}  // namespace
}  // namespace ttsim::kinematics
