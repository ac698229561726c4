// The EKF and the hitting-point predictor against simulated serves seen by the default
// camera model.
#include <gtest/gtest.h>

#include <stdexcept>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "models/ball/camera.h"
#include "models/ball/serve.h"
#include "plugins/estimation/ball_ekf.h"

namespace ttsim::estimation {
namespace {

using ball::BallModel;

// The estimator's knowledge of the table, from the scenario (not from the ball model).
proto::BallEstimatorConfig estimatorFor(const ball::TableGeometry& t, double hit_plane_y) {
  proto::BallEstimatorConfig c;
  c.set_table_z_top_m(t.z_top_m);
  c.set_table_y_near_m(t.y_near_m);
  c.set_table_y_far_m(t.y_far_m);
  c.set_table_half_width_m(0.5 * t.width_m);
  c.set_hit_plane_y_m(hit_plane_y);
  return c;
}

// A drag-and-gravity flight seen without noise is tracked and predicted to millimetres by the
// filter's own model (same equations), and the predictor's crossing satisfies p_y = plane.
TEST(BallEkf, NoiseFreeFramesOfItsOwnModelArePredictedToMillimetres) {
  proto::BallEstimatorConfig c;
  c.set_hit_plane_y_m(-0.2);
  BallDynamics dyn(c);
  Vector6d x;
  x << 0.1, -3.2, -0.6, -0.3, 4.5, 1.0;
  BallEkf ekf(c);
  for (int k = 0; k < 20; ++k) {
    const double t = k / 60.0;
    const Vector6d s = dyn.propagate(x, t);
    proto::CameraFrame f;
    f.set_valid(true);
    f.set_t_s(t);
    f.set_px(s[0]);
    f.set_py(s[1]);
    f.set_pz(s[2]);
    ekf.update(f);
  }
  ASSERT_TRUE(ekf.estimate().valid);
  Vector6d truth = x;
  double t_hit = 0.0;
  ASSERT_TRUE(dyn.propagateToPlane(truth, -0.2, 2.0, t_hit));
  const HitPrediction h = predictHit(ekf.dynamics(), ekf.estimate());
  ASSERT_TRUE(h.valid);
  EXPECT_NEAR(h.p_W.y(), -0.2, 1e-9);
  EXPECT_LT((h.p_W - truth.head<3>()).norm(), 2e-3);   // the gravity-only prior's bias, filtered
  EXPECT_NEAR(h.t_s, t_hit, 2e-3);
  EXPECT_GT(h.cov(6, 6), 0.0);
}

// Outliers are gated; a gap starts a new ball.
// Without drag the predictor flies in closed form; the RK4 steps (a drag of 1e-14 1/m takes
// that path and changes a 1 s flight by far less than a nanometre) must agree with it: through
// the bounce, past the table's end without one, and not at all when the ball flies away.
// The predictor's coarse step (predict_step_s, 20 ms) against a 0.5 ms integration of the
// same model, through the table bounce: the crossing agrees to well under a micrometre and a
// microsecond, so the step costs nothing the cameras could see.
TEST(BallDynamics, CoarsePredictorStepAgreesWithAFineOneThroughTheBounce) {
  proto::BallEstimatorConfig coarse_c, fine_c;
  fine_c.set_predict_step_s(0.0005);
  ASSERT_EQ(coarse_c.predict_step_s(), 0.02);
  const BallDynamics coarse(coarse_c), fine(fine_c);
  int bounced = 0;
  for (double vz : {-1.5, 0.0, 1.0}) {
    for (double vy : {3.0, 4.5}) {
      Vector6d x0;
      x0 << 0.1, -3.2, -0.6, -0.3, vy, vz;
      Vector6d a = x0, b = x0;
      double ta = 0, tb = 0;
      ASSERT_TRUE(coarse.propagateToPlane(a, -0.2, 2.0, ta)) << vy << " " << vz;
      ASSERT_TRUE(fine.propagateToPlane(b, -0.2, 2.0, tb)) << vy << " " << vz;
      EXPECT_LT((a - b).head<3>().norm(), 1e-6) << vy << " " << vz;
      EXPECT_LT((a - b).tail<3>().norm(), 1e-5) << vy << " " << vz;
      EXPECT_NEAR(ta, tb, 1e-6) << vy << " " << vz;
      bounced += a[5] > x0[5] - 9.81 * ta + 1.0;   // v_z well above the bounce-free value
    }
  }
  EXPECT_GT(bounced, 0);
  proto::BallEstimatorConfig bad;
  bad.set_predict_step_s(0.0);
  EXPECT_THROW(BallEkf{bad}, std::invalid_argument);
}

TEST(BallDynamics, DragFreeClosedFormAgreesWithTheIntegrator) {
  proto::BallEstimatorConfig c;
  c.set_table_z_top_m(-0.91);
  c.set_table_y_near_m(-0.3);
  c.set_table_y_far_m(-3.04);
  c.set_table_half_width_m(0.7625);
  c.set_drag_k_per_m(0.0);
  const BallDynamics closed(c);
  c.set_drag_k_per_m(1e-14);
  const BallDynamics integrated(c);
  struct Case {
    Vector6d x;
    bool reaches;
  };
  std::vector<Case> cases;
  Vector6d x;
  x << 0.1, -3.2, -0.6, -0.3, 4.5, 1.0;          // bounces on the robot's half
  cases.push_back({x, true});
  x << -0.2, -2.9, -0.5, 0.25, 5.5, 0.4;         // a faster one, bouncing farther
  cases.push_back({x, true});
  x << 0.0, -1.0, -0.3, 0.0, 6.0, 1.5;           // reaches the plane before the table
  cases.push_back({x, true});
  x << 1.2, -2.5, -0.6, 0.3, 3.0, 0.5;           // beside the table: no bounce, falls
  cases.push_back({x, false});
  x << 0.0, -2.0, -0.6, 0.0, -3.0, 0.5;          // flies away from the plane
  cases.push_back({x, false});
  for (const Case& k : cases) {
    Vector6d a = k.x, b = k.x;
    double ta = 0.0, tb = 0.0;
    const bool ra = closed.propagateToPlane(a, -0.2, 2.0, ta);
    const bool rb = integrated.propagateToPlane(b, -0.2, 2.0, tb);
    ASSERT_EQ(ra, k.reaches) << k.x.transpose();
    ASSERT_EQ(rb, k.reaches) << k.x.transpose();
    if (!k.reaches) continue;
    EXPECT_NEAR(a[1], -0.2, 1e-12);
    EXPECT_LT((a - b).norm(), 1e-6) << k.x.transpose() << "\n" << a.transpose() << "\n" << b.transpose();
    EXPECT_NEAR(ta, tb, 1e-7);
  }
}

TEST(BallEkf, GatesOutliersAndResetsOnANewBall) {
  proto::BallEstimatorConfig c;
  BallDynamics dyn(c);
  BallEkf ekf(c);
  Vector6d x;
  x << 0.0, -3.0, -0.5, 0.0, 4.0, 0.5;
  auto frame = [&](double t, const Eigen::Vector3d& offset) {
    const Vector6d s = dyn.propagate(x, t);
    proto::CameraFrame f;
    f.set_valid(true);
    f.set_t_s(t);
    f.set_px(s[0] + offset.x());
    f.set_py(s[1] + offset.y());
    f.set_pz(s[2] + offset.z());
    return f;
  };
  for (int k = 0; k < 10; ++k) ekf.update(frame(k / 60.0, Eigen::Vector3d::Zero()));
  EXPECT_EQ(ekf.update(frame(10 / 60.0, Eigen::Vector3d(0.0, 0.0, 0.3))), BallEkf::Result::kRejected);
  EXPECT_EQ(ekf.update(frame(11 / 60.0, Eigen::Vector3d::Zero())), BallEkf::Result::kAccepted);
  EXPECT_EQ(ekf.rejected(), 1u);
  // 0.5 s without frames: the next one starts a new ball.
  EXPECT_EQ(ekf.update(frame(1.2, Eigen::Vector3d::Zero())), BallEkf::Result::kReset);
  EXPECT_FALSE(ekf.estimate().valid);
  EXPECT_EQ(ekf.resets(), 1u);
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1))];
}

