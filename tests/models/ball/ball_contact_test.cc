// Contacts: table (ITTF bounce, localisation, energy, slide/roll), net, floor, rest.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/rng.h"
#include "models/ball/ball_model.h"
#include "tests/models/ball/ball_test_util.h"

namespace ttsim::ball {
namespace {

using testing::dragFreeConfig;

// Apex height of the ball's bottom above the table after the first bounce, sampled at
// 0.05 ms (the height error of sampling at the apex is ½ g dt² ≈ 1e-8 m).
double reboundHeight(BallModel& ball, double t_bounce) {
  double best = -1.0;
  for (int k = 1; k < 20000; ++k) {
    const double t = t_bounce + 5e-5 * k;
    if (ball.advanceToSeconds(t).state_event) break;
    const BallState s = ball.stateAt(t);
    best = std::max(best, s.p_W.z() - ball.params().radius_m - ball.table().z_top_m);
    if (s.v_W.z() < 0.0) break;
  }
  return best;
}

// ITTF 2.1.3: dropped from 30 cm the ball bounces to about 23 cm. Default coefficients
// (drag on, restitution derived from the rule in air).
TEST(TableContact, DropFromThirtyCentimetresReboundsToTwentyThree) {
  BallModel ball(proto::BallModelConfig{});
  const double r = ball.params().radius_m;
  ball.launch(0.0, Eigen::Vector3d(0.2, -1.0, ball.table().z_top_m + r + 0.30),
              Eigen::Vector3d::Zero());
  Advance a;
  ASSERT_TRUE(testing::runToContact(ball, 2.0, &a));
  ASSERT_EQ(ball.contacts().back().surface, proto::TABLE_ROBOT_SIDE);
  const double h = reboundHeight(ball, a.t_event_s);
  EXPECT_NEAR(h, 0.23, 0.01);
  // Without drag the ITTF-derived restitution is sqrt(23/30): the same 23 cm.
  BallModel vacuum(dragFreeConfig());
  vacuum.launch(0.0, Eigen::Vector3d(0.2, -1.0, vacuum.table().z_top_m + r + 0.30),
                Eigen::Vector3d::Zero());
  ASSERT_TRUE(testing::runToContact(vacuum, 2.0, &a));
  EXPECT_NEAR(reboundHeight(vacuum, a.t_event_s), 0.23, 1e-6);
}

// Drag-free bounce times are known in closed form: t1 = sqrt(2h/g), then each flight lasts
// 2 e v / g. The root finder must localise them to 1e-9 s, and the contact must be snapped
// exactly onto the table.
TEST(TableContact, BounceTimesLocalisedToOneNanosecond) {
  BallModel ball(dragFreeConfig());
  const double r = ball.params().radius_m, g = ball.params().g_mps2;
  const double e = ball.params().table.restitution, h = 0.5;
  const double z_contact = ball.table().z_top_m + r;
  ball.launch(0.0, Eigen::Vector3d(0.0, -1.0, z_contact + h), Eigen::Vector3d::Zero());
  double t_exact = std::sqrt(2.0 * h / g);
  double v = std::sqrt(2.0 * g * h);
  for (int bounce = 0; bounce < 5; ++bounce) {
    Advance a;
    ASSERT_TRUE(testing::runToContact(ball, 10.0, &a)) << bounce;
    EXPECT_NEAR(a.t_event_s, t_exact, 1e-9) << bounce;
    const ContactRecord& c = ball.contacts().back();
    EXPECT_EQ(c.p_W.z(), z_contact);
    EXPECT_NEAR(c.v_in_W.z(), -v, 1e-9);
    EXPECT_NEAR(c.v_out_W.z(), e * v, 1e-9);
    v *= e;
    t_exact += 2.0 * v / g;
  }
}

// No table bounce adds kinetic energy (translation + rotation), for random incoming
// velocities and spins, in the model and in the law itself.
TEST(TableContact, NoBounceAddsEnergy) {
  BallModel ball(proto::BallModelConfig{});
  const ImpactLaw& law = ball.params().table;
  RngStream rng(7, "ball_contact_test", "energy", 0);
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d v(rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(-8, -0.01));
    const Eigen::Vector3d w(rng.uniform(-900, 900), rng.uniform(-900, 900), rng.uniform(-900, 900));
    const ImpactResult out = applyImpact(v, w, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero(), law);
    ASSERT_TRUE(out.applied);
    const double e_in = specificKineticEnergy(v, w, law);
    const double e_out = specificKineticEnergy(out.v_W, out.w_W, law);
    ASSERT_LE(e_out, e_in * (1.0 + 1e-14)) << i;
  }
  // Through the model: a spinning serve bouncing along the table.
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d p(rng.uniform(-0.5, 0.5), -2.5, ball.table().z_top_m + 0.3);
    const Eigen::Vector3d v(rng.uniform(-1, 1), rng.uniform(2, 5), rng.uniform(-2, 1));
    const Eigen::Vector3d w(rng.uniform(-600, 600), rng.uniform(-600, 600), rng.uniform(-300, 300));
    ball.launch(0.0, p, v, w);
    for (int k = 0; k < 6 && ball.inFlight(); ++k) ball.advanceToSeconds(3.0);
    for (const ContactRecord& c : ball.contacts()) {
      if (c.surface != proto::TABLE_ROBOT_SIDE && c.surface != proto::TABLE_OPPONENT_SIDE) continue;
      EXPECT_LE(specificKineticEnergy(c.v_out_W, c.w_out_W, law),
                specificKineticEnergy(c.v_in_W, c.w_in_W, law) * (1.0 + 1e-14));
    }
  }
}

