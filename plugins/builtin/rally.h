// rally: a built-in observer plugin that turns a study of served balls into rallies against a
// human-like opponent (IJRR 2013 §3.3.2, experiment 3: "the robot hit back up to 9 balls in a
// row in a match against the human opponent").
//
// Model: the opponent serves (launcher HUMAN_OPPONENT, 0.8 m × 0.6 m). Whenever the robot's
// return lands on the opponent's court within good_shot_m of the target, the opponent returns it:
// the rally goes on, and the next trial's ball is that return, drawn from the same human-like
// distribution (the opponent's strokes are not simulated; what the robot faces is the incoming
// ball, which is what the launcher models). Any other outcome ends the rally; the next trial is
// a new serve. Each trial reports (prefixed with the instance name): length — the robot's returns
// in a row in the rally so far, this trial included (0 if it failed) — opponent_returned (1/0) and
// rallies (rallies ended so far). The longest rally is the maximum of `length`.
// Config (PluginSpec.config): "good_shot_m=D" (default 0.6, > 0).
#pragma once

#include <cstdint>
#include <string>

#include "engine/plugin_registry.h"

namespace ttsim::plugins {

class Rally final : public Component {
 public:
  /// @throws std::invalid_argument naming the config entry on bad config.
  explicit Rally(const PluginArgs& args);

  void onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) override;
  std::string saveState() const override;
  void loadState(const std::string& bytes) override;

  double goodShot_m() const { return good_shot_m_; }

 private:
  double good_shot_m_ = 0.6;
  // Cross-trial state.
  std::uint64_t length_ = 0, rallies_ = 0;
};

}  // namespace ttsim::plugins
