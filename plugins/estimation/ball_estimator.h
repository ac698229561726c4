// The estimator as an engine plugin: subscribes to the cameras' "camera/ball" frames, runs
// the EKF and the hitting-plane predictor, publishes proto::BallEstimateMsg on
// "ball/estimate". Registered as built-in type "ball_ekf" (config: a text-format
// BallEstimatorConfig in PluginSpec.config).
#pragma once

#include <memory>
#include <string>

#include "engine/plugin_registry.h"
#include "engine/simulation.h"
#include "plugins/estimation/ball_ekf.h"

namespace ttsim::estimation {

class BallEstimator final : public Component {
 public:
  static constexpr const char* kInputTopic = "camera/ball";
  static constexpr const char* kOutputTopic = "ball/estimate";
  /// @throws std::invalid_argument for a bad config (BallEkf).
  BallEstimator(const proto::BallEstimatorConfig& config, std::string name = "ball_ekf");
  void declare(Wiring& wiring) override;
  void onTrialStart(EngineContext& ctx) override;
  const BallEkf& ekf() const { return ekf_; }

 private:
  proto::BallEstimatorConfig config_;
  BallEkf ekf_;
};

/// Register "ball_ekf". @throws std::logic_error if already registered.
void registerEstimationPlugins(PluginRegistry& registry);

}  // namespace ttsim::estimation