// Slide/roll: with little friction the slip drops by exactly μ(1+e)|v_n|·(1 + 1/κ); with a
// lot the contact point leaves rolling (zero slip); topspin is partly turned into forward
// speed.
TEST(TableContact, SlideAndRollWithSpin) {
  ImpactLaw law{0.9, 0.1, 0.02, 2.0 / 3.0};
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  auto slip = [&](const Eigen::Vector3d& v, const Eigen::Vector3d& w) {
    Eigen::Vector3d u = v + w.cross(-law.radius_m * n);
    u.z() = 0.0;
    return u;
  };
  // ω_x = -50 is topspin for motion along +y, but below rolling (-v/r = -150): the contact
  // point still slips forwards, slip (0, 3 - 1, 0).
  const Eigen::Vector3d v(0.0, 3.0, -2.0), w(-50.0, 0.0, 0.0);
  const ImpactResult s = applyImpact(v, w, n, Eigen::Vector3d::Zero(), law);
  const double expected = slip(v, w).norm() - law.friction * (1.0 + 0.9) * 2.0 * 2.5;
  EXPECT_NEAR(slip(s.v_W, s.w_W).norm(), expected, 1e-12);
  law.friction = 5.0;
  const ImpactResult roll = applyImpact(v, w, n, Eigen::Vector3d::Zero(), law);
  EXPECT_LT(slip(roll.v_W, roll.w_W).norm(), 1e-12);
  EXPECT_NEAR(roll.v_W.z(), 1.8, 1e-12);
  // Friction against the forward slip slows the ball.
  EXPECT_LT(roll.v_W.y(), v.y());
  // Frictionless: spin unchanged, tangential velocity unchanged.
  law.friction = 0.0;
  const ImpactResult smooth = applyImpact(v, w, n, Eigen::Vector3d::Zero(), law);
  EXPECT_EQ(smooth.w_W, w);
  EXPECT_EQ(smooth.v_W.y(), v.y());
}

TEST(TableContact, IttfRestitutionFormula) {
  EXPECT_DOUBLE_EQ(ittfTableRestitution(0.0), std::sqrt(0.23 / 0.30));
  EXPECT_NEAR(ittfTableRestitution(0.1414), 0.90897, 1e-5);
  EXPECT_THROW(ittfTableRestitution(-1.0), std::invalid_argument);
}

