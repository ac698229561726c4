// Real-time pacing for hardware-in-the-loop sessions.
//
// Release points are absolute: t0 + k·period on a monotonic clock, never "now + period",
// so sleep error does not accumulate (the ArduPilot drift). After an overrun the pacer
// skips the release points already missed instead of running them back to back.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/time.h"

namespace ttsim {

/// The pacer's view of time; tests inject a manual clock.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual TimeNs now() = 0;
  /// Block until now() >= t (may return late, never early).
  virtual void sleepUntil(TimeNs t) = 0;
};

/// CLOCK_MONOTONIC with absolute clock_nanosleep.
class MonotonicClock final : public Clock {
 public:
  TimeNs now() override;
  void sleepUntil(TimeNs t) override;
};

/// A fixed-resolution histogram of durations (1 µs bins up to 50 ms, exact min/max/mean),
/// so a long session's percentiles cost no allocation in the loop.
class DurationStats {
 public:
  DurationStats();
  void add(TimeNs d);
  std::uint64_t count() const { return n_; }
  TimeNs min() const { return n_ ? min_ : 0; }
  TimeNs max() const { return n_ ? max_ : 0; }
  double mean() const { return n_ ? static_cast<double>(sum_) / static_cast<double>(n_) : 0.0; }
  /// q in [0, 1]; resolution 1 µs (exact for values beyond the histogram: the max).
  TimeNs quantile(double q) const;

 private:
  static constexpr TimeNs kBinNs = 1000;
  static constexpr std::size_t kBins = 50000;
  std::vector<std::uint32_t> bins_;
  std::uint64_t overflow_ = 0;
  std::uint64_t n_ = 0;
  TimeNs min_ = 0, max_ = 0;
  __int128 sum_ = 0;
};

class RealtimePacer {
 public:
  /// @throws std::invalid_argument if period_ns <= 0.
  RealtimePacer(Clock& clock, TimeNs period_ns);

  /// Set release point 0 to now. `keep_stats` continues the report across restarts (one
  /// report for all trials of a session).
  void start(bool keep_stats = false);
  /// End the current cycle and sleep to the next release point. Returns the index k of the
  /// release point reached (consecutive unless release points were skipped after an overrun).
  std::int64_t wait();

  struct Report {
    std::uint64_t cycles = 0;
    std::uint64_t overruns = 0;          ///< cycles whose work ran past the next release
    std::uint64_t missed_releases = 0;   ///< release points skipped
    DurationStats work;                  ///< release → wait() call (the loop's work)
    DurationStats lateness;              ///< wake-up after the release point
    std::string str() const;
  };
  const Report& report() const { return report_; }
  TimeNs period() const { return period_; }

 private:
  Clock& clock_;
  TimeNs period_;
  TimeNs t0_ = 0;
  std::int64_t k_ = 0;
  TimeNs release_ = 0;  // time the current cycle was released (woke)
  Report report_;
};

}  // namespace ttsim
