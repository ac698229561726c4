// WAM kinematics (plugins/kinematics): FK against the DH test vectors of tabletennis.md §3.1
// and an independent matrix-product DH evaluation, the Jacobian against finite differences,
// IK over the hitting area, and allocation-free evaluation.
#include "plugins/kinematics/wam_kinematics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "models/arm/arm_params.h"
#include "plugins/kinematics/wam_kinematics_proto.h"

namespace ttsim::kinematics {
namespace {

WamKinematicParams nominal() { return kinematicParamsFromProto(arm::wam7wParams()); }

Vector7d restPosture() {
  Vector7d q;
  for (int i = 0; i < kDof; ++i) q[i] = arm::wam7wParams().rest_q_rad(i);
  return q;
}

// The DH base frame and the tool plate: what the §3.1 vectors are stated in.
WamKinematicParams toolPlateInBaseFrame() {
  WamKinematicParams p = nominal();
  p.X_W0 = Eigen::Isometry3d::Identity();
  p.p_7R_m.setZero();
  return p;
}

// Independent DH: 4x4 homogeneous matrices multiplied in the textbook order
// Rz(θ)·Tz(d)·Tx(a)·Rx(α), with no shared code.
Eigen::Matrix4d independentDh(const WamKinematicParams& p, const Vector7d& q) {
  Eigen::Matrix4d T = p.X_W0.matrix();
  for (int i = 0; i < kDof; ++i) {
    const double th = q[i] + p.dh[i].theta_offset_rad;
    Eigen::Matrix4d Rz = Eigen::Matrix4d::Identity(), Tz = Eigen::Matrix4d::Identity(),
                    Tx = Eigen::Matrix4d::Identity(), Rx = Eigen::Matrix4d::Identity();
    Rz.topLeftCorner<3, 3>() = Eigen::AngleAxisd(th, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Tz(2, 3) = p.dh[i].d_m;
    Tx(0, 3) = p.dh[i].a_m;
    Rx.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(p.dh[i].alpha_rad, Eigen::Vector3d::UnitX()).toRotationMatrix();
    T = T * Rz * Tz * Tx * Rx;
  }
  return T;
}

Vector7d randomQ(std::mt19937_64& rng, const WamKinematicParams& p, double margin = 0.0) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Vector7d q;
  for (int i = 0; i < kDof; ++i) {
    q[i] = p.q_min_rad[i] + margin + (p.q_max_rad[i] - p.q_min_rad[i] - 2 * margin) * u(rng);
  }
  return q;
}

TEST(WamKinematics, ToolPlateMatchesTheFourDhTestVectors) {
  const WamKinematics k(toolPlateInBaseFrame());
  struct Case {
    Vector7d q;
    Eigen::Vector3d p;
  };
  Vector7d q_zero = Vector7d::Zero();
  Vector7d q_home;
  q_home << 0, -2, 0, 3.13, 0, 0, 0;
  Vector7d q_elbow = Vector7d::Zero();
  q_elbow[3] = M_PI / 2;
  Vector7d q_mixed;
  q_mixed << 0.5, 0.3, -0.2, 1.2, 0.4, -0.3, 0.1;
  const Case cases[] = {{q_zero, {0, 0, 0.9109}},
                        {q_home, {-0.2116, 0, 0.0067}},
                        {q_elbow, {0.4059, 0, 0.5950}},
                        {q_mixed, {0.5202, 0.1957, 0.6014}}};
  for (const Case& c : cases) {
    const Eigen::Vector3d p = k.racketPose(c.q).translation();
    EXPECT_LT((p - c.p).cwiseAbs().maxCoeff(), 1e-4) << "q = " << c.q.transpose() << "\n p = "
                                                     << p.transpose();
  }
}

TEST(WamKinematics, MatchesAnIndependentDhProductAt100RandomConfigurations) {
  const WamKinematicParams p = nominal();
  const WamKinematics k(p);
  std::mt19937_64 rng(4);
  for (int n = 0; n < 100; ++n) {
    const Vector7d q = randomQ(rng, p);
    std::array<Eigen::Isometry3d, 8> X;
    k.frames(q, X);
    const Eigen::Matrix4d T = independentDh(p, q);
    EXPECT_LT((X[7].matrix() - T).cwiseAbs().maxCoeff(), 1e-12);
    const Eigen::Vector3d p_racket = (T * p.p_7R_m.homogeneous()).head<3>();
    const Eigen::Isometry3d X_WR = k.racketPose(q);
    EXPECT_LT((X_WR.translation() - p_racket).norm(), 1e-12);
    EXPECT_LT((X_WR.linear().col(2) - T.topLeftCorner<3, 3>() * p.n_7R).norm(), 1e-12);
    EXPECT_NEAR(X_WR.linear().determinant(), 1.0, 1e-12);
  }
}

TEST(WamKinematics, JacobianMatchesCentralDifferences) {
  const WamKinematicParams p = nominal();
  const WamKinematics k(p);
  std::mt19937_64 rng(5);
  const double h = 1e-6;
  for (int n = 0; n < 20; ++n) {
    const Vector7d q = randomQ(rng, p);
    Eigen::Isometry3d X;
    Matrix67d J;
    k.racketJacobian(q, X, J);
    for (int i = 0; i < kDof; ++i) {
      Vector7d qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Eigen::Isometry3d Xp = k.racketPose(qp), Xm = k.racketPose(qm);
      const Eigen::Vector3d v = (Xp.translation() - Xm.translation()) / (2 * h);
      // ω from the rotation difference: (Rp Rmᵀ) ≈ I + [ω 2h]×.
      const Eigen::Matrix3d dR = Xp.linear() * Xm.linear().transpose();
      const Eigen::AngleAxisd aa(dR);
      const Eigen::Vector3d w = aa.axis() * aa.angle() / (2 * h);
      EXPECT_LT((J.col(i).head<3>() - v).norm(), 1e-8) << "joint " << i;
      EXPECT_LT((J.col(i).tail<3>() - w).norm(), 1e-8) << "joint " << i;
    }
  }
}

// Random configurations whose racket centre is in the hitting area above the near half of
// the table (paper §3.1: about 1 m², restricted to avoid singularities), at least 2 cm
// inside the joint limits; the IK starts from the rest posture, never from the answer.
TEST(WamKinematics, IkReaches1000RandomHittingPosesWithin1mmAnd1Degree) {
  const WamKinematicParams p = nominal();
  const WamKinematics k(p);
  const Vector7d q_rest = restPosture();
  std::mt19937_64 rng(6);
  const Eigen::Vector3d lo(-0.2, -0.9, -0.75), hi(0.8, -0.3, -0.35);
  IkOptions o;
  o.posture = q_rest;
  int solved = 0, tried = 0, total_iterations = 0, worst_starts = 0;
  double worst_p = 0.0, worst_a = 0.0;
  while (tried < 1000) {
    const Vector7d q_true = randomQ(rng, p, 0.05);
    const Eigen::Isometry3d X = k.racketPose(q_true);
    const Eigen::Vector3d t = X.translation();
    if ((t.array() < lo.array()).any() || (t.array() > hi.array()).any()) continue;
    ++tried;
    Vector7d q;
    const IkResult r = k.solveIk(t, X.linear().col(2), q_rest, o, q);
    const Eigen::Isometry3d Y = k.racketPose(q);
    const double e_p = (Y.translation() - t).norm();
    const double e_a = std::acos(std::min(1.0, Y.linear().col(2).dot(X.linear().col(2))));
    EXPECT_TRUE(k.withinLimits(q));
    if (r.converged && e_p <= 1e-3 && e_a <= M_PI / 180) ++solved;
    worst_p = std::max(worst_p, e_p);
    worst_a = std::max(worst_a, e_a);
    worst_starts = std::max(worst_starts, r.starts);
    total_iterations += r.iterations;
  }
  EXPECT_EQ(solved, 1000) << "worst position error " << worst_p << " m, angle " << worst_a
                          << " rad, most starts " << worst_starts << ", mean iterations "
                          << total_iterations / 1000.0;
}

bool sameBits(const Vector7d& a, const Vector7d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * kDof) == 0;
}

void expectSameResult(const IkResult& a, const Vector7d& qa, const IkResult& b,
                      const Vector7d& qb) {
  EXPECT_TRUE(sameBits(qa, qb));
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.starts, b.starts);
  EXPECT_EQ(a.position_error_m, b.position_error_m);
  EXPECT_EQ(a.angle_error_rad, b.angle_error_rad);
}

