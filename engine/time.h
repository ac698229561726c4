// The engine's timeline: int64 nanoseconds, and periodic grids computed from their index.
#pragma once

#include <cstdint>
#include <limits>

namespace ttsim {

/// A point or span on the engine timeline, in integer nanoseconds.
using TimeNs = std::int64_t;

inline constexpr TimeNs kNsPerSecond = 1'000'000'000;
inline constexpr TimeNs kTimeNever = std::numeric_limits<TimeNs>::max();

/// Seconds (physics time) to the nearest nanosecond, ties away from zero.
/// @throws std::invalid_argument if `t_s` is not finite or out of the int64 ns range.
TimeNs secondsToNs(double t_s);

/// The first tick at or after a physics time: ceil(t_s · 1e9). A state event found at exact
/// time t* is ordered into the queue at this tick (it happened after every earlier tick).
/// @throws std::invalid_argument if `t_s` is not finite or out of range.
TimeNs ceilToNs(double t_s);

/// Nanoseconds to seconds (exact for |t| < 2^53 ns ≈ 104 days).
inline double nsToSeconds(TimeNs t_ns) { return static_cast<double>(t_ns) * 1e-9; }

/// A periodic source at `rate_num/rate_den` Hz with an offset. Its k-th time is
///   t_k = offset + floor(k · 1e9 · rate_den / rate_num)
/// computed in 128-bit integers from k, never by accumulation, so grids that coincide
/// mathematically (every 1/20 s for 60 Hz and 500 Hz) coincide exactly.
class PeriodicGrid {
 public:
  /// @throws std::invalid_argument if the rate is zero or its period is below 1 ns.
  PeriodicGrid(std::uint64_t rate_num, std::uint64_t rate_den = 1, TimeNs offset_ns = 0);

  /// Time of the k-th tick (k >= 0).
  TimeNs time(std::int64_t k) const;
  /// Smallest k with time(k) >= t.
  std::int64_t firstIndexAtOrAfter(TimeNs t) const;
  /// True if every tick falls on an integer nanosecond exactly (1e9·den divisible by num).
  bool exact() const { return (kNsPerSecond * static_cast<__int128>(den_)) % num_ == 0; }

  std::uint64_t rateNum() const { return num_; }
  std::uint64_t rateDen() const { return den_; }
  TimeNs offset() const { return offset_; }

 private:
  std::uint64_t num_;
  std::uint64_t den_;
  TimeNs offset_;
};

}  // namespace ttsim
