#include "hw_bridge/scenario_bridge.h"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace ttsim::hwb {

HostConfig hostConfigFrom(const proto::HwBridgeConfig& c) {
  HostConfig h;
  if (c.has_degraded_after_s()) h.degraded_after_ns = secondsToNs(c.degraded_after_s());
  if (c.has_fault_after_s()) h.fault_after_ns = secondsToNs(c.fault_after_s());
  if (c.has_control_timeout_s()) h.control_timeout_ns = secondsToNs(c.control_timeout_s());
  if (c.has_arm_timeout_s()) h.arm_timeout_ns = secondsToNs(c.arm_timeout_s());
  return h;
}

JointLimits limitsFrom(const proto::HwBridgeConfig& c, const proto::ArmParams& params) {
  JointLimits l = JointLimits::fromParams(params);
  Limits r;
  *r.mutable_q_min_rad() = c.q_min_rad();
  *r.mutable_q_max_rad() = c.q_max_rad();
  *r.mutable_qd_max_radps() = c.qd_max_radps();
  *r.mutable_tau_max_nm() = c.tau_max_nm();
  std::string err;
  if (!l.tighten(r, err)) {
    // tighten() names fields as "limits.<field>"; here they are arm.bridge.<field>.
    if (err.rfind("limits.", 0) == 0) err.erase(0, 7);
    throw std::invalid_argument("arm.bridge." + err);
  }
  return l;
}

std::uint16_t controlPortFrom(const proto::HwBridgeConfig& c) {
  // TTSIM_HWB_PORT_FILE overrides the file (parallel sessions, tests). It only says where to
  // connect; a replay never connects, so nothing recorded depends on it.
  const char* env = std::getenv("TTSIM_HWB_PORT_FILE");
  const std::string file = env && *env ? std::string(env) : c.control_port_file();
  if (file.empty()) return static_cast<std::uint16_t>(c.control_port());
  std::ifstream f(file);
  unsigned port = 0;
  if (!(f >> port) || port == 0 || port > 65535) {
    throw std::runtime_error("arm.bridge.control_port_file = \"" + file +
                             "\": expected a file starting with the agent's TCP port "
                             "(wam_emulator --port-file writes one)");
  }
  return static_cast<std::uint16_t>(port);
}

std::unique_ptr<BridgeArm> makeBridgeArm(const std::string& name, const proto::HwBridgeConfig& c,
                                         const proto::ArmParams& params,
                                         std::shared_ptr<HilSessionStats> stats) {
  BridgeArmConfig bc;
  bc.params = params;
  bc.limits = limitsFrom(c, params);
  if (c.has_segment_points()) bc.segment_points = c.segment_points();
  const std::string agent = c.has_agent_host() ? c.agent_host() : "127.0.0.1";
  const std::string bind = c.has_bind_host() ? c.bind_host() : "127.0.0.1";
  const HostConfig hc = hostConfigFrom(c);
  const bool tighten = c.q_min_rad_size() || c.q_max_rad_size() || c.qd_max_radps_size() ||
                       c.tau_max_nm_size();
  const Limits agent_limits = bc.limits.toProto();
  HilSessionStats* raw = stats.get();
  LinkFactory factory = [c, agent, bind, hc, tighten, agent_limits, raw]() {
    const std::uint16_t port = controlPortFrom(c);
    LinkFactory sockets = socketLinkFactory(agent, port, bind, hc, raw, tighten ? &agent_limits : nullptr);
    return sockets();
  };
  return std::make_unique<BridgeArm>(name, std::move(bc), std::move(factory), std::move(stats));
}

}  // namespace ttsim::hwb
