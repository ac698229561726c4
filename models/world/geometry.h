// The table of a scenario's world, in the world frame (models/ball/geometry.h), for the
// components that judge or map where the ball is: one geometry for the ball and its judges.
#pragma once

#include "models/ball/ball_model.h"
#include "models/ball/geometry.h"
#include "scenario.pb.h"

namespace ttsim::models {

/// World frame: origin at the robot base, z up, −y towards the opponent; the table centred on
/// x = 0 with its near edge `distance_m` in front of the base.
/// @throws std::invalid_argument naming the field for a non-physical table.
inline ball::TableGeometry worldTable(const proto::World& w) {
  return ball::TableGeometry::fromConfig(ball::ballConfigFromWorld(w, w.ball_model()).table());
}

}  // namespace ttsim::models
