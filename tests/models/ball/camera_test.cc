// Cameras: pinhole projection and triangulation against exact geometry; noise, dropout and
// outlier rates of the default rig.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "models/ball/camera.h"
#include "models/ball/geometry.h"

namespace ttsim::ball {
namespace {

TEST(Camera, ProjectionAndRayAreInverse) {
  proto::CameraConfig c;
  c.set_px_m(0.8);
  c.set_py_m(-2.0);
  c.set_pz_m(1.0);
  c.set_look_x_m(0.0);
  c.set_look_y_m(-2.0);
  c.set_look_z_m(-0.7);
  const PinholeCamera cam(c);
  // The look-at point is at the principal point.
  const auto centre = cam.project(Eigen::Vector3d(0.0, -2.0, -0.7));
  ASSERT_TRUE(centre);
  EXPECT_NEAR(centre->x(), 320.0, 1e-9);
  EXPECT_NEAR(centre->y(), 240.0, 1e-9);
  const Eigen::Vector3d p(0.2, -1.8, -0.5);
  const auto uv = cam.project(p);
  ASSERT_TRUE(uv);
  const Eigen::Vector3d d = cam.ray(*uv);
  EXPECT_LT(((p - cam.position()).normalized() - d).norm(), 1e-12);
  // Behind the camera: not seen.
  EXPECT_FALSE(cam.project(cam.position() + (cam.position() - p)));
}

// Noise-free stereo recovers the ball exactly, on both pairs of the default rig, over the
// part of the table each pair covers.
TEST(Camera, NoiseFreeTriangulationIsExact) {
  const TableGeometry t = TableGeometry::fromConfig(proto::TableGeometryConfig{});
  proto::CameraSystemConfig c = CameraRig::defaultConfig(t);
  c.set_pixel_noise_px(0.0);
  c.set_dropout_prob(0.0);
  c.set_outlier_prob(0.0);
  const CameraRig rig(c);
  RngStream rng(1, "camera_test", "pixels", 0);
  for (int pair = 0; pair < 2; ++pair) {
    const double y0 = pair == 0 ? t.y_far_m : t.y_net_m;
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d p(rng.uniform(-0.6, 0.6), y0 + rng.uniform(0.2, 1.17), t.z_top_m + rng.uniform(0.05, 0.6));
      const proto::CameraFrame f = rig.observe(pair, p, 0.0, i, rng);
      ASSERT_TRUE(f.valid()) << pair << " " << i;
      EXPECT_LT((Eigen::Vector3d(f.px(), f.py(), f.pz()) - p).norm(), 1e-9);
    }
  }
}

// The default noise model: dropouts and outliers at their configured rates, and a
// triangulation error of a few millimetres from 0.5 px of pixel noise.
TEST(Camera, DefaultNoiseModelRates) {
  const TableGeometry t = TableGeometry::fromConfig(proto::TableGeometryConfig{});
  const CameraRig rig(CameraRig::defaultConfig(t));
  RngStream rng(2, "camera_test", "pixels", 0);
  const Eigen::Vector3d p(0.1, 0.5 * (t.y_net_m + t.y_near_m), t.z_top_m + 0.3);
  const int n = 20000;
  int valid = 0, far = 0;
  double sq = 0.0;
  for (int i = 0; i < n; ++i) {
    const proto::CameraFrame f = rig.observe(1, p, 0.0, i, rng);
    if (!f.valid()) continue;
    ++valid;
    const double e = (Eigen::Vector3d(f.px(), f.py(), f.pz()) - p).norm();
    if (e > 0.02) {
      ++far;
    } else {
      sq += e * e;
    }
  }
  // Two cameras each drop 2 %: 1 - 0.98² = 3.96 % of frames lost (binomial σ ≈ 0.14 %).
  EXPECT_NEAR(1.0 - static_cast<double>(valid) / n, 1.0 - 0.98 * 0.98, 0.006);
  // Outliers: 1 - 0.99² of the valid frames carry one (most land far from the ball).
  EXPECT_NEAR(static_cast<double>(far) / valid, 1.0 - 0.99 * 0.99, 0.006);
  const double rms = std::sqrt(sq / (valid - far));
  std::printf("[ cameras ] robot-side pair: %.2f %% frames lost, %.2f %% outliers, inlier RMS error %.2f mm\n",
              100.0 * (1.0 - static_cast<double>(valid) / n), 100.0 * far / valid, 1e3 * rms);
  EXPECT_GT(rms, 0.0005);
  EXPECT_LT(rms, 0.01);
}

TEST(Camera, RigNeedsFourCameras) {
  proto::CameraSystemConfig c;
  c.add_camera();
  EXPECT_THROW(CameraRig rig(c), std::invalid_argument);
}

}  // namespace
}  // namespace ttsim::ball
