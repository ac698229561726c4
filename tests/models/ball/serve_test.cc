// Serve models: 10,000 seeded serves per paper setting, flown forward by the CVODE ball,
// arrive at the virtual hitting plane with Table 1's velocity ranges (within 5 %).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "models/ball/serve.h"

namespace ttsim::ball {
namespace {

struct Range {
  double lo = 1e9, hi = -1e9;
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

struct ModeCase {
  ServeMode mode;
  bool drag;          // the paper's simulation study had no air drag
  double distance_m;  // table 30 cm from the robot in simulation, 80 cm on the real setup
};

class ServeTable1 : public ::testing::TestWithParam<ModeCase> {};

TEST_P(ServeTable1, TenThousandServesReproduceTable1VelocityRanges) {
  const ModeCase mc = GetParam();
  proto::BallModelConfig bc;
  bc.mutable_flight()->set_drag_enabled(mc.drag);
  bc.mutable_flight()->set_magnus_enabled(mc.drag);
  bc.mutable_table()->set_distance_m(mc.distance_m);
  // Speed: 10,000 flights per setting. The FCL audit is exercised by the contact tests.
  bc.mutable_flight()->set_rel_tol(1e-8);
  bc.mutable_flight()->set_abs_tol(1e-8);
  bc.mutable_contact()->set_ccd_audit(false);
  BallModel ball(bc);
  const proto::ServeConfig sc = paperServeConfig(mc.mode, ball.table());
  RngStream rng(2013, "serve_test", sc.name(), 0);
  Range vx, vy, vz, speed;
  std::uint64_t attempts = 0;
  const int n = std::getenv("TTSIM_SERVE_N") ? std::atoi(std::getenv("TTSIM_SERVE_N")) : 10000;
  double worst_target = 0.0;
  for (int i = 0; i < n; ++i) {
    const Serve s = sampleServe(sc, ball.params(), ball.table(), rng);
    attempts += s.attempts;
    const PlaneCrossing pc = flyToHittingPlane(ball, s, 0.0, sc.hit_plane_y_m());
    ASSERT_TRUE(pc.reached) << sc.name() << " serve " << i;
    ASSERT_EQ(ball.contacts().size(), 1u);
    const Eigen::Vector3d b = ball.contacts()[0].p_W;
    ASSERT_LE(std::abs(b.x() - sc.area_center_x_m()), 0.5 * sc.area_width_x_m() + 1e-3);
    ASSERT_LE(std::abs(b.y() - sc.area_center_y_m()), 0.5 * sc.area_depth_y_m() + 1e-3);
    const Eigen::Vector3d v = pc.state.v_W;
    worst_target = std::max(worst_target, (v - s.v_hit_W).cwiseAbs().maxCoeff());
    vx.add(v.x());
    vy.add(v.y());
    vz.add(v.z());
    speed.add(v.norm());
  }
  std::printf("[ %-20s ] vx %.2f..%.2f  vy %.2f..%.2f  vz %.2f..%.2f  vmax %.2f (max |v| %.2f)  (%.2f draws/serve, "
              "RK4-vs-CVODE %.1e m/s)\n",
              sc.name().c_str(), vx.lo, vx.hi, vy.lo, vy.hi, vz.lo, vz.hi,
              std::sqrt(std::pow(std::max(-vx.lo, vx.hi), 2) + std::pow(std::max(-vy.lo, vy.hi), 2) +
                        std::pow(std::max(-vz.lo, vz.hi), 2)),
              speed.hi,
              static_cast<double>(attempts) / n, worst_target);
  auto expectRange = [&](const Range& got, double lo, double hi, const char* what) {
    const double tol = 0.05 * (hi - lo);
    EXPECT_NEAR(got.lo, lo, tol) << sc.name() << " " << what;
    EXPECT_NEAR(got.hi, hi, tol) << sc.name() << " " << what;
  };
  expectRange(vx, sc.vx_min_mps(), sc.vx_max_mps(), "vx");
  expectRange(vy, sc.vy_min_mps(), sc.vy_max_mps(), "vy");
  expectRange(vz, sc.vz_min_mps(), sc.vz_max_mps(), "vz");
  // Table 1's v_max is the norm of the per-axis extreme magnitudes (4.64 = |(0.92, 4.03,
  // 2.11)|, and likewise for every row), so it is compared the same way.
  const double v_max = std::sqrt(std::pow(std::max(-vx.lo, vx.hi), 2) + std::pow(std::max(-vy.lo, vy.hi), 2) +
                                 std::pow(std::max(-vz.lo, vz.hi), 2));
  EXPECT_NEAR(v_max, sc.v_max_mps(), 0.05 * sc.v_max_mps()) << sc.name();
  // The forward CVODE flight lands where the backward RK4 (1 ms) solve aimed.
  EXPECT_LT(worst_target, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(PaperSettings, ServeTable1,
                         ::testing::Values(ModeCase{ServeMode::kSimulation, false, 0.3},
                                           ModeCase{ServeMode::kOscillatingLauncher, true, 0.8},
                                           ModeCase{ServeMode::kFixedLauncher, true, 0.8},
                                           ModeCase{ServeMode::kHumanOpponent, true, 0.8}));

// Same stream, same serve; different trial, different serve.
TEST(Serve, SeededAndReproducible) {
  BallModel ball(proto::BallModelConfig{});
  const proto::ServeConfig sc = paperServeConfig(ServeMode::kHumanOpponent, ball.table());
  RngStream a(5, "launcher", "serve", 3), b(5, "launcher", "serve", 3), c(5, "launcher", "serve", 4);
  const Serve sa = sampleServe(sc, ball.params(), ball.table(), a);
  const Serve sb = sampleServe(sc, ball.params(), ball.table(), b);
  const Serve s_c = sampleServe(sc, ball.params(), ball.table(), c);
  EXPECT_EQ(sa.p_W, sb.p_W);
  EXPECT_EQ(sa.v_W, sb.v_W);
  EXPECT_NE(sa.v_W, s_c.v_W);
}

// Spin is optional: a topspin/sidespin serve is solved through the spin-dependent bounce
// and Magnus force and still arrives with the intended velocity.
TEST(Serve, SpinningServesArriveAsIntended) {
  BallModel ball(proto::BallModelConfig{});
  proto::ServeConfig sc = paperServeConfig(ServeMode::kHumanOpponent, ball.table());
  sc.set_spin_max_radps(150.0);
  RngStream rng(9, "launcher", "spin", 0);
  for (int i = 0; i < 200; ++i) {
    const Serve s = sampleServe(sc, ball.params(), ball.table(), rng);
    const PlaneCrossing pc = flyToHittingPlane(ball, s, 0.0, sc.hit_plane_y_m());
    ASSERT_TRUE(pc.reached) << i;
    EXPECT_LT((pc.state.v_W - s.v_hit_W).norm(), 1e-5) << i;
  }
}

TEST(Serve, RejectsAnAreaOffTheCourt) {
  BallModel ball(proto::BallModelConfig{});
  proto::ServeConfig sc = paperServeConfig(ServeMode::kSimulation, ball.table());
  sc.set_area_center_x_m(1.0);
  RngStream rng(1, "launcher", "serve", 0);
  EXPECT_THROW(sampleServe(sc, ball.params(), ball.table(), rng), std::invalid_argument);
}

}  // namespace
}  // namespace ttsim::ball
