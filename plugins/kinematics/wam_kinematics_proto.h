// WamKinematicParams from an arm parameter message (engine/proto/arm.proto), for planners
// that take the model's nominal data file as their own kinematic parameters.
#pragma once

#include "arm.pb.h"
#include "plugins/kinematics/wam_kinematics.h"

namespace ttsim::kinematics {

/// DH table, joint limits, base pose (base quaternion and base_to_shoulder_m) and the
/// racket's centre and normal from `params`. The message is assumed validated
/// (models/arm/arm_params.h); sizes are still checked here.
/// @throws std::invalid_argument if `params` does not have 7 joints and a racket.
WamKinematicParams kinematicParamsFromProto(const proto::ArmParams& params);

}  // namespace ttsim::kinematics
