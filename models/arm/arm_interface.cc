#include "models/arm/arm_interface.h"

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

}  // namespace ttsim::arm
