// The bridge arm as a scenario describes it (scenario.proto HwBridgeConfig, arm.bridge):
// sockets to the agent, link timeouts, limits tightened on both sides.
#pragma once

#include <memory>
#include <string>

#include "hw_bridge/bridge_arm.h"
#include "scenario.pb.h"

namespace ttsim::hwb {

/// The host's link settings from the scenario (unset fields keep HostConfig's defaults).
HostConfig hostConfigFrom(const proto::HwBridgeConfig& c);

/// The arm's limits tightened by the scenario's (empty vectors keep the arm's).
/// @throws std::invalid_argument naming the field if a value would loosen a limit.
JointLimits limitsFrom(const proto::HwBridgeConfig& c, const proto::ArmParams& params);

/// The control port: control_port, or the first number in control_port_file.
/// @throws std::runtime_error naming the file if it cannot be read.
std::uint16_t controlPortFrom(const proto::HwBridgeConfig& c);

/// A BridgeArm on sockets to the agent the scenario names. The control port file (if any)
/// is read at each connection, so an emulator restarted on a new port is found again.
std::unique_ptr<BridgeArm> makeBridgeArm(const std::string& name, const proto::HwBridgeConfig& c,
                                         const proto::ArmParams& params,
                                         std::shared_ptr<HilSessionStats> stats);

}  // namespace ttsim::hwb
