// Events and their total order.
#pragma once

#include <cstdint>
#include <string_view>

#include "engine/time.h"

namespace ttsim {

/// Fixed phase classes of one instant, in the order they run. Within an instant, a state
/// event (physics reset) is handled before sensors read, sensors before messages are
/// delivered, deliveries before decisions, decisions before actuation, and recording last.
enum class Phase : std::uint8_t {
  kPhysics = 0,   ///< state events of continuous models (bounce, contact), serves
  kSense = 1,     ///< sensors sample the (interpolated) truth
  kDeliver = 2,   ///< delayed messages arrive at their subscribers
  kDecide = 3,    ///< agents and controllers compute
  kActuate = 4,   ///< commands are applied to models
  kRecord = 5,    ///< loggers and referees
};
inline constexpr int kPhaseCount = 6;
std::string_view phaseName(Phase p);

/// The total order of events:
///   (time, microstep, phase, source, seq)
/// - time: integer ns tick.
/// - microstep: 0 for everything scheduled ahead of time. An event scheduled *during* an
///   instant for that same instant keeps the current microstep if its key sorts after the
///   event being handled, and otherwise goes to microstep + 1 (superdense time). The cascade
///   is capped (EngineConfig.max_events_per_instant) to catch Zeno behaviour.
/// - phase: Phase order above.
/// - source: the index of the scheduling component in declaration order (the engine is 0,
///   then the world models in fixed order, then plugins as listed in the scenario).
/// - seq: a per-source counter of scheduled events (never a global insertion counter).
struct EventKey {
  TimeNs time = 0;
  std::uint32_t microstep = 0;
  Phase phase = Phase::kPhysics;
  std::uint32_t source = 0;
  std::uint64_t seq = 0;

  friend bool operator<(const EventKey& a, const EventKey& b) {
    if (a.time != b.time) return a.time < b.time;
    if (a.microstep != b.microstep) return a.microstep < b.microstep;
    if (a.phase != b.phase) return a.phase < b.phase;
    if (a.source != b.source) return a.source < b.source;
    return a.seq < b.seq;
  }
  friend bool operator==(const EventKey& a, const EventKey& b) {
    return !(a < b) && !(b < a);
  }
};

}  // namespace ttsim
