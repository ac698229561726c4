#include "models/world/referee.h"

#include <cmath>

namespace ttsim::models {

Referee::Referee(std::string name, const proto::Scenario& scenario)
    : Component(std::move(name)), geo_(worldTable(scenario.world())) {
  const auto& r = scenario.referee();
  target_x_ = r.has_target_x_m() ? r.target_x_m() : 0.0;
  target_y_ = r.has_target_y_m() ? r.target_y_m() : 0.5 * (geo_.y_far_m + geo_.y_net_m);
  missed_m_ = r.missed_distance_m();
}

void Referee::declare(Wiring& w) {
  w.subscribe<proto::BallServe>("ball/serve", 0,
                                [this](EngineContext&, const proto::BallServe&) { served_ = true; });
  w.subscribe<proto::BallContact>("ball/contact", 0,
                                  [this](EngineContext& ctx, const proto::BallContact& c) {
                                    onContact(ctx, c);
                                  });
}

void Referee::onTrialStart(EngineContext&) {
  served_ = serve_landed_ = hit_ = false;
  robot_side_bounces_ = 0;
  serve_landing_.reset();
  return_landing_.reset();
  outcome_ = proto::OUTCOME_UNSPECIFIED;
  contacts_ = 0;
}

void Referee::decide(EngineContext& ctx, proto::Outcome o) {
  if (outcome_ != proto::OUTCOME_UNSPECIFIED) return;
  outcome_ = o;
  ctx.endTrial();
}

void Referee::onContact(EngineContext& ctx, const proto::BallContact& c) {
  ++contacts_;
  if (outcome_ != proto::OUTCOME_UNSPECIFIED) return;
  proto::Point2 at;
  at.set_x(c.px());
  at.set_y(c.py());
  if (hit_) {
    // The first contact after the robot's stroke decides the return.
    if (c.surface() == proto::TABLE_OPPONENT_SIDE) {
      return_landing_ = at;
      decide(ctx, proto::RETURNED_ON);
    } else if (c.surface() == proto::NET) {
      decide(ctx, proto::RETURNED_NET);
    } else if (c.surface() != proto::RACKET) {
      if (c.surface() == proto::TABLE_ROBOT_SIDE || c.surface() == proto::FLOOR) return_landing_ = at;
      decide(ctx, proto::RETURNED_OUT);
    }
    return;
  }
  switch (c.surface()) {
    case proto::RACKET:
      hit_ = true;
      break;
    case proto::TABLE_ROBOT_SIDE:
      if (!serve_landed_) {
        serve_landed_ = true;
        serve_landing_ = at;
      }
      if (++robot_side_bounces_ >= 2 || c.at_rest()) decide(ctx, proto::NOT_RETURNED);
      break;
    default:
      // Floor, net or the opponent's court before any stroke.
      decide(ctx, serve_landed_ ? proto::NOT_RETURNED : proto::SERVE_FAULT);
      break;
  }
}

void Referee::onTrialEnd(EngineContext&, proto::TrialRecord& r) {
  proto::Outcome o = outcome_;
  if (o == proto::OUTCOME_UNSPECIFIED) o = proto::TIMEOUT;
  r.set_outcome(o);
  r.set_success(o == proto::RETURNED_ON);
  if (serve_landing_) *r.mutable_serve_landing_m() = *serve_landing_;
  if (return_landing_) *r.mutable_return_landing_m() = *return_landing_;
  double err = missed_m_;
  if (o == proto::RETURNED_ON) {
    err = std::hypot(return_landing_->x() - target_x_, return_landing_->y() - target_y_);
  }
  r.set_landing_error_m(err);
  r.set_reward(std::exp(-err));
  r.set_contacts(contacts_);
}

}  // namespace ttsim::models
