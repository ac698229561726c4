// The hitting plan in joint space and the staged quintic stroke.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "models/arm/arm_params.h"
#include "plugins/kinematics/wam_kinematics_proto.h"
#include "plugins/player/stroke.h"

namespace ttsim::player {
namespace {

struct Fixture {
  proto::AnalyticPlayerConfig cfg;
  kinematics::WamKinematicParams kin = kinematics::kinematicParamsFromProto(arm::wam7wParams());
  CourtModel court{{0.0, -2.355, -0.89}, -1.67, -0.7575};
  Vector7d qd_max, rest;
  Fixture() {
    for (int i = 0; i < 7; ++i) {
      qd_max[i] = arm::wam7wParams().joint(i).velocity_max_radps();
      rest[i] = arm::wam7wParams().rest_q_rad(i);
    }
  }
  HitPlanner planner() const { return HitPlanner(cfg, kin, court, qd_max, rest); }
};

TEST(HitPlanner, JointHitStateRealisesTheRacketPlan) {
  Fixture f;
  const HitPlanner planner = f.planner();
  const HitPlan h = planner.plan(1.0, {0.05, 0.0, -0.45}, {-0.3, 3.6, 0.4}, f.rest);
  ASSERT_TRUE(h.ok) << h.reason;
  const Eigen::Isometry3d X = planner.kinematics().racketPose(h.q_hit);
  EXPECT_LT((X.translation() - h.p_racket_W).norm(), 1e-4);
  EXPECT_LT(std::acos(std::min(1.0, X.linear().col(2).dot(h.racket.n_W))), 1e-3);
  Eigen::Isometry3d Xj;
  kinematics::Matrix67d J;
  planner.kinematics().racketJacobian(h.q_hit, Xj, J);
  const Eigen::Matrix<double, 6, 1> twist = J * h.qd_hit;
  EXPECT_LT((twist.head<3>() - h.racket.v_W).norm(), 1e-9);
  EXPECT_LT(twist.tail<3>().norm(), 1e-9);
  // The planned return clears the net and lands on the target (the planner's own model).
  Eigen::Vector3d p = h.p_ball_W, v = h.v_out_W;
  fly(planner.flight(), p, v, h.flight_time_s);
  EXPECT_LT((p - f.court.target_W).norm(), 1e-6);
  EXPECT_GE(heightAtPlane(planner.flight(), h.p_ball_W, h.v_out_W, f.court.net_y_m, 2.0),
            f.court.net_top_z_m + f.cfg.ball_radius_m() + f.cfg.net_clearance_m());
}

// With drag, a ball's successive aims share a memo (the player's re-plans as its prediction
// moves): each is the memo-free aim up to the shooting's tolerance, with the same flight time.
TEST(HitPlanner, AimMemoKeepsEachAimWithinTheShootingTolerance) {
  Fixture f;   // drag on (the config's default)
  const HitPlanner planner = f.planner();
  AimMemo memo;
  for (int k = 0; k < 30; ++k) {
    const Eigen::Vector3d p(0.05 + 0.002 * k, 0.0, -0.45 - 0.001 * k), v(-0.3, 3.6, 0.4 - 0.01 * k);
    const double t_hit = 1.0 + 0.001 * k;
    const HitPlan cold = planner.aim(t_hit, p, v);
    const HitPlan warm = planner.aim(t_hit, p, v, 1.0, &memo);
    ASSERT_EQ(cold.reason, warm.reason) << k;
    EXPECT_EQ(cold.flight_time_s, warm.flight_time_s) << k;
    EXPECT_LT((cold.v_out_W - warm.v_out_W).norm(), 1e-5) << k;
    Eigen::Vector3d q = p, w = warm.v_out_W;
    fly(planner.flight(), q, w, warm.flight_time_s);
    EXPECT_LT((q - f.court.target_W).norm(), 1e-6) << k;
  }
  ASSERT_EQ(memo.v_out.size(), 12u);
}

// A re-plan keeps the committed flight time: keepFlightTime moves that aim of aimAll()'s list
// to the front and leaves the others in their (slowest racket first) order; a flight time no
// longer in the list changes nothing.
TEST(HitPlanner, KeepFlightTimeMovesTheCommittedAimToTheFront) {
  Fixture f;
  const HitPlanner planner = f.planner();
  const std::vector<HitPlan> all = planner.aimAll(1.0, {0.05, 0.0, -0.45}, {-0.3, 3.6, 0.4});
  ASSERT_GE(all.size(), 3u);
  for (std::size_t k = 0; k < all.size(); ++k) {
    std::vector<HitPlan> aims = all;
    ASSERT_TRUE(HitPlanner::keepFlightTime(aims, all[k].flight_time_s));
    ASSERT_EQ(aims.size(), all.size());
    EXPECT_EQ(aims.front().flight_time_s, all[k].flight_time_s);
    std::vector<double> rest, expected;
    for (std::size_t j = 1; j < aims.size(); ++j) rest.push_back(aims[j].flight_time_s);
    for (std::size_t j = 0; j < all.size(); ++j) {
      if (j != k) expected.push_back(all[j].flight_time_s);
    }
    EXPECT_EQ(rest, expected) << k;
  }
  std::vector<HitPlan> aims = all;
  EXPECT_FALSE(HitPlanner::keepFlightTime(aims, -1.0));
  for (std::size_t j = 0; j < all.size(); ++j) EXPECT_EQ(aims[j].flight_time_s, all[j].flight_time_s);
}

TEST(HitPlanner, RejectsABadFlightStep) {
  Fixture f;
  for (double step : {0.0, -0.01, 0.06}) {
    f.cfg.set_flight_step_s(step);
    try {
      f.planner();
      ADD_FAILURE() << step;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("flight_step_s"), std::string::npos) << e.what();
    }
  }
}

TEST(HitPlanner, UnreachableBallIsRefusedWithAReason) {
  Fixture f;
  const HitPlan h = f.planner().plan(1.0, {1.6, 0.0, -0.45}, {0.0, 3.6, 0.4}, f.rest);
  EXPECT_FALSE(h.ok);
  EXPECT_NE(h.reason.find("unreachable"), std::string::npos) << h.reason;
}

// The player's sequence of plans for one ball (the first with a clearance that asks for
// every extra seed, then the rest posture with joint 1 or 3 turned ±0.5 rad), made as the
// player makes them: the ball aimed once (aim), each seed's posture solved on that aim
// (reach) sharing one IK memo. Each plan is plan()'s without the memo, bit for bit,
// reachable or not.
TEST(HitPlanner, OneAimAndPlansSharingAnIkMemoAreTheSameBitForBit) {
  Fixture f;
  const HitPlanner planner = f.planner();
  // Any deterministic clearance; `wanted` above it everywhere makes plan try every seed.
  const HitPlanner::Clearance clearance = [](const Vector7d& q) { return std::cos(q[1] + q[3]); };
  int ok = 0, refused = 0;
  for (double x = -0.6; x <= 1.21; x += 0.6) {
    for (double z = -0.75; z <= -0.24; z += 0.25) {
      const Eigen::Vector3d p(x, 0.0, z), v(-0.3, 3.6, 0.4);
      kinematics::IkRunMemo memo;
      const HitPlan aimed = planner.aim(1.0, p, v);
      for (int attempt = 0; attempt < 5; ++attempt) {
        Vector7d seed = f.rest;
        if (attempt > 0) seed[attempt <= 2 ? 0 : 2] += attempt % 2 ? -0.5 : 0.5;
        const HitPlan a = attempt == 0 ? planner.plan(1.0, p, v, seed, 1.0, clearance, 2.0)
                                       : planner.plan(1.0, p, v, seed);
        HitPlan b = aimed;
        ASSERT_TRUE(b.reason.empty()) << b.reason;
        if (attempt == 0) {
          planner.reach(b, seed, clearance, 2.0, &memo);
        } else {
          planner.reach(b, seed, {}, 0.0, &memo);
        }
        EXPECT_EQ(a.ok, b.ok);
        EXPECT_EQ(a.reason, b.reason);
        EXPECT_EQ(std::memcmp(a.q_hit.data(), b.q_hit.data(), sizeof(double) * 7), 0);
        EXPECT_EQ(std::memcmp(a.qd_hit.data(), b.qd_hit.data(), sizeof(double) * 7), 0);
        EXPECT_EQ(std::memcmp(a.v_out_W.data(), b.v_out_W.data(), sizeof(double) * 3), 0);
        ++(a.ok ? ok : refused);
      }
      EXPECT_GT(memo.hits(), 0);
    }
  }
  EXPECT_GT(ok, 10);
  EXPECT_GT(refused, 10);
}

TEST(StrokeTrajectory, StagesJoinSmoothlyAndHitAsPlanned) {
  Fixture f;
  const HitPlanner planner = f.planner();
  const HitPlan h = planner.plan(1.0, {0.05, 0.0, -0.45}, {-0.3, 3.6, 0.4}, f.rest);
  ASSERT_TRUE(h.ok) << h.reason;
  std::string why;
  const auto s = planStroke(h, 0.2, f.rest, Vector7d::Zero(), Vector7d::Zero(), StageTimes{},
                            f.rest, planner.kinematics(), f.qd_max, 0.9, 0.05, &why);
  ASSERT_TRUE(s) << why;
  ASSERT_EQ(s->segments().size(), 4u);  // preparing, hitting, follow-through, return
  Vector7d q, qd, qdd, q2, qd2, qdd2;
  s->evaluate(h.t_hit_s, q, qd, qdd);
  EXPECT_LT((q - h.q_hit).norm(), 1e-12);
  EXPECT_LT((qd - h.qd_hit).norm(), 1e-9);
  // C² across every stage boundary: the left limit of segment i (1e-7 s before its end, where
  // it is still the polynomial) meets segment i + 1 at the boundary.
  const double dt = 1e-7;
  for (std::size_t i = 0; i + 1 < s->segments().size(); ++i) {
    const double t = s->segments()[i].endTime_s();
    s->segments()[i].evaluate(t - dt, q, qd, qdd);
    s->segments()[i + 1].evaluate(t, q2, qd2, qdd2);
    EXPECT_LT((q - q2).norm(), 1e2 * dt) << i;
    EXPECT_LT((qd - qd2).norm(), 1e3 * dt) << i;
    EXPECT_LT((qdd - qdd2).norm(), 1e5 * dt) << i;
  }
  s->evaluate(s->endTime_s() + 1.0, q, qd, qdd);
  EXPECT_LT((q - f.rest).norm(), 1e-12);
  EXPECT_EQ(qd.norm(), 0.0);
  // Too late to swing: refused.
  EXPECT_FALSE(planStroke(h, 0.95, f.rest, Vector7d::Zero(), Vector7d::Zero(), StageTimes{}, f.rest,
                          planner.kinematics(), f.qd_max, 0.9, 0.05, &why));
  EXPECT_NE(why.find("too late"), std::string::npos);
}

}  // namespace
}  // namespace ttsim::player
