#include "models/ball/ccd_audit.h"

#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ttsim::ball {
namespace {

using Aabb = Eigen::AlignedBox3d;

Aabb sweptBall(const AuditStep& s, double inflate) {
  Aabb b;
  for (const auto& p : {s.p_a, s.p_mid, s.p_b}) b.extend(p);
  b.min().array() -= inflate;
  b.max().array() += inflate;
  return b;
}

fcl::Transform3d translation(const Eigen::Vector3d& p) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.translation() = p;
  return X;
}

// Pose of FCL's cylinder (axis along local z) for a racket state.
fcl::Transform3d racketPose(const RacketState& r) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), r.n_W).toRotationMatrix();
  X.translation() = r.p_W_center;
  return X;
}

double sag(const Eigen::Vector3d& a, const Eigen::Vector3d& m, const Eigen::Vector3d& b) {
  return (m - 0.5 * (a + b)).norm();
}

}  // namespace

struct CcdAuditor::Impl {
  std::shared_ptr<fcl::Boxd> robot_half, opponent_half, net;
  std::shared_ptr<fcl::Cylinderd> racket;
  fcl::Transform3d X_robot_half, X_opponent_half, X_net;
  Aabb bb_robot_half, bb_opponent_half, bb_net;
};

CcdAuditor::CcdAuditor(const TableGeometry& table, double ball_radius_m, const RacketDisc& disc)
    : impl_(std::make_unique<Impl>()), r_(ball_radius_m), disc_(disc), table_(table) {
  auto box = [](const Box& b, std::shared_ptr<fcl::Boxd>& shape, fcl::Transform3d& X, Aabb& bb) {
    shape = std::make_shared<fcl::Boxd>(b.size());
    X = translation(b.center());
    bb = Aabb(b.lo, b.hi);
  };
  box(table.robot_half, impl_->robot_half, impl_->X_robot_half, impl_->bb_robot_half);
  box(table.opponent_half, impl_->opponent_half, impl_->X_opponent_half, impl_->bb_opponent_half);
  box(table.net, impl_->net, impl_->X_net, impl_->bb_net);
  impl_->racket = std::make_shared<fcl::Cylinderd>(disc.radius_m, disc.thickness_m);
}

CcdAuditor::~CcdAuditor() = default;

