// Cameras: four pinhole cameras in two stereo pairs (the paper's setup: four Prosilica
// GE640C at 60 Hz, Lampert & Peters 2012), pixel noise, dropouts, outliers, stereo
// triangulation, and an engine component that publishes delayed CameraFrame messages.
//
// Theory (pinhole, Hartley & Zisserman ch. 6): a point p_W is seen at
//   p_C = R_CW (p_W − p_WC),   u = f_x x_C / z_C + c_x,   v = f_y y_C / z_C + c_y   (z_C > 0).
// Triangulation (midpoint method, H&Z §12.5): the 3-D point is the midpoint of the shortest
// segment between the two back-projected rays.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>

#include "ball.pb.h"
#include "engine/rng.h"
#include "engine/simulation.h"

namespace ttsim::ball {

class BallModel;
struct TableGeometry;

class PinholeCamera {
 public:
  /// @throws std::invalid_argument if the look-at point equals the position or the
  ///         intrinsics are not positive.
  explicit PinholeCamera(const proto::CameraConfig& config);

  /// Image point [px] of `p_W`, or nullopt if behind the camera or outside the image.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_W) const;
  /// Unit direction in W of the ray through pixel (u, v).
  Eigen::Vector3d ray(const Eigen::Vector2d& uv) const;
  const Eigen::Vector3d& position() const { return p_WC_; }

 private:
  Eigen::Matrix3d R_CW_;
  Eigen::Vector3d p_WC_;
  double fx_, fy_, cx_, cy_;
  double width_, height_;
};

/// Midpoint triangulation of two rays (origins o, unit directions d). nullopt if the rays
/// are (nearly) parallel.
std::optional<Eigen::Vector3d> triangulate(const Eigen::Vector3d& o0, const Eigen::Vector3d& d0,
                                           const Eigen::Vector3d& o1, const Eigen::Vector3d& d1);

/// The four cameras of the rig and their noise model.
class CameraRig {
 public:
  /// @throws std::invalid_argument unless exactly four cameras are configured, or a
  ///         camera is invalid (PinholeCamera), or a probability is outside [0, 1].
  explicit CameraRig(const proto::CameraSystemConfig& config);

  /// The default rig for a table: pair 0 above the opponent's half, pair 1 above the
  /// robot's half, each a 1.6 m baseline across the table, 1.9 m above the table top,
  /// looking at the centre of its half; 60 Hz, 2 ms exposure offset, 15 ms latency, 0.5 px
  /// noise, 2 % dropouts, 1 % outliers of up to 40 px (assumed values, not from the paper).
  static proto::CameraSystemConfig defaultConfig(const TableGeometry& table);

  /// One stereo pair's frame of a ball at p_W at exposure time t_s: project into both
  /// cameras, add noise, dropouts and outliers (drawn from `rng`, a fixed number of draws
  /// per camera), triangulate. `pair` is 0 or 1.
  proto::CameraFrame observe(int pair, const Eigen::Vector3d& p_W, double t_s, std::uint64_t frame,
                             RngStream& rng) const;

  const proto::CameraSystemConfig& config() const { return config_; }

 private:
  proto::CameraSystemConfig config_;
  std::array<PinholeCamera, 4> cams_;
};

/// Engine component: samples the true ball at `rate_hz` (ticks offset by the exposure
/// offset), reads the state by interpolation only (BallModel::stateAt), and publishes one
/// CameraFrame per pair on "camera/ball" with the configured latency.
class CameraSystem final : public Component {
 public:
  static constexpr const char* kTopic = "camera/ball";
  CameraSystem(const proto::CameraSystemConfig& config, const BallModel& ball,
               std::string name = "cameras");
  void declare(Wiring& wiring) override;
  void onTrialStart(EngineContext& ctx) override;
  std::uint64_t framesPublished() const { return frames_; }

 private:
  CameraRig rig_;
  const BallModel& ball_;
  std::uint64_t frames_ = 0;
};

}  // namespace ttsim::ball
