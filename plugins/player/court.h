// What a player knows of the task from the scenario (not the ball's truth): the court it returns
// onto, and the arm's rest posture and velocity limits from the WAM's parameter file.
#pragma once

#include <cstdint>

#include "arm.pb.h"
#include "player.pb.h"
#include "plugins/player/stroke.h"
#include "scenario.pb.h"

namespace ttsim::player {

/// The net and the target (the player's own target if set, else the referee's, else the centre of
/// the opponent's court) from the scenario's table and referee.
CourtModel courtOf(const proto::Scenario& scenario, const proto::AnalyticPlayerConfig& config);
/// The arm's rest posture, joint velocity limits [rad/s] and acceleration limits [rad/s²].
Vector7d restOf(const proto::ArmParams& params);
Vector7d qdMaxOf(const proto::ArmParams& params);
Vector7d qddMaxOf(const proto::ArmParams& params);
/// The first control tick (of a `rate_hz` grid from trial time 0) at or after t [s]: where a
/// command issued at t takes effect (at a tick itself, decide precedes actuate: that tick).
double nextControlTick_s(double t_s, std::int64_t rate_hz);

}  // namespace ttsim::player