// The net: a ball driven into it at mid height bounces back with 5 % of its normal speed
// and is placed one radius off the net's face.
TEST(NetContact, BallIntoTheNetBouncesBackWeakly) {
  BallModel ball(dragFreeConfig());
  const TableGeometry& t = ball.table();
  const double r = ball.params().radius_m;
  ball.launch(0.0, Eigen::Vector3d(0.3, t.y_net_m - 0.5, t.z_top_m + 0.08),
              Eigen::Vector3d(0.0, 5.0, 0.0));
  Advance a;
  ASSERT_TRUE(testing::runToContact(ball, 1.0, &a));
  const ContactRecord& c = ball.contacts().back();
  ASSERT_EQ(c.surface, proto::NET);
  EXPECT_NEAR(c.p_W.y(), t.net.lo.y() - r, 1e-15);
  EXPECT_NEAR(c.v_out_W.y(), -0.05 * c.v_in_W.y(), 1e-12);
  // Over the overhang (beyond the sideline) the ball still meets the net...
  ball.launch(0.0, Eigen::Vector3d(0.76 + 0.1, t.y_net_m - 0.5, t.z_top_m + 0.08),
              Eigen::Vector3d(0.0, 5.0, 0.0));
  ASSERT_TRUE(testing::runToContact(ball, 1.0, &a));
  EXPECT_EQ(ball.contacts().back().surface, proto::NET);
  // ...and 1 mm above the tape it passes and lands on the robot's court. Launched 0.5 m
  // before the net at 5 m/s with v_z = g·0.05 s, it is back at its launch height at the net.
  ball.launch(0.0, Eigen::Vector3d(0.0, t.y_net_m - 0.5, t.net.hi.z() + r + 1e-3),
              Eigen::Vector3d(0.0, 5.0, 0.05 * ball.params().g_mps2));
  ASSERT_TRUE(testing::runToContact(ball, 1.0, &a));
  EXPECT_EQ(ball.contacts().back().surface, proto::TABLE_ROBOT_SIDE);
}

// Off the table the ball falls to the floor and stops there (floor restitution 0).
TEST(FloorContact, BallComesToRestOnTheFloor) {
  BallModel ball(proto::BallModelConfig{});
  const double r = ball.params().radius_m;
  ball.launch(0.0, Eigen::Vector3d(1.5, -1.0, 0.0), Eigen::Vector3d(1.0, 0.0, 0.0));
  Advance a;
  ASSERT_TRUE(testing::runToContact(ball, 5.0, &a));
  const ContactRecord& c = ball.contacts().back();
  EXPECT_EQ(c.surface, proto::FLOOR);
  EXPECT_TRUE(c.at_rest);
  EXPECT_FALSE(ball.inFlight());
  EXPECT_EQ(ball.stateAt(4.0).p_W.z(), ball.table().z_floor_m + r);
  EXPECT_FALSE(ball.advanceToSeconds(10.0).state_event);
}

// A ball bouncing on the table loses height geometrically until the rest threshold stops
// it: finitely many events (no Zeno), ending at rest on the table.
TEST(TableContact, BouncingBallComesToRest) {
  BallModel ball(proto::BallModelConfig{});
  ball.launch(0.0, Eigen::Vector3d(0.0, -1.0, ball.table().z_top_m + 0.5), Eigen::Vector3d::Zero());
  int events = 0;
  while (ball.inFlight() && events < 1000) {
    if (ball.advanceToSeconds(100.0).state_event) ++events;
  }
  EXPECT_LT(events, 100);
  EXPECT_TRUE(ball.contacts().back().at_rest);
  EXPECT_EQ(ball.contacts().back().surface, proto::TABLE_ROBOT_SIDE);
}

}  // namespace
}  // namespace ttsim::ball