// The memo of single-start runs (IkRunMemo), as the player uses it: one target solved from
// the rest posture and from the rest posture with joint 1 or 3 turned ±0.5 rad, with and
// without restarts. Every result equals the one solved without a memo, bit for bit,
// whether the target is reachable or not; the memo is used (later seeds reuse the fixed
// restarts), and a memo made for another target is left alone.
TEST(WamKinematics, IkRunMemoGivesTheSameResultsBitForBit) {
  const WamKinematicParams p = nominal();
  const WamKinematics k(p);
  const Vector7d q_rest = restPosture();
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> far(-0.6, 0.6);
  IkOptions o;
  o.posture = q_rest;
  int hits = 0, unconverged = 0;
  for (int n = 0; n < 60; ++n) {
    // Reachable targets (a random configuration's racket pose) and, every third one, the
    // same pushed up to 0.6 m away (often out of reach).
    const Eigen::Isometry3d X = k.racketPose(randomQ(rng, p, 0.05));
    Eigen::Vector3d t = X.translation();
    if (n % 3 == 0) t += Eigen::Vector3d(far(rng), far(rng), far(rng));
    const Eigen::Vector3d normal = X.linear().col(2);
    IkRunMemo memo;
    for (int restarts : {8, 0}) {
      o.restarts = restarts;
      for (int j : {-1, 0, 2}) {
        for (double turn : {-0.5, 0.5}) {
          if (j < 0 && turn > 0) continue;
          Vector7d seed = q_rest;
          if (j >= 0) seed[j] += turn;
          Vector7d q_plain, q_memo;
          const IkResult plain = k.solveIk(t, normal, seed, o, q_plain);
          const IkResult with = k.solveIk(t, normal, seed, o, q_memo, &memo);
          expectSameResult(plain, q_plain, with, q_memo);
          if (!plain.converged) ++unconverged;
        }
      }
    }
    hits += memo.hits();
    // Another target: the memo is not consulted and the result is unchanged.
    const int before = memo.hits();
    o.restarts = 8;
    Vector7d q_plain, q_memo;
    const Eigen::Vector3d other = t + Eigen::Vector3d(0.01, 0.0, 0.0);
    const IkResult plain = k.solveIk(other, normal, q_rest, o, q_plain);
    const IkResult with = k.solveIk(other, normal, q_rest, o, q_memo, &memo);
    expectSameResult(plain, q_plain, with, q_memo);
    EXPECT_EQ(memo.hits(), before);
  }
  EXPECT_GT(hits, 100);
  EXPECT_GT(unconverged, 5);  // the out-of-reach side was exercised
}

