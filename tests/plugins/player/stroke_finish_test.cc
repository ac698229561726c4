// Braking after the hit instead of refusing (plugins/player/stroke_finish.h).
#include "plugins/player/stroke_finish.h"

#include <gtest/gtest.h>

#include "models/arm/arm_params.h"
#include "plugins/kinematics/wam_kinematics_proto.h"
#include "plugins/player/court.h"

namespace ttsim::player {
namespace {

struct Fixture {
  proto::AnalyticPlayerConfig cfg;
  CourtModel court{{0.0, -2.355, -0.89}, -1.67, -0.7575};
  Vector7d qd_max = qdMaxOf(arm::wam7wParams());
  Vector7d qdd_max = qddMaxOf(arm::wam7wParams());
  Vector7d rest = restOf(arm::wam7wParams());
  HitPlanner planner{cfg, kinematics::kinematicParamsFromProto(arm::wam7wParams()), court, qd_max,
                     rest};
  const kinematics::WamKinematics& kin() const { return planner.kinematics(); }
  HitPlan plan(const Eigen::Vector3d& p, const Eigen::Vector3d& v) const {
    return planner.plan(1.0, p, v, rest);
  }
};

// A table stand-in: rejects configurations within r [rad] of q_bad.
ClearanceCheck avoid(const Vector7d& q_bad, double r) {
  return [q_bad, r](const Vector7d& q, std::string* why) {
    if ((q - q_bad).norm() >= r) return true;
    if (why) *why = "stroke brings the test obstacle near";
    return false;
  };
}

void expectSameStroke(const arm::JointTrajectory& a, const arm::JointTrajectory& b, double t0,
                      double t1) {
  Vector7d q, qd, qdd, q2, qd2, qdd2;
  for (double t = t0; t <= t1; t += 0.001) {
    a.evaluate(t, q, qd, qdd);
    b.evaluate(t, q2, qd2, qdd2);
    ASSERT_EQ(q, q2) << t;
    ASSERT_EQ(qd, qd2) << t;
    ASSERT_EQ(qdd, qdd2) << t;
  }
}

TEST(BuildStroke, IsPlanStrokesStrokeAndTheFaultSearchItsVerdict) {
  // planStroke is buildStroke + firstStrokeFault (stroke.cc); the contract callers rely on,
  // over a spread of balls and velocity margins (some refused for limits or velocity, some
  // not): the unchecked stroke is planStroke's bit for bit, and firstStrokeFault finds a fault
  // exactly when planStroke refuses, with planStroke's reason.
  Fixture f;
  int accepted = 0, refused = 0;
  for (double x : {-0.3, 0.05, 0.4, 0.7}) {
    for (double margin : {0.35, 0.9}) {
      const HitPlan h = f.plan({x, 0.0, -0.45}, {-0.3, 3.6, 0.4});
      if (!h.ok) continue;
      const ClearanceCheck clear = avoid(f.rest + Vector7d::Constant(0.4), 0.3);
      std::string why_plan, why_build;
      const auto planned =
          planStroke(h, 0.2, f.rest, Vector7d::Zero(), Vector7d::Zero(), StageTimes{}, f.rest,
                     f.kin(), f.qd_max, margin, 0.05, &why_plan, clear);
      const auto built = buildStroke(h, 0.2, f.rest, Vector7d::Zero(), Vector7d::Zero(),
                                     StageTimes{}, f.rest, f.kin(), 0.05, &why_build);
      ASSERT_TRUE(built) << why_build;
      const StrokeFault fault =
          firstStrokeFault(*built, 0.2, h.t_hit_s, f.kin(), f.qd_max, margin, clear);
      EXPECT_EQ(fault.found, planned == nullptr) << x << " " << margin;
      if (planned) {
        ++accepted;
        expectSameStroke(*planned, *built, 0.2, built->endTime_s() + 0.1);
      } else {
        ++refused;
        EXPECT_EQ(fault.why, why_plan);
      }
    }
  }
  EXPECT_GT(accepted, 0);
  EXPECT_GT(refused, 0);
}

TEST(BuildStroke, TooLateIsNoStroke) {
  Fixture f;
  const HitPlan h = f.plan({0.05, 0.0, -0.45}, {-0.3, 3.6, 0.4});
  ASSERT_TRUE(h.ok) << h.reason;
  std::string why;
  EXPECT_FALSE(buildStroke(h, h.t_hit_s - 0.05, f.rest, Vector7d::Zero(), Vector7d::Zero(),
                           StageTimes{}, f.rest, f.kin(), 0.05, &why));
  EXPECT_NE(why.find("too late"), std::string::npos) << why;
}

TEST(BrakedStroke, FollowsTheStrokeToTheCutThenStopsWithinTheAccelerationLimits) {
  Fixture f;
  const HitPlan h = f.plan({0.05, 0.0, -0.45}, {-0.3, 3.6, 0.4});
  ASSERT_TRUE(h.ok) << h.reason;
  const auto stroke = buildStroke(h, 0.2, f.rest, Vector7d::Zero(), Vector7d::Zero(), StageTimes{},
                                  f.rest, f.kin(), 0.05, nullptr);
  ASSERT_TRUE(stroke);
  FinishOptions o;  // 20 ms, 80 % of the limits
  const auto braked = brakeAfterHit(stroke, h.t_hit_s, h.t_hit_s + 0.3, f.qdd_max, o);
  ASSERT_TRUE(braked);
  const double cut = h.t_hit_s + o.delay_s;
  EXPECT_EQ(braked->cut_s(), cut);
  // Up to the cut: the stroke itself, bit for bit, through the hit.
  expectSameStroke(*stroke, *braked, stroke->startTime_s(), cut - 1e-6);
  Vector7d q, qd, qdd, qc, qdc, qddc;
  braked->evaluate(h.t_hit_s, q, qd, qdd);
  EXPECT_EQ(q, h.q_hit);
  stroke->evaluate(cut, qc, qdc, qddc);
  ASSERT_GT(qdc.norm(), 1.0);  // still moving fast at the cut: the braking matters
  // From the cut: continuous in q and q̇, every joint's |q̈| within 80 % of its limit with the
  // slowest joint at it, q̇ falling linearly to zero at cut + t_b for all joints together.
  const double tb = braked->brakeDuration_s();
  double worst = 0.0;
  for (int i = 0; i < 7; ++i) worst = std::max(worst, std::abs(qdc[i]) / (0.8 * f.qdd_max[i]));
  EXPECT_DOUBLE_EQ(tb, worst);
  braked->evaluate(cut, q, qd, qdd);
  EXPECT_EQ(q, qc);
  EXPECT_EQ(qd, qdc);
  for (double tau = 0.0; tau < tb; tau += tb / 50) {
    braked->evaluate(cut + tau, q, qd, qdd);
    for (int i = 0; i < 7; ++i) EXPECT_LE(std::abs(qdd[i]), 0.8 * f.qdd_max[i] * (1 + 1e-12));
    EXPECT_LT((qd - qdc * (1.0 - tau / tb)).norm(), 1e-12);
    // q̇ is the derivative of q (central difference).
    Vector7d qa, qb, d1, d2;
    braked->evaluate(cut + tau + 1e-6, qa, d1, d2);
    braked->evaluate(cut + tau + 3e-6, qb, d1, d2);
    EXPECT_LT(((qb - qa) / 2e-6 - qd).norm(), 1e-3 * (1.0 + qd.norm()));
  }
  // Stopped: at q_c + q̇_c t_b / 2 (the area under the linear ramp), held ever after.
  EXPECT_DOUBLE_EQ(braked->endTime_s(), cut + tb);
  for (double t : {cut + tb, cut + tb + 0.5, cut + tb + 10.0}) {
    braked->evaluate(t, q, qd, qdd);
    EXPECT_LT((q - (qc + 0.5 * tb * qdc)).norm(), 1e-12);
    EXPECT_EQ(qd, Vector7d::Zero());
    EXPECT_EQ(qdd, Vector7d::Zero());
  }
}

TEST(BrakeAfterHit, AFaultBeforeTheCutIsNotBraked) {
  Fixture f;
  const HitPlan h = f.plan({0.05, 0.0, -0.45}, {-0.3, 3.6, 0.4});
  ASSERT_TRUE(h.ok) << h.reason;
  const auto stroke = buildStroke(h, 0.2, f.rest, Vector7d::Zero(), Vector7d::Zero(), StageTimes{},
                                  f.rest, f.kin(), 0.05, nullptr);
  FinishOptions o;
  EXPECT_FALSE(brakeAfterHit(stroke, h.t_hit_s, h.t_hit_s - 0.1, f.qdd_max, o));
  EXPECT_FALSE(brakeAfterHit(stroke, h.t_hit_s, h.t_hit_s, f.qdd_max, o));
  EXPECT_FALSE(brakeAfterHit(stroke, h.t_hit_s, h.t_hit_s + o.delay_s, f.qdd_max, o));
  EXPECT_TRUE(brakeAfterHit(stroke, h.t_hit_s, h.t_hit_s + o.delay_s + 0.005, f.qdd_max, o));
}

TEST(BrakedStroke, BadDecelerationIsRefusedByJoint) {
  Fixture f;
  const auto stroke = std::make_shared<arm::QuinticTrajectory>(0.0, 1.0, f.rest, f.rest);
  Vector7d a = f.qdd_max;
  a[3] = 0.0;
  try {
    BrakedStroke b(stroke, 0.5, a);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint 4"), std::string::npos) << e.what();
  }
}

TEST(PlanStrokeOrBrake, AStrokeFaultyOnlyInItsReturnBrakesAndPassesTheChecks) {
  // The obstacle sits at the rest posture the return ends in; the stroke starts elsewhere, so
  // its only fault is in the return to rest. planStroke refuses it; braking after the hit
  // plays it, and the braked stroke passes every check planStroke makes.
  Fixture f;
  const HitPlan h = f.plan({0.05, 0.0, -0.45}, {-0.3, 3.6, 0.4});
  ASSERT_TRUE(h.ok) << h.reason;
  Vector7d q0 = f.rest;
  q0[0] += 0.4;
  q0[2] -= 0.3;
  const ClearanceCheck clear = avoid(f.rest, 0.1);
  std::string why;
  EXPECT_FALSE(planStroke(h, 0.2, q0, Vector7d::Zero(), Vector7d::Zero(), StageTimes{}, f.rest,
                          f.kin(), f.qd_max, 0.9, 0.05, &why, clear));
  EXPECT_NE(why.find("test obstacle"), std::string::npos) << why;
  bool braked = false;
  const auto s = planStrokeOrBrake(h, 0.2, q0, Vector7d::Zero(), Vector7d::Zero(), StageTimes{},
                                   f.rest, f.kin(), f.qd_max, 0.9, 0.05, f.qdd_max, FinishOptions{},
                                   &why, &braked, clear);
  ASSERT_TRUE(s) << why;
  EXPECT_TRUE(braked);
  EXPECT_FALSE(firstStrokeFault(*s, 0.2, h.t_hit_s, f.kin(), f.qd_max, 0.9, clear).found);
  Vector7d q, qd, qdd;
  s->evaluate(h.t_hit_s, q, qd, qdd);
  EXPECT_EQ(q, h.q_hit);
  EXPECT_LT((qd - h.qd_hit).norm(), 1e-9);
  EXPECT_LT(s->endTime_s(), h.t_hit_s + 0.2);  // stopped long before the return would have
}

TEST(PlanStrokeOrBrake, AStrokeFaultyBeforeTheHitIsStillRefused) {
  Fixture f;
  const HitPlan h = f.plan({0.05, 0.0, -0.45}, {-0.3, 3.6, 0.4});
  ASSERT_TRUE(h.ok) << h.reason;
  // The obstacle at the hitting posture itself.
  const ClearanceCheck clear = avoid(h.q_hit, 0.05);
  std::string why;
  bool braked = true;
  EXPECT_FALSE(planStrokeOrBrake(h, 0.2, f.rest, Vector7d::Zero(), Vector7d::Zero(), StageTimes{},
                                 f.rest, f.kin(), f.qd_max, 0.9, 0.05, f.qdd_max, FinishOptions{},
                                 &why, &braked, clear));
  EXPECT_FALSE(braked);
  EXPECT_NE(why.find("test obstacle"), std::string::npos) << why;
  EXPECT_NE(why.find("s from the hit"), std::string::npos) << why;
  EXPECT_EQ(why.find("braking"), std::string::npos) << why;
  // A velocity limit on the swing (a margin the hitting velocity itself exceeds).
  EXPECT_FALSE(planStrokeOrBrake(h, 0.2, f.rest, Vector7d::Zero(), Vector7d::Zero(), StageTimes{},
                                 f.rest, f.kin(), f.qd_max, 0.05, 0.05, f.qdd_max, FinishOptions{},
                                 &why, &braked));
  EXPECT_NE(why.find("velocity limit"), std::string::npos) << why;
}

TEST(PlanStrokeOrBrake, AFaultlessStrokeIsPlanStrokes) {
  Fixture f;
  const HitPlan h = f.plan({0.05, 0.0, -0.45}, {-0.3, 3.6, 0.4});
  ASSERT_TRUE(h.ok) << h.reason;
  std::string why;
  bool braked = true;
  const auto a = planStroke(h, 0.2, f.rest, Vector7d::Zero(), Vector7d::Zero(), StageTimes{},
                            f.rest, f.kin(), f.qd_max, 0.9, 0.05, &why);
  const auto b =
      planStrokeOrBrake(h, 0.2, f.rest, Vector7d::Zero(), Vector7d::Zero(), StageTimes{}, f.rest,
                        f.kin(), f.qd_max, 0.9, 0.05, f.qdd_max, FinishOptions{}, &why, &braked);
  ASSERT_TRUE(a) << why;
  ASSERT_TRUE(b) << why;
  EXPECT_FALSE(braked);
  expectSameStroke(*a, *b, 0.2, a->endTime_s() + 0.1);
}

}  // namespace
}  // namespace ttsim::player
