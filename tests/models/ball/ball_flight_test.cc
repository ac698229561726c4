// Flight: CVODE against the analytic parabola, ITTF geometry in the paper's frame.
#include <gtest/gtest.h>

#include <cmath>

#include "models/ball/ball_model.h"
#include "tests/models/ball/ball_test_util.h"

namespace ttsim::ball {
namespace {

using testing::dragFreeConfig;

// Drag-free flight is p(t) = p0 + v0 t + ½ g t²; CVODE (Adams) must match it to 1e-9 m,
// sampled by interpolation at 1 ms over a 0.8 s flight that meets no surface.
TEST(BallFlight, DragFreeFlightEqualsAnalyticParabola) {
  BallModel ball(dragFreeConfig());
  const Eigen::Vector3d p0(0.5, -3.5, 1.0), v0(-0.3, 1.5, 2.0);
  const double t0 = 0.25;
  ball.launch(t0, p0, v0);
  const double g = ball.params().g_mps2;
  double worst_p = 0.0, worst_v = 0.0;
  for (int k = 1; k <= 800; ++k) {
    const double t = t0 + 1e-3 * k;
    ASSERT_FALSE(ball.advanceToSeconds(t).state_event);
    const BallState s = ball.stateAt(t);
    const double dt = t - t0;
    const Eigen::Vector3d p = p0 + v0 * dt + 0.5 * dt * dt * Eigen::Vector3d(0, 0, -g);
    const Eigen::Vector3d v = v0 + dt * Eigen::Vector3d(0, 0, -g);
    worst_p = std::max(worst_p, (s.p_W - p).cwiseAbs().maxCoeff());
    worst_v = std::max(worst_v, (s.v_W - v).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_v, 1e-9);
}

// With drag the ball is slower than the vacuum parabola, and the speed follows the exact
// vertical-fall solution v(t) = sqrt(g/k) tanh(sqrt(g k) t) for a ball released at rest.
TEST(BallFlight, QuadraticDragMatchesTerminalVelocitySolution) {
  proto::BallModelConfig c;
  c.mutable_flight()->set_magnus_enabled(false);
  c.mutable_table()->set_base_height_m(100.0);  // a long fall, far from the table
  BallModel ball(c);
  const Eigen::Vector3d p0(3.0, 3.0, 0.0);      // beside the table
  ball.launch(0.0, p0, Eigen::Vector3d::Zero());
  const double g = ball.params().g_mps2, k = ball.params().drag_k;
  for (double t : {0.1, 0.5, 1.0, 2.0}) {
    ASSERT_FALSE(ball.advanceToSeconds(t).state_event);
    const BallState s = ball.stateAt(t);
    const double v_exact = std::sqrt(g / k) * std::tanh(std::sqrt(g * k) * t);
    const double z_exact = -std::log(std::cosh(std::sqrt(g * k) * t)) / k;
    EXPECT_NEAR(-s.v_W.z(), v_exact, 1e-8) << t;
    EXPECT_NEAR(s.p_W.z(), z_exact, 1e-8) << t;
  }
}

// The Magnus acceleration k_l (ω × v): topspin about -x on a ball moving along +y curves
// it down; in the absence of gravity and drag the path is a circle of radius v/(k_l |ω|).
TEST(BallFlight, MagnusForceTurnsTheVelocityAtTheExactRate) {
  proto::BallModelConfig c;
  c.mutable_flight()->set_drag_enabled(false);
  c.mutable_flight()->set_gravity_mps2(1e-9);
  c.mutable_table()->set_base_height_m(100.0);
  BallModel ball(c);
  const double w = 300.0, v = 5.0, kl = ball.params().magnus_k;
  ball.launch(0.0, Eigen::Vector3d(5.0, 0.0, 0.0), Eigen::Vector3d(0, v, 0),
              Eigen::Vector3d(-w, 0, 0));
  const double t = 0.4;
  ASSERT_FALSE(ball.advanceToSeconds(t).state_event);
  const BallState s = ball.stateAt(t);
  const double omega = kl * w;   // turn rate of the velocity vector [rad/s]
  EXPECT_NEAR(s.v_W.y(), v * std::cos(omega * t), 1e-7);
  EXPECT_NEAR(s.v_W.z(), -v * std::sin(omega * t), 1e-7);
  EXPECT_NEAR(s.v_W.norm(), v, 1e-9);
}

// ITTF table in the paper's frame: base 1.67 m above the floor, near edge `distance` in
// front of the base along -y.
TEST(TableGeometry, IttfTablePlacedRelativeToTheRobotBase) {
  for (double distance : {0.3, 0.8}) {
    proto::TableGeometryConfig c;
    c.set_distance_m(distance);
    const TableGeometry g = TableGeometry::fromConfig(c);
    EXPECT_DOUBLE_EQ(g.z_floor_m, -1.67);
    EXPECT_NEAR(g.z_top_m, -1.67 + 0.76, 1e-15);
    EXPECT_DOUBLE_EQ(g.y_near_m, -distance);
    EXPECT_DOUBLE_EQ(g.y_far_m, -distance - 2.74);
    EXPECT_DOUBLE_EQ(g.y_net_m, -distance - 1.37);
    EXPECT_DOUBLE_EQ(g.robot_half.hi.x() - g.robot_half.lo.x(), 1.525);
    EXPECT_NEAR(g.net.hi.z() - g.z_top_m, 0.1525, 1e-15);
    EXPECT_NEAR(g.net.hi.x(), 1.525 / 2 + 0.1525, 1e-15);
    EXPECT_TRUE(g.onRobotCourt(0.0, -distance - 0.1));
    EXPECT_FALSE(g.onRobotCourt(0.0, -distance + 0.01));
    EXPECT_TRUE(g.onOpponentCourt(0.7, -distance - 2.7));
    EXPECT_FALSE(g.onOpponentCourt(0.77, -distance - 2.7));
  }
  proto::TableGeometryConfig bad;
  bad.set_width_m(-1.0);
  try {
    TableGeometry::fromConfig(bad);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("width_m"), std::string::npos);
  }
}

}  // namespace
}  // namespace ttsim::ball

