#include "models/arm/arm_interface.h"

#include <cmath>
#include <sstream>

namespace ttsim::arm {

const char* armModeName(ArmMode mode) {
  switch (mode) {
    case ArmMode::kHold: return "hold";
    case ArmMode::kTrack: return "track";
    case ArmMode::kTorque: return "torque";
    case ArmMode::kStopped: return "stopped";
    case ArmMode::kReturnToRest: return "return_to_rest";
  }
  return "?";
}

const char* stopReasonName(StopReason reason) {
  switch (reason) {
    case StopReason::kNone: return "none";
    case StopReason::kPlannedJointLimit: return "planned_joint_limit";
    case StopReason::kNextJointLimit: return "next_joint_limit";
    case StopReason::kTableProximity: return "table_proximity";
    case StopReason::kBadCommand: return "bad_command";
  }
  return "?";
}

bool plannedHitInside(const JointTrajectory& trajectory, double t_hit_s,
                      const Vector7d& q_min, const Vector7d& q_max,
                      const std::vector<std::string>* joint_names, const char* by,
                      std::string* why) {
  Vector7d q, qd, qdd;
  const double t_hit = std::isnan(t_hit_s) ? trajectory.endTime_s() : t_hit_s;
  trajectory.evaluate(t_hit, q, qd, qdd);
  bool inside = true;
  for (int i = 0; i < 7; ++i) inside = inside && q[i] >= q_min[i] && q[i] <= q_max[i];
  if (inside) return true;  // (a NaN fails both comparisons, so it is never inside)
  if (why != nullptr) {
    std::ostringstream os;
    os.precision(6);
    os << "planned hitting configuration at t = " << t_hit << " s rejected" << by << ":";
    for (int i = 0; i < 7; ++i) {
      if (q[i] >= q_min[i] && q[i] <= q_max[i]) continue;
      os << " joint " << i + 1;
      if (joint_names != nullptr) os << " (" << (*joint_names)[static_cast<std::size_t>(i)] << ")";
      os << " q = " << q[i] << " rad outside [" << q_min[i] << ", " << q_max[i] << "]";
    }
    *why = os.str();
  }
  return false;
}

}  // namespace ttsim::arm
