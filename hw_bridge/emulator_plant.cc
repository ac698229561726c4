#include "hw_bridge/emulator_plant.h"

#include "models/arm/sim_arm.h"

namespace ttsim::hwb {
namespace {

// One tick's desired state (q, qd, qdd): the agent interpolates the host's segment itself
// and hands over its acceleration, which the computed-torque controller feeds forward.
class Setpoint final : public arm::JointTrajectory {
 public:
  Setpoint(const Vector7d& q, const Vector7d& qd, const Vector7d& qdd = Vector7d::Zero())
      : q_(q), qd_(qd), qdd_(qdd) {}
  void evaluate(double, Vector7d& q, Vector7d& qd, Vector7d& qdd) const override {
    q = q_;
    qd = qd_;
    qdd = qdd_;
  }
  double startTime_s() const override { return 0.0; }
  double endTime_s() const override { return 0.0; }

 private:
  Vector7d q_, qd_, qdd_;
};

}  // namespace

SimbodyPlant::SimbodyPlant(const Vector7d& q0) {
  arm::SimArmConfig c = arm::SimArmConfig::defaults();
  c.table_guard = false;
  c.command_topic.clear();
  c.initial_q_rad = q0;
  arm_ = std::make_unique<arm::SimulatedArm>("wam_emulator", c);
  Vector7d start = q0;
  for (int i = 0; i < kDof; ++i) {
    if (!std::isfinite(start[i])) start[i] = c.params.rest_q_rad(i);
  }
  arm_->resetTrial(start);
}

SimbodyPlant::~SimbodyPlant() = default;

Vector7d SimbodyPlant::q() const { return arm_->state().q_rad; }
Vector7d SimbodyPlant::qd() const { return arm_->state().qd_radps; }
Vector7d SimbodyPlant::torque() const { return arm_->state().torque_Nm; }

void SimbodyPlant::track(const Vector7d& q_des, const Vector7d& qd_des, const Vector7d& qdd_des,
                         const Vector7d&) {
  // The computed-torque controller already adds inverse dynamics (gravity included); the
  // host's feed-forward is not added on top of it.
  holding_ = false;
  arm_->commandTrajectory(std::make_shared<Setpoint>(q_des, qd_des, qdd_des), 0.0);
}

void SimbodyPlant::hold(const Vector7d& q_hold) {
  // Re-latch only when the posture changes, so a long hold lets the arm reach exact rest.
  if (holding_ && (q_hold.array() == held_.array()).all()) return;
  holding_ = true;
  held_ = q_hold;
  arm_->commandTrajectory(std::make_shared<Setpoint>(q_hold, Vector7d::Zero()), 0.0);
}

void SimbodyPlant::torque(const Vector7d& tau) {
  holding_ = false;
  arm_->commandTorque(tau);
}

void SimbodyPlant::step() {
  arm_->controlTick();
  arm_->advancePeriod();
}

}  // namespace ttsim::hwb