namespace ttsim::ball {
namespace {

// Numeric trouble inside a step never throws: a ball launched at an absurd speed overflows
// the drag term, CVODE fails, and the model records the warning and freezes the ball (the
// defined recovery), quietly.
TEST(BallFlight, IntegratorFailureIsRecordedAndRecovered) {
  BallModel ball(proto::BallModelConfig{});
  ball.launch(0.0, Eigen::Vector3d(0.0, -1.0, 0.0), Eigen::Vector3d(1e160, 0.0, 0.0));
  Advance a;
  EXPECT_NO_THROW(a = ball.advanceToSeconds(1.0));
  EXPECT_FALSE(a.state_event);
  EXPECT_EQ(ball.warningCount(BallWarning::kIntegratorFailure), 1u);
  EXPECT_FALSE(ball.inFlight());
  EXPECT_TRUE(ball.stateAt(1.0).p_W.allFinite());
}

}  // namespace
}  // namespace ttsim::ball

namespace ttsim::ball {
namespace {

TEST(TableGeometry, ScenarioWorldMapsOntoTheBallConfig) {
  proto::World w;
  w.set_base_height_m(1.7);
  w.mutable_table()->set_distance_m(0.8);
  w.mutable_ball()->set_table_restitution(0.88);
  const proto::BallModelConfig c = ballConfigFromWorld(w);
  BallModel ball(c);
  EXPECT_DOUBLE_EQ(ball.table().y_near_m, -0.8);
  EXPECT_DOUBLE_EQ(ball.table().z_floor_m, -1.7);
  EXPECT_DOUBLE_EQ(ball.params().table.restitution, 0.88);
  EXPECT_DOUBLE_EQ(ball.params().radius_m, 0.02);   // unset in the world: default
}

}  // namespace
}  // namespace ttsim::ball