// 1,000 human-opponent serves (drag and Magnus in the truth; the estimator neglects spin and
// has its own restitution), default cameras (60 Hz, 15 ms latency, noise, dropouts and
// outliers). At 300 ms and 100 ms before the true crossing of the hitting plane the filter
// has used every frame delivered by then, and the predicted hitting point and time are
// compared with the truth. Bounds: to be hit by a 16 cm racket the hitting point must be
// known to within its radius (8 cm) and the time to within 8 cm / 4 m/s = 20 ms.
TEST(HitPrediction, ErrorOverOneThousandServesWithTheDefaultCameras) {
  proto::BallModelConfig bc;
  bc.mutable_table()->set_distance_m(0.8);
  bc.mutable_contact()->set_ccd_audit(false);
  BallModel truth(bc);
  const ball::TableGeometry& table = truth.table();
  const proto::ServeConfig sc = ball::paperServeConfig(ball::ServeMode::kHumanOpponent, table);
  const ball::CameraRig rig(ball::CameraRig::defaultConfig(table));
  const proto::BallEstimatorConfig ec = estimatorFor(table, sc.hit_plane_y_m());
  RngStream serve_rng(42, "launcher", "serve", 0);
  RngStream pixel_rng(42, "cameras", "pixels", 0);
  const double period = 1.0 / rig.config().rate_hz();
  const double offset = rig.config().exposure_offset_s(), latency = rig.config().latency_s();
  std::vector<double> pos300, time300, pos100, time100, sig100;
  int unpredicted300 = 0, unpredicted100 = 0;
  for (int i = 0; i < 1000; ++i) {
    const ball::Serve s = ball::sampleServe(sc, truth.params(), table, serve_rng);
    const ball::PlaneCrossing hit = ball::flyToHittingPlane(truth, s, 0.0, sc.hit_plane_y_m());
    ASSERT_TRUE(hit.reached);
    // Second flight of the same serve, sampled by the cameras (bit-identical physics).
    truth.launch(0.0, s.p_W, s.v_W, s.w_W);
    BallEkf ekf(ec);
    std::vector<proto::CameraFrame> frames;
    for (int k = 0;; ++k) {
      const double t = k * period + offset;
      if (t > hit.t_s) break;
      while (truth.advanceToSeconds(t).state_event) {
      }
      const Eigen::Vector3d p = truth.stateAt(t).p_W;
      for (int pair = 0; pair < 2; ++pair) frames.push_back(rig.observe(pair, p, t, k, pixel_rng));
    }
    std::size_t next = 0;
    for (double lead : {0.3, 0.1}) {
      const double t_query = hit.t_s - lead;
      while (next < frames.size() && frames[next].t_s() + latency <= t_query) ekf.update(frames[next++]);
      const HitPrediction h = predictHit(ekf.dynamics(), ekf.estimate());
      if (!h.valid) {
        (lead > 0.2 ? unpredicted300 : unpredicted100)++;
        continue;
      }
      const double ep = (h.p_W - hit.state.p_W).norm(), et = std::abs(h.t_s - hit.t_s);
      (lead > 0.2 ? pos300 : pos100).push_back(ep);
      (lead > 0.2 ? time300 : time100).push_back(et);
      if (lead < 0.2) sig100.push_back(std::sqrt(h.cov(0, 0) + h.cov(2, 2)));
    }
  }
  std::printf("[ hit prediction ] 300 ms before: position median %.1f mm, p95 %.1f mm; time median %.2f ms, "
              "p95 %.2f ms (%zu predicted, %d not)\n",
              1e3 * quantile(pos300, 0.5), 1e3 * quantile(pos300, 0.95), 1e3 * quantile(time300, 0.5),
              1e3 * quantile(time300, 0.95), pos300.size(), unpredicted300);
  std::printf("[ hit prediction ] 100 ms before: position median %.1f mm, p95 %.1f mm; time median %.2f ms, "
              "p95 %.2f ms (%zu predicted, %d not); predicted sigma(x,z) median %.1f mm\n",
              1e3 * quantile(pos100, 0.5), 1e3 * quantile(pos100, 0.95), 1e3 * quantile(time100, 0.5),
              1e3 * quantile(time100, 0.95), pos100.size(), unpredicted100, 1e3 * quantile(sig100, 0.5));
  EXPECT_GE(pos300.size(), 950u);
  EXPECT_GE(pos100.size(), 990u);
  EXPECT_LT(quantile(pos100, 0.95), 0.08);
  EXPECT_LT(quantile(time100, 0.95), 0.020);
  EXPECT_LT(quantile(pos300, 0.5), 0.08);
  EXPECT_LT(quantile(time300, 0.5), 0.020);
  // Predictions improve as the ball comes closer.
  EXPECT_LT(quantile(pos100, 0.5), quantile(pos300, 0.5));
}

}  // namespace
}  // namespace ttsim::estimation
