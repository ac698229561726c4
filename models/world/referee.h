// The referee sees the truth and judges each trial (paper §3.3.2).
//
// A trial is one serve and what follows:
//   serve → first contact must be the robot's court (else SERVE_FAULT);
//   a racket contact is the robot's stroke; the contact after it decides the return:
//     opponent's court → RETURNED_ON (success), net → RETURNED_NET, anything else →
//     RETURNED_OUT; no racket contact before the ball is dead (floor, rest or a second
//     bounce on the robot's court) → NOT_RETURNED.
// Landing error: distance from the return's landing point to the target (the centre of
// the opponent's court unless configured), `missed_distance_m` (5 m) for anything else.
// Reward: exp(−landing error).
#pragma once

#include <optional>

#include "engine/simulation.h"
#include "messages.pb.h"
#include "models/world/geometry.h"

namespace ttsim::models {

class Referee final : public Component {
 public:
  Referee(std::string name, const proto::Scenario& scenario);

  void declare(Wiring& wiring) override;
  void onTrialStart(EngineContext& ctx) override;
  void onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) override;

  double targetX() const { return target_x_; }
  double targetY() const { return target_y_; }

 private:
  void onContact(EngineContext& ctx, const proto::BallContact& c);
  void decide(EngineContext& ctx, proto::Outcome o);

  ball::TableGeometry geo_;
  double target_x_, target_y_;
  double missed_m_;

  // Per trial.
  bool served_ = false;
  bool serve_landed_ = false;
  bool hit_ = false;
  int robot_side_bounces_ = 0;
  std::optional<proto::Point2> serve_landing_, return_landing_;
  proto::Outcome outcome_ = proto::OUTCOME_UNSPECIFIED;
  std::uint32_t contacts_ = 0;
};

}  // namespace ttsim::models