// A start equal to an earlier one in the same call (the seed is the posture, the first
// restart) is not run again, yet counts as run: out of reach, every start of the call
// uses all its iterations.
TEST(WamKinematics, IkRepeatedStartCountsAsRunWithoutRunning) {
  const WamKinematics k(nominal());
  const Vector7d q_rest = restPosture();
  IkOptions o;
  o.posture = q_rest;
  o.restarts = 2;
  o.max_iterations = 50;
  IkRunMemo memo;
  Vector7d q;
  const IkResult r = k.solveIk(Eigen::Vector3d(5.0, 0.0, 0.0), Eigen::Vector3d::UnitZ(), q_rest,
                               o, q, &memo);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.starts, 3);
  EXPECT_EQ(r.iterations, 3 * o.max_iterations);
  EXPECT_EQ(memo.hits(), 1);  // the posture start, reused from the seed's run
  EXPECT_EQ(memo.size(), 2);  // two runs made: the seed (= posture) and the middle
}

TEST(WamKinematics, IkKeepsJointsInsideTheLimitsWhenTheTargetIsOutOfReach) {
  const WamKinematics k(nominal());
  Vector7d q;
  const IkResult r = k.solveIk({0.0, -3.0, -0.5}, {0, -1, 0}, Vector7d::Zero(), IkOptions{}, q);
  EXPECT_FALSE(r.converged);
  EXPECT_GT(r.position_error_m, 1.0);
  EXPECT_TRUE(k.withinLimits(q));
}

TEST(WamKinematics, FkJacobianAndIkDoNotAllocate) {
  const WamKinematics k(nominal());
  Vector7d q;
  q << 0.3, 0.4, -0.2, 1.9, 0.3, 0.2, 0.1;
  const Eigen::Isometry3d X_target = k.racketPose(q + Vector7d::Constant(0.05));
  Eigen::Isometry3d X;
  Matrix67d J;
  Vector7d q_out;
  Eigen::internal::set_is_malloc_allowed(false);
  k.racketJacobian(q, X, J);
  const IkResult r =
      k.solveIk(X_target.translation(), X_target.linear().col(2), q, IkOptions{}, q_out);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(r.converged);
}

TEST(WamKinematics, RejectsBadParameters) {
  WamKinematicParams p = nominal();
  p.q_min_rad[3] = 4.0;
  EXPECT_THROW(
      {
        try {
          WamKinematics k(p);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("joint 4"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
  p = nominal();
  p.n_7R = Eigen::Vector3d::UnitZ();
  EXPECT_THROW(WamKinematics{p}, std::invalid_argument);
  p.n_7R = Eigen::Vector3d(0, 2, 0);
  EXPECT_THROW(WamKinematics{p}, std::invalid_argument);
}

}  // namespace
}  // namespace ttsim::kinematics
