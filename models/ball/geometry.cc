#include "models/ball/geometry.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ttsim::ball {

Eigen::Vector3d Box::closestPoint(const Eigen::Vector3d& p_W) const {
  return p_W.cwiseMax(lo).cwiseMin(hi);
}

double Box::signedDistance(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d c = center();
  const Eigen::Vector3d half = 0.5 * size();
  const Eigen::Vector3d q = (p_W - c).cwiseAbs() - half;
  const double outside = q.cwiseMax(0.0).norm();
  const double inside = std::min(q.maxCoeff(), 0.0);
  return outside + inside;
}

Eigen::Vector3d Box::outwardNormal(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d d = p_W - closestPoint(p_W);
  const double n = d.norm();
  if (n > 0.0) return d / n;
  // Inside (or on the surface): the face with the smallest depth.
  const Eigen::Vector3d c = center();
  const Eigen::Vector3d half = 0.5 * size();
  const Eigen::Vector3d q = (p_W - c).cwiseAbs() - half;
  int axis = 0;
  q.maxCoeff(&axis);
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  out[axis] = (p_W[axis] >= c[axis]) ? 1.0 : -1.0;
  return out;
}

namespace {
void requirePositive(double v, const char* field) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("TableGeometryConfig.") + field + " = " +
                                std::to_string(v) + ": expected a finite value > 0");
  }
}
}  // namespace

TableGeometry TableGeometry::fromConfig(const proto::TableGeometryConfig& c) {
  requirePositive(c.length_m(), "length_m");
  requirePositive(c.width_m(), "width_m");
  requirePositive(c.height_m(), "height_m");
  requirePositive(c.thickness_m(), "thickness_m");
  requirePositive(c.net_height_m(), "net_height_m");
  requirePositive(c.net_thickness_m(), "net_thickness_m");
  requirePositive(c.base_height_m(), "base_height_m");
  if (!(c.distance_m() >= 0.0) || !(c.net_overhang_m() >= 0.0)) {
    throw std::invalid_argument("TableGeometryConfig.distance_m / net_overhang_m: expected >= 0");
  }
  TableGeometry g;
  g.length_m = c.length_m();
  g.width_m = c.width_m();
  g.z_floor_m = -c.base_height_m();
  g.z_top_m = g.z_floor_m + c.height_m();
  g.y_near_m = -c.distance_m();
  g.y_net_m = g.y_near_m - 0.5 * c.length_m();
  g.y_far_m = g.y_near_m - c.length_m();
  const double hw = 0.5 * c.width_m();
  const double z_bottom = g.z_top_m - c.thickness_m();
  g.robot_half = Box{{-hw, g.y_net_m, z_bottom}, {hw, g.y_near_m, g.z_top_m}};
  g.opponent_half = Box{{-hw, g.y_far_m, z_bottom}, {hw, g.y_net_m, g.z_top_m}};
  const double nx = hw + c.net_overhang_m();
  const double nt = 0.5 * c.net_thickness_m();
  g.net = Box{{-nx, g.y_net_m - nt, g.z_top_m}, {nx, g.y_net_m + nt, g.z_top_m + c.net_height_m()}};
  return g;
}

bool TableGeometry::onRobotCourt(double x_m, double y_m) const {
  return std::abs(x_m) <= 0.5 * width_m && y_m >= y_net_m && y_m <= y_near_m;
}

bool TableGeometry::onOpponentCourt(double x_m, double y_m) const {
  return std::abs(x_m) <= 0.5 * width_m && y_m >= y_far_m && y_m < y_net_m;
}

}  // namespace ttsim::ball
