#include "plugins/player/robot_table.h"

namespace ttsim::player {

RobotTableModel::RobotTableModel(const proto::ArmParams& params, const proto::World& world,
                                 double margin_m)
    : chain_(params),
      guard_(std::make_unique<arm::TableGuard>(params, arm::tableBoxFromWorld(world))),
      clearance_m_(params.table_stop_distance_m() + margin_m) {}

double RobotTableModel::distance_m(const Vector7d& q) const {
  std::array<Eigen::Isometry3d, 8> X;
  chain_.frames(q, X);
  return guard_->minDistance(X, clearance_m_ + 0.05).distance_m;
}

bool RobotTableModel::clear(const Vector7d& q, std::string* why, Memo* last) const {
  // Moving from last->q to q, no point of the arm moves farther than the displacement bound,
  // so the distance at q is at least last->distance_m − bound.
  if (last != nullptr && last->have &&
      last->distance_m - guard_->displacementBound_m(q - last->q) >= clearance_m_ + 1e-6) {
    return true;
  }
  // Only the verdict at the clearance matters: checkClearance returns minDistance's true
  // minimum whenever it is below it, and a lower bound ≥ it otherwise.
  std::array<Eigen::Isometry3d, 8> X;
  chain_.frames(q, X);
  const arm::TableDistance d = guard_->checkClearance(X, clearance_m_);
  if (last != nullptr) {
    last->have = true;
    last->q = q;
    last->distance_m = d.distance_m;
  }
  if (d.distance_m >= clearance_m_) return true;
  if (why) {
    *why = "stroke brings " + guard_->geometryName(d.geometry) + " within " +
           std::to_string(d.distance_m) + " m of the table";
  }
  return false;
}

}  // namespace ttsim::player
