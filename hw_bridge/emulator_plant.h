// The Simbody WAM as the agent's plant (hil_style.md A.11.1 backend b): the simulated arm of
// models/arm driven without an engine, one control period per robot tick, so the loop closes
// through the same physics a pure simulation uses. No Simbody in this header.
#pragma once

#include <memory>

#include "hw_bridge/agent.h"

namespace ttsim::arm {
class SimulatedArm;
}

namespace ttsim::hwb {

class SimbodyPlant final : public AgentPlant {
 public:
  /// Starts at rest at `q0` (NaN entries: the rest posture). The table guard is off: the
  /// host's world owns the table; the agent's shield and the arm's joint-limit stop stay on.
  /// @throws std::invalid_argument if q0 is outside the limits.
  explicit SimbodyPlant(const Vector7d& q0);
  ~SimbodyPlant() override;
  std::string name() const override { return "simbody"; }
  Vector7d q() const override;
  Vector7d qd() const override;
  Vector7d torque() const override;
  void track(const Vector7d& q_des, const Vector7d& qd_des, const Vector7d& qdd_des,
             const Vector7d& tau_ff) override;
  void hold(const Vector7d& q_hold) override;
  void torque(const Vector7d& tau) override;
  void step() override;
  const arm::SimulatedArm& arm() const { return *arm_; }

 private:
  std::unique_ptr<arm::SimulatedArm> arm_;
  bool holding_ = false;
  Vector7d held_ = Vector7d::Zero();
};

}  // namespace ttsim::hwb
