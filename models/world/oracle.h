// The world's oracle (DESIGN.md: the one explicit exception to "plugins never read the
// truth"): the paper's simulation study gave the agent the true ball state (§3.3.1). At each
// serve it flies the served ball on a private copy of the true ball model to the virtual
// hitting plane and publishes that crossing as a proto::BallEstimateMsg with zero
// covariance, on the topic the agent would otherwise read the EKF from.
#pragma once

#include <memory>
#include <string>

#include "engine/simulation.h"
#include "models/ball/ball_model.h"
#include "scenario.pb.h"

namespace ttsim::models {

class BallOracle final : public Component {
 public:
  /// `truth` is the world's ball configuration (the copy flies without a racket).
  BallOracle(std::string name, const proto::Oracle& config, const proto::BallModelConfig& truth);
  void declare(Wiring& wiring) override;

 private:
  proto::Oracle config_;
  std::unique_ptr<ball::BallModel> ball_;
};

}  // namespace ttsim::models
