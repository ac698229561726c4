// wam_emulator: the robot side of the hardware bridge on loopback (DESIGN.md CLI contract).
// It runs the same WamAgent (shield, timeout ladder, session state machine) that would run
// beside libbarrett on the WAM's computer, over the Simbody WAM or a mirror plant, paced at
// 500 Hz by absolute release points. Optional --impair-in/--impair-out put a seeded fault
// proxy on each direction of its UDP socket.
//
// Exit codes: 0 success, 1 failure at run time, 2 bad flags.
#include <sched.h>
#include <sys/mman.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>

#include "engine/pacer.h"
#include "engine/rng.h"
#include "hw_bridge/agent.h"
#include "hw_bridge/emulator_plant.h"
#include "hw_bridge/fault_proxy.h"
#include "hw_bridge/transport.h"
#include "hw_bridge/wire.h"
#include "models/arm/arm_params.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

}  // namespace

int main(int argc, char** argv) {
  using namespace ttsim;
  using namespace ttsim::hwb;
  CLI::App app{"wam_emulator — the robot side of the ttsim hardware bridge (hw_bridge/PROTOCOL.md)"};
  std::string bind = "127.0.0.1", plant_name = "simbody", port_file, impair_in, impair_out;
  std::uint16_t control_port = 0, udp_port = 0;
  double duration_s = 0.0, hold_after_ms = 20.0, idle_after_ms = 500.0, start_guard_ms = 250.0;
  std::uint64_t seed = 1;
  bool quiet = false;
  int rt_priority = 0;
  app.add_option("--bind", bind, "IPv4 address to listen on")->capture_default_str();
  app.add_option("--control-port", control_port, "TCP control port (0: ephemeral)")->capture_default_str();
  app.add_option("--udp-port", udp_port, "UDP cyclic port (0: ephemeral)")->capture_default_str();
  app.add_option("--plant", plant_name, "simbody (the Simbody WAM at 500 Hz) or mirror (state = command)")
      ->check(CLI::IsMember({"simbody", "mirror"}))
      ->capture_default_str();
  app.add_option("--port-file", port_file, "write 'CONTROL_PORT UDP_PORT' here once listening");
  app.add_option("--duration-s", duration_s, "stop after this long (0: until SIGINT/SIGTERM)")
      ->check(CLI::Range(0.0, 1e7));
  app.add_option("--hold-after-ms", hold_after_ms, "HOLD after this long without a fresh CMD")
      ->check(CLI::Range(2.0, 10000.0))->capture_default_str();
  app.add_option("--idle-after-ms", idle_after_ms, "IDLE after this long in HOLD")
      ->check(CLI::Range(2.0, 600000.0))->capture_default_str();
  app.add_option("--start-guard-ms", start_guard_ms, "no ARM within this long of HELLO")
      ->check(CLI::Range(0.0, 60000.0))->capture_default_str();
  app.add_option("--impair-in", impair_in, "fault proxy on received datagrams, e.g. loss=0.01,delay_ms=2");
  app.add_option("--impair-out", impair_out, "fault proxy on sent datagrams");
  app.add_option("--seed", seed, "seed of the fault proxies and session ids")->capture_default_str();
  app.add_flag("--quiet", quiet, "no report at exit");
  app.add_option("--rt-priority", rt_priority,
                 "run the loop SCHED_FIFO at this priority with memory locked (0: normal)")
      ->check(CLI::Range(0, 99));
  app.footer("Exit codes: 0 success, 1 run failed, 2 bad flags.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  std::unique_ptr<FaultProxy> proxy_in, proxy_out;
  try {
    if (!impair_in.empty()) {
      proxy_in = std::make_unique<FaultProxy>(parseImpairment(impair_in),
                                              RngStream(seed, "wam_emulator", "impair_in", 0));
    }
    if (!impair_out.empty()) {
      proxy_out = std::make_unique<FaultProxy>(parseImpairment(impair_out),
                                               RngStream(seed, "wam_emulator", "impair_out", 0));
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "wam_emulator: %s\n", e.what());
    return 2;
  }

  try {
    const TimeNs period = kNsPerSecond / 500;
    auto ticks = [&](double ms) {
      return static_cast<std::uint32_t>(std::max(1.0, std::round(ms * 1e6 / period)));
    };
    AgentConfig cfg;
    cfg.limits = JointLimits::fromParams(arm::wam7wParams());
    cfg.hold_after_ticks = ticks(hold_after_ms);
    cfg.idle_after_ticks = ticks(idle_after_ms);
    cfg.start_guard_ticks = static_cast<std::uint32_t>(std::round(start_guard_ms * 1e6 / period));
    cfg.session_seed = static_cast<std::uint32_t>(seed);
    Vector7d rest;
    for (int i = 0; i < kDof; ++i) rest[i] = arm::wam7wParams().rest_q_rad(i);
    std::unique_ptr<AgentPlant> plant;
    if (plant_name == "mirror") {
      plant = std::make_unique<MirrorPlant>(rest);
    } else {
      plant = std::make_unique<SimbodyPlant>(rest);
    }

    if (rt_priority > 0) {
      // As a WAM control loop runs: real-time FIFO, no page faults in the loop.
      sched_param sp{};
      sp.sched_priority = rt_priority;
      if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0 || mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
        std::fprintf(stderr, "wam_emulator: --rt-priority %d: not permitted here; running normally\n",
                     rt_priority);
      }
    }
    MonotonicClock clock;
    UdpPort udp(bind, udp_port);
    TcpListener listener(bind, control_port);
    ImpairedPort port(udp, clock, proxy_out.get(), proxy_in.get());
    WamAgent agent(cfg, *plant, port);
    agent.udp_port = udp.localPort();
    std::string peer = bind;
    agent.on_hello = [&](std::uint16_t host_port) { udp.connectTo(peer, host_port); };
    if (!port_file.empty()) {
      std::ofstream f(port_file + ".tmp");
      f << listener.localPort() << " " << udp.localPort() << "\n";
      f.close();
      std::rename((port_file + ".tmp").c_str(), port_file.c_str());
    }
    if (!quiet) {
      std::printf("wam_emulator: plant %s, control tcp %s:%u, cyclic udp %s:%u\n",
                  plant->name().c_str(), bind.c_str(), listener.localPort(), bind.c_str(),
                  udp.localPort());
      std::fflush(stdout);
    }
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);

    RealtimePacer pacer(clock, period);
    pacer.start();
    const auto max_cycles = duration_s > 0 ? static_cast<std::int64_t>(duration_s * 500) : -1;
    std::int64_t cycles = 0;
    std::uint32_t max_cycle_us = 0;
    while (!g_stop && (max_cycles < 0 || cycles < max_cycles)) {
      const TimeNs t0 = clock.now();
      if (auto ch = listener.accept()) {
        peer = ch->peerHost();
        agent.attachControl(std::move(ch));
      }
      agent.tick(t0);
      const auto used = static_cast<std::uint32_t>((clock.now() - t0) / 1000);
      max_cycle_us = std::max(max_cycle_us, used);
      agent.setLoopStats(max_cycle_us, static_cast<std::uint32_t>(pacer.report().missed_releases));
      pacer.wait();
      ++cycles;
    }
    if (!quiet) {
      const Status s = agent.status();
      std::printf("wam_emulator: %s\n", pacer.report().str().c_str());
      std::printf("wam_emulator: mode %s, %llu states sent, %llu commands applied, %llu holds, "
                  "drops stale %llu corrupt %llu bad-session %llu rejected %llu, non-finite %llu\n",
                  AgentMode_Name(s.mode()).c_str(), static_cast<unsigned long long>(s.states_sent()),
                  static_cast<unsigned long long>(s.cmds_applied()),
                  static_cast<unsigned long long>(s.hold_entries()),
                  static_cast<unsigned long long>(s.drops().stale()),
                  static_cast<unsigned long long>(s.drops().corrupt()),
                  static_cast<unsigned long long>(s.drops().bad_session()),
                  static_cast<unsigned long long>(s.drops().rejected()),
                  static_cast<unsigned long long>(s.nonfinite_rejects()));
      for (const auto& t : agent.transitions()) {
        std::printf("  tick %lld: %s -> %s (%s)\n", static_cast<long long>(t.tick),
                    AgentMode_Name(t.from).c_str(), AgentMode_Name(t.to).c_str(),
                    FaultCode_Name(t.fault).c_str());
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wam_emulator: %s\n", e.what());
    return 1;
  }
}
