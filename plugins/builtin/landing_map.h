// landing_map: a built-in observer plugin that maps where served balls land.
//
// It subscribes to ball contacts (the topics and the latency come from its PluginSpec) and
// bins the first bounce of each trial on the robot's court into a grid over the table. Its
// histogram persists across trials (cross-trial state, saved in checkpoints); each trial it
// reports the bounce point, the running mean landing point and the grid coverage.
// Config (PluginSpec.config): "cells_x=N cells_y=M" (defaults 11 × 6).
#pragma once

#include <vector>

#include "engine/plugin_registry.h"
#include "models/world/geometry.h"

namespace ttsim::plugins {

class LandingMap final : public Component {
 public:
  explicit LandingMap(const PluginArgs& args);

  void declare(Wiring& wiring) override;
  void onTrialStart(EngineContext& ctx) override;
  void onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) override;
  std::string saveState() const override;
  void loadState(const std::string& bytes) override;

  const std::vector<std::uint32_t>& histogram() const { return hist_; }

 private:
  proto::PluginSpec spec_;
  ball::TableGeometry geo_;
  int cells_x_ = 11, cells_y_ = 6;

  // Cross-trial state.
  std::vector<std::uint32_t> hist_;
  std::uint64_t n_ = 0;
  double sum_x_ = 0, sum_y_ = 0;

  // Per trial.
  bool seen_ = false;
  double x_ = 0, y_ = 0;
};

}  // namespace ttsim::plugins
