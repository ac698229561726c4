// The pieces both arms (SimulatedArm and the hardware bridge's BridgeArm) share: the pending
// command applied at the next tick, and the planned-hitting-configuration check.
#include "models/arm/arm_interface.h"

#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "models/arm/trajectory.h"

namespace ttsim::arm {
namespace {

const Vector7d kMin = Vector7d::Constant(-1.0), kMax = Vector7d::Constant(1.0);

// A line from 0 at t = 0 to `q1` at t = 1 (a quintic, rest to rest: at t = 0.5 it is q1 / 2).
std::shared_ptr<QuinticTrajectory> to(const Vector7d& q1) {
  return std::make_shared<QuinticTrajectory>(0.0, 1.0, Vector7d::Zero(), q1);
}

TEST(PendingCommand, TheLastCommandBeforeTheTickWinsAndClearReleasesTheTrajectory) {
  PendingCommand c;
  EXPECT_FALSE(c.pending());
  auto traj = to(Vector7d::Constant(0.5));
  c.track(traj);
  EXPECT_TRUE(c.pending());
  EXPECT_EQ(c.mode(), ArmMode::kTrack);
  EXPECT_EQ(c.trajectory(), traj);
  EXPECT_EQ(traj.use_count(), 2);  // held until the tick takes it
  const Vector7d tau = Vector7d::LinSpaced(-3.0, 3.0);
  c.applyTorque(tau);
  EXPECT_EQ(c.mode(), ArmMode::kTorque);
  EXPECT_EQ(c.torque_Nm(), tau);
  c.hold();
  EXPECT_EQ(c.mode(), ArmMode::kHold);
  c.clear();
  EXPECT_FALSE(c.pending());
  EXPECT_EQ(c.trajectory(), nullptr);
  EXPECT_EQ(traj.use_count(), 1);
}

TEST(PlannedHit, InsideAtTheHittingTimeOrAtTheEndWhenNoneIsGiven) {
  Vector7d q1 = Vector7d::Zero();
  q1[2] = 1.5;  // outside at the end, inside (0.75) half way
  const auto traj = to(q1);
  std::string why;
  EXPECT_TRUE(plannedHitInside(*traj, 0.5, kMin, kMax, nullptr, "", &why));
  EXPECT_TRUE(why.empty());
  EXPECT_FALSE(plannedHitInside(*traj, std::numeric_limits<double>::quiet_NaN(), kMin, kMax,
                                nullptr, " by the bridge", &why));
  EXPECT_EQ(why, "planned hitting configuration at t = 1 s rejected by the bridge: joint 3 q = 1.5 "
                 "rad outside [-1, 1]");
}

TEST(PlannedHit, NamesEveryJointOutsideAndNeverAcceptsANonFiniteConfiguration) {
  Vector7d q1 = Vector7d::Zero();
  q1[0] = -2.0;
  q1[6] = 3.0;
  const std::vector<std::string> names = {"a", "b", "c", "d", "e", "f", "g"};
  std::string why;
  EXPECT_FALSE(plannedHitInside(*to(q1), 1.0, kMin, kMax, &names, "", &why));
  EXPECT_NE(why.find("joint 1 (a) q = -2 rad"), std::string::npos) << why;
  EXPECT_NE(why.find("joint 7 (g) q = 3 rad"), std::string::npos) << why;
  EXPECT_EQ(why.find("joint 2"), std::string::npos) << why;
  // A hitting configuration that is not finite is never inside, whatever the limits.
  struct NotFinite : JointTrajectory {
    void evaluate(double, Vector7d& q, Vector7d& qd, Vector7d& qdd) const override {
      q = Vector7d::Zero();
      q[4] = std::numeric_limits<double>::quiet_NaN();
      qd.setZero();
      qdd.setZero();
    }
    double startTime_s() const override { return 0.0; }
    double endTime_s() const override { return 1.0; }
  };
  const Vector7d inf = Vector7d::Constant(std::numeric_limits<double>::infinity());
  EXPECT_FALSE(plannedHitInside(NotFinite(), 1.0, -inf, inf, nullptr, "", &why));
  EXPECT_NE(why.find("joint 5 q = nan rad"), std::string::npos) << why;
}

}  // namespace
}  // namespace ttsim::arm
