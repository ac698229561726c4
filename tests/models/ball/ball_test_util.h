// Helpers shared by the ball tests.
#pragma once

#include "ball.pb.h"
#include "models/ball/ball_model.h"

namespace ttsim::ball::testing {

/// The default configuration with drag and Magnus switched off (the paper's simulation).
inline proto::BallModelConfig dragFreeConfig() {
  proto::BallModelConfig c;
  c.mutable_flight()->set_drag_enabled(false);
  c.mutable_flight()->set_magnus_enabled(false);
  return c;
}

/// Advance until the next contact or `t_end_s`; returns true if a contact happened.
inline bool runToContact(BallModel& ball, double t_end_s, Advance* out = nullptr) {
  const Advance a = ball.advanceToSeconds(t_end_s);
  if (out) *out = a;
  return a.state_event;
}

}  // namespace ttsim::ball::testing
