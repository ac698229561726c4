// The tracer: samples the true ball at a fixed rate into the trial record's trace (for the
// 3-D replay and plots), and keeps every contact with its exact time. It only reads state,
// interpolated at its sample times (BallModel::stateAt, CVodeGetDky), so it never changes
// where an integrator steps.
#pragma once

#include "engine/simulation.h"
#include "messages.pb.h"
#include "models/ball/ball_model.h"
#include "scenario.pb.h"

namespace ttsim::models {

class Tracer final : public Component {
 public:
  Tracer(std::string name, const proto::Recording& cfg, const ball::BallModel& ball);

  void declare(Wiring& wiring) override;
  void onTrialStart(EngineContext& ctx) override;
  void onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) override;

 private:
  proto::Recording cfg_;
  const ball::BallModel& ball_;
  bool active_ = false;
  proto::TrialTrace trace_;
};

}  // namespace ttsim::models