void CcdAuditor::audit(const AuditStep& s) {
  ++steps_;
  double margin = 2.0 * sag(s.p_a, s.p_mid, s.p_b) + 1e-6;
  if (s.has_racket) {
    const Eigen::Vector3d n_chord = (s.r_a.n_W + s.r_b.n_W).normalized();
    margin += 2.0 * (sag(s.r_a.p_W_center, s.r_mid.p_W_center, s.r_b.p_W_center) +
                     disc_.radius_m * (s.r_mid.n_W - n_chord).norm());
  }
  // A step so long that the margin swallows the ball cannot be audited meaningfully.
  margin = std::min(margin, 0.5 * r_);

  fcl::ContinuousCollisionRequestd req(100, 1e-7, fcl::CCDM_LINEAR, fcl::GST_LIBCCD,
                                       fcl::CCDC_CONSERVATIVE_ADVANCEMENT);
  const fcl::Transform3d Xa = translation(s.p_a), Xb = translation(s.p_b);

  // Contact at some time in [ta, tb]: a discrete test at both ends (conservative
  // advancement stops at toc = 1 without testing the end pose), then FCL's conservative
  // advancement in between. FCL's CA for shapes stops at a fixed relative time tolerance
  // (t_err = 1e-4 in 0.7, whatever the request says) with a loose motion bound, so it can
  // report a contact while the bodies are still apart: a "no" from it is final, a "yes"
  // is confirmed by advancing from its time of contact with FCL distance queries and an
  // exact bound on the relative motion of the two bodies along the chords.
  auto ccd = [&](double radius, const fcl::CollisionGeometryd* other, const fcl::Transform3d& Xo_a,
                 const fcl::Transform3d& Xo_b, double extent_other) {
    fcl::Sphered ball(radius);
    fcl::CollisionRequestd creq;
    fcl::CollisionResultd cres;
    fcl_queries_ += 3;
    if (fcl::collide(&ball, Xb, other, Xo_b, creq, cres)) return true;
    cres.clear();
    if (fcl::collide(&ball, Xa, other, Xo_a, creq, cres)) return true;
    fcl::ContinuousCollisionResultd res;
    fcl::continuousCollide(&ball, Xa, Xb, other, Xo_a, Xo_b, req, res);
    if (!res.is_collide) return false;
    const Eigen::Quaterniond qa(Xo_a.linear()), qb(Xo_b.linear());
    const double angle = qa.angularDistance(qb);
    const double bound = ((Xb.translation() - Xa.translation()) -
                          (Xo_b.translation() - Xo_a.translation())).norm() + extent_other * angle;
    if (!(bound > 0.0)) return false;
    double tau = std::max(0.0, res.time_of_contact - 1e-3);
    fcl::DistanceRequestd dreq;
    for (int it = 0; it < 2000 && tau <= 1.0; ++it) {
      fcl::Transform3d X1 = fcl::Transform3d::Identity(), X2 = fcl::Transform3d::Identity();
      X1.translation() = (1.0 - tau) * Xa.translation() + tau * Xb.translation();
      X2.linear() = qa.slerp(tau, qb).toRotationMatrix();
      X2.translation() = (1.0 - tau) * Xo_a.translation() + tau * Xo_b.translation();
      fcl::DistanceResultd dres;
      ++fcl_queries_;
      const double d = fcl::distance(&ball, X1, other, X2, dreq, dres);
      if (d <= 1e-9) return true;
      tau += d / bound;
    }
    return false;  // apart over the whole step (or a graze closer than FCL resolves)
  };

  auto check = [&](AuditObstacle which, const char* name, const Aabb& bb_other,
                   const fcl::CollisionGeometryd* other, const fcl::Transform3d& Xo_a,
                   const fcl::Transform3d& Xo_b, double extent_other) {
    const bool rooted = (s.root_at_tb & which) != 0;
    bool near = sweptBall(s, r_ + margin).intersects(bb_other);
    bool missed = false, phantom = false;
    if (near) {
      missed = !rooted && ccd(r_ - margin, other, Xo_a, Xo_b, extent_other);
      phantom = rooted && !ccd(r_ + margin, other, Xo_a, Xo_b, extent_other);
    } else {
      phantom = rooted;
    }
    if (missed || phantom) {
      std::ostringstream os;
      os.precision(17);
      os << "CCD audit: " << (missed ? "contact missed by the root finder" : "root without contact")
         << " with " << name << " in step [" << s.ta_s << ", " << s.tb_s << "] s, ball "
         << s.p_a.transpose() << " -> " << s.p_b.transpose() << ", margin " << margin << " m";
      throw CcdAuditError(os.str());
    }
  };

  check(kAuditRobotHalf, "robot half of the table", impl_->bb_robot_half, impl_->robot_half.get(),
        impl_->X_robot_half, impl_->X_robot_half, 0.0);
  check(kAuditOpponentHalf, "opponent half of the table", impl_->bb_opponent_half,
        impl_->opponent_half.get(), impl_->X_opponent_half, impl_->X_opponent_half, 0.0);
  check(kAuditNet, "net", impl_->bb_net, impl_->net.get(), impl_->X_net, impl_->X_net, 0.0);
  if (s.has_racket) {
    Aabb bb;
    const double ext = disc_.radius_m + disc_.thickness_m;
    for (const auto* r : {&s.r_a, &s.r_mid, &s.r_b}) bb.extend(r->p_W_center);
    bb.min().array() -= ext + margin;
    bb.max().array() += ext + margin;
    check(kAuditRacket, "racket", bb, impl_->racket.get(), racketPose(s.r_a), racketPose(s.r_b),
          std::hypot(disc_.radius_m, 0.5 * disc_.thickness_m));
  } else if (s.root_at_tb & kAuditRacket) {
    throw CcdAuditError("CCD audit: racket root without a racket");
  }
}

}  // namespace ttsim::ball
