#include "models/ball/camera.h"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

#include "models/ball/ball_model.h"
#include "models/ball/geometry.h"

namespace ttsim::ball {

PinholeCamera::PinholeCamera(const proto::CameraConfig& c)
    : p_WC_(c.px_m(), c.py_m(), c.pz_m()),
      fx_(c.fx_px()), fy_(c.fy_px()), cx_(c.cx_px()), cy_(c.cy_px()),
      width_(c.width_px()), height_(c.height_px()) {
  const Eigen::Vector3d look(c.look_x_m(), c.look_y_m(), c.look_z_m());
  const Eigen::Vector3d z = look - p_WC_;
  if (!(z.norm() > 0.0)) throw std::invalid_argument("CameraConfig " + c.name() + ": look-at equals position");
  if (!(fx_ > 0 && fy_ > 0 && width_ > 0 && height_ > 0)) {
    throw std::invalid_argument("CameraConfig " + c.name() + ": expected positive intrinsics");
  }
  const Eigen::Vector3d zc = z.normalized();
  Eigen::Vector3d xc = zc.cross(Eigen::Vector3d::UnitZ());   // image x horizontal in W
  if (xc.norm() < 1e-9) xc = Eigen::Vector3d::UnitX();
  xc.normalize();
  const Eigen::Vector3d yc = zc.cross(xc);
  R_CW_.row(0) = xc.transpose();
  R_CW_.row(1) = yc.transpose();
  R_CW_.row(2) = zc.transpose();
}

std::optional<Eigen::Vector2d> PinholeCamera::project(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d p_C = R_CW_ * (p_W - p_WC_);
  if (!(p_C.z() > 1e-6)) return std::nullopt;
  const Eigen::Vector2d uv(fx_ * p_C.x() / p_C.z() + cx_, fy_ * p_C.y() / p_C.z() + cy_);
  if (uv.x() < 0 || uv.x() >= width_ || uv.y() < 0 || uv.y() >= height_) return std::nullopt;
  return uv;
}

Eigen::Vector3d PinholeCamera::ray(const Eigen::Vector2d& uv) const {
  const Eigen::Vector3d d_C((uv.x() - cx_) / fx_, (uv.y() - cy_) / fy_, 1.0);
  return (R_CW_.transpose() * d_C).normalized();
}

std::optional<Eigen::Vector3d> triangulate(const Eigen::Vector3d& o0, const Eigen::Vector3d& d0,
                                           const Eigen::Vector3d& o1, const Eigen::Vector3d& d1) {
  // Minimise |o0 + s d0 − (o1 + t d1)|²: the normal equations of (s, t).
  const Eigen::Vector3d w = o0 - o1;
  const double a = d0.dot(d0), b = d0.dot(d1), c = d1.dot(d1), d = d0.dot(w), e = d1.dot(w);
  const double den = a * c - b * b;
  if (!(den > 1e-12)) return std::nullopt;
  const double s = (b * e - c * d) / den, t = (a * e - b * d) / den;
  return 0.5 * ((o0 + s * d0) + (o1 + t * d1));
}

namespace {
std::array<PinholeCamera, 4> makeCams(const proto::CameraSystemConfig& c) {
  if (c.camera_size() != 4) {
    throw std::invalid_argument("CameraSystemConfig.camera: expected 4 cameras, got " +
                                std::to_string(c.camera_size()));
  }
  for (double p : {c.dropout_prob(), c.outlier_prob()}) {
    if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("CameraSystemConfig: probability outside [0, 1]");
  }
  if (c.rate_hz() == 0) throw std::invalid_argument("CameraSystemConfig.rate_hz: expected > 0");
  return {PinholeCamera(c.camera(0)), PinholeCamera(c.camera(1)), PinholeCamera(c.camera(2)),
          PinholeCamera(c.camera(3))};
}
}  // namespace

CameraRig::CameraRig(const proto::CameraSystemConfig& config)
    : config_(config), cams_(makeCams(config)) {}

proto::CameraSystemConfig CameraRig::defaultConfig(const TableGeometry& t) {
  proto::CameraSystemConfig c;
  const double y_opp = 0.5 * (t.y_far_m + t.y_net_m), y_rob = 0.5 * (t.y_net_m + t.y_near_m);
  int i = 0;
  for (double y : {y_opp, y_rob}) {
    for (double x : {-0.8, 0.8}) {
      proto::CameraConfig* cam = c.add_camera();
      cam->set_name("cam" + std::to_string(i++));
      cam->set_px_m(x);
      cam->set_py_m(y);
      cam->set_pz_m(t.z_top_m + 1.9);
      cam->set_look_x_m(0.0);
      cam->set_look_y_m(y);
      cam->set_look_z_m(t.z_top_m + 0.2);
      cam->set_fx_px(500.0);   // ~65° horizontal field of view on 640 px
      cam->set_fy_px(500.0);
    }
  }
  return c;
}

proto::CameraFrame CameraRig::observe(int pair, const Eigen::Vector3d& p_W, double t_s,
                                      std::uint64_t frame, RngStream& rng) const {
  proto::CameraFrame f;
  f.set_t_s(t_s);
  f.set_pair(pair);
  f.set_frame(frame);
  f.set_valid(false);
  Eigen::Vector2d uv[2];
  bool seen = true;
  for (int k = 0; k < 2; ++k) {
    const PinholeCamera& cam = cams_[2 * pair + k];
    // Fixed number of draws per camera, whatever happens, so streams stay aligned.
    const double u_drop = rng.uniform();
    const double u_out = rng.uniform();
    const double n_u = rng.normal(), n_v = rng.normal();
    const double o_u = rng.uniform(-1.0, 1.0), o_v = rng.uniform(-1.0, 1.0);
    const auto img = cam.project(p_W);
    if (!img || u_drop < config_.dropout_prob()) {
      seen = false;
      continue;
    }
    uv[k] = *img + config_.pixel_noise_px() * Eigen::Vector2d(n_u, n_v);
    if (u_out < config_.outlier_prob()) uv[k] += config_.outlier_px() * Eigen::Vector2d(o_u, o_v);
  }
  if (!seen) return f;
  const PinholeCamera &c0 = cams_[2 * pair], &c1 = cams_[2 * pair + 1];
  const auto p = triangulate(c0.position(), c0.ray(uv[0]), c1.position(), c1.ray(uv[1]));
  if (!p) return f;
  f.set_valid(true);
  f.set_px(p->x());
  f.set_py(p->y());
  f.set_pz(p->z());
  f.set_u0_px(uv[0].x());
  f.set_v0_px(uv[0].y());
  f.set_u1_px(uv[1].x());
  f.set_v1_px(uv[1].y());
  return f;
}

CameraSystem::CameraSystem(const proto::CameraSystemConfig& config, const BallModel& ball,
                           std::string name)
    : Component(std::move(name)), rig_(config), ball_(ball) {}

void CameraSystem::declare(Wiring& wiring) {
  wiring.declareType(kTopic, proto::CameraFrame::descriptor()->full_name());
}

void CameraSystem::onTrialStart(EngineContext& ctx) {
  frames_ = 0;
  const TimeNs offset = secondsToNs(rig_.config().exposure_offset_s());
  const TimeNs latency = secondsToNs(rig_.config().latency_s());
  ctx.schedulePeriodic(rig_.config().rate_hz(), 1, offset, Phase::kSense, [this, latency](EngineContext& c) {
    const double t = c.nowSeconds();
    RngStream& rng = c.rng("pixels");
    const bool visible = ball_.exists() && t >= ball_.resetTime();
    const Eigen::Vector3d p = visible ? ball_.stateAt(t).p_W : Eigen::Vector3d(0, 0, 1e6);
    for (int pair = 0; pair < 2; ++pair) {
      c.publish(kTopic, rig_.observe(pair, p, t, frames_, rng), latency);
    }
    ++frames_;
  });
}

}  // namespace ttsim::ball
