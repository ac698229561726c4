// A seeded fault-injection proxy for one direction of the cyclic link (hil_style.md A.11.4).
// In-process it sits in a MemoryPipe (manual-time tests); wam_emulator --impair puts one on
// each direction of its real UDP socket (soak tests on loopback).
//
// Per datagram, in this order: blackout window → Bernoulli loss → Gilbert–Elliott burst
// loss (good→bad with p, bad→good with r, everything lost while bad) → scripted drops →
// duplication → corruption (one random bit flipped; the CRC must catch it) → clock skew
// (send_time_ns rescaled, CRC recomputed) → delay + jitter (+ reorder gap). Randomness only
// from the RngStream it is given, so a seed fixes every decision; each one is counted.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/rng.h"
#include "engine/time.h"

namespace ttsim::hwb {

struct Blackout {
  TimeNs start_ns = 0;
  TimeNs duration_ns = 0;
};

struct ImpairmentConfig {
  TimeNs delay_ns = 0;            ///< fixed one-way delay
  TimeNs jitter_ns = 0;           ///< + uniform [0, jitter) (or |N(0, jitter)| if normal)
  bool jitter_normal = false;
  double loss = 0.0;              ///< Bernoulli loss probability
  double burst_p = 0.0;           ///< Gilbert–Elliott: P(good → bad) per datagram
  double burst_r = 1.0;           ///< P(bad → good) per datagram
  double reorder = 0.0;           ///< probability of an extra reorder_gap delay
  TimeNs reorder_gap_ns = 0;
  double duplicate = 0.0;         ///< probability of sending a datagram twice
  double corrupt = 0.0;           ///< probability of flipping one bit
  double skew_ppm = 0.0;          ///< rescale send_time_ns by (1 + skew·1e-6) about the first
  std::vector<Blackout> blackouts;
};

/// Parse "delay_ms=6,jitter_ms=1,loss=0.01,burst_p=0.001,burst_r=0.5,reorder=0.01,
/// reorder_gap_ms=3,duplicate=0.01,corrupt=0.01,skew_ppm=100,blackout=T_ms+D_ms,normal".
/// @throws std::invalid_argument naming the key and value on a bad entry.
ImpairmentConfig parseImpairment(const std::string& text);

struct ProxyCounters {
  std::uint64_t in = 0, out = 0;
  std::uint64_t blackout = 0, lost = 0, burst_lost = 0, scripted = 0;
  std::uint64_t duplicated = 0, corrupted = 0, reordered = 0, skewed = 0;
};

class FaultProxy {
 public:
  struct Out {
    TimeNs delay_ns;
    std::string bytes;
  };
  /// @throws std::invalid_argument on probabilities outside [0, 1] or negative times.
  FaultProxy(ImpairmentConfig config, RngStream rng);

  /// What leaves the proxy for one datagram entering it at `now_ns`, with each copy's delay.
  std::vector<Out> process(const std::string& bytes, TimeNs now_ns);

  /// Drop the next `n` datagrams (a scripted burst).
  void dropNext(std::uint32_t n) { drop_next_ += n; }
  void setConfig(ImpairmentConfig config);
  const ImpairmentConfig& config() const { return config_; }
  const ProxyCounters& counters() const { return counters_; }

 private:
  ImpairmentConfig config_;
  RngStream rng_;
  bool bad_ = false;
  std::uint32_t drop_next_ = 0;
  bool have_skew_origin_ = false;
  TimeNs skew_origin_ = 0;
  ProxyCounters counters_;
};

}  // namespace ttsim::hwb

#include <deque>
#include <memory>

#include "hw_bridge/transport.h"

namespace ttsim::hwb {

/// A DatagramPort seen through a proxy per direction (either may be null): what the proxy
/// delays is queued and released when due (checked at every send, recv and wait).
class ImpairedPort final : public DatagramPort {
 public:
  ImpairedPort(DatagramPort& inner, Clock& clock, FaultProxy* outgoing, FaultProxy* incoming);
  void send(const std::string& bytes) override;
  bool recv(std::string& out) override;
  bool wait(TimeNs until_ns) override;

 private:
  struct Item {
    TimeNs at;
    std::string bytes;
  };
  void flush();
  static void insert(std::deque<Item>& q, TimeNs at, std::string bytes);
  DatagramPort& inner_;
  Clock& clock_;
  FaultProxy* out_;
  FaultProxy* in_;
  std::deque<Item> out_q_, in_q_;
};

}  // namespace ttsim::hwb
