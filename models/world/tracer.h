// The tracer: samples the true ball at a fixed rate into the trial record's trace (for the
// 3-D replay and plots), and keeps every contact with its exact time. It only reads state,
// interpolated at its sample times (BallModel::stateAt, CVodeGetDky), so it never changes
// where an integrator steps.
#pragma once

#include "engine/simulation.h"
#include "messages.pb.h"
#include "models/arm/arm_interface.h"
#include "models/ball/ball_model.h"
#include "scenario.pb.h"

namespace ttsim::models {

class Tracer final : public Component {
 public:
  /// `arm` (may be null): also sample the racket and the joint angles, at the trace rate and
  /// at every racket contact's exact time.
  Tracer(std::string name, const proto::Recording& cfg, const ball::BallModel& ball,
         const arm::ArmInterface* arm = nullptr);

  void declare(Wiring& wiring) override;
  void onTrialStart(EngineContext& ctx) override;
  void onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) override;

 private:
  proto::Recording cfg_;
  void sampleRacket(double t_s);
  const ball::BallModel& ball_;
  const arm::ArmInterface* arm_;
  bool active_ = false;
  proto::TrialTrace trace_;
};

}  // namespace ttsim::models
