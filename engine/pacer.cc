#include "engine/pacer.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cerrno>
#include <sstream>
#include <stdexcept>

namespace ttsim {

TimeNs MonotonicClock::now() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

void MonotonicClock::sleepUntil(TimeNs t) {
  timespec ts;
  ts.tv_sec = t / kNsPerSecond;
  ts.tv_nsec = t % kNsPerSecond;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

DurationStats::DurationStats() : bins_(kBins, 0) {}

void DurationStats::add(TimeNs d) {
  if (d < 0) d = 0;
  const auto b = static_cast<std::size_t>(d / kBinNs);
  if (b < kBins) {
    ++bins_[b];
  } else {
    ++overflow_;
  }
  if (n_ == 0 || d < min_) min_ = d;
  if (n_ == 0 || d > max_) max_ = d;
  sum_ += d;
  ++n_;
}

TimeNs DurationStats::quantile(double q) const {
  if (n_ == 0) return 0;
  const auto target = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n_)));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < kBins; ++b) {
    seen += bins_[b];
    if (seen >= std::max<std::uint64_t>(target, 1)) {
      // Upper edge of the bin, clamped to the observed range.
      return std::clamp<TimeNs>(static_cast<TimeNs>(b + 1) * kBinNs, min_, max_);
    }
  }
  return max_;
}

RealtimePacer::RealtimePacer(Clock& clock, TimeNs period_ns) : clock_(clock), period_(period_ns) {
  if (period_ns <= 0) throw std::invalid_argument("pacer period must be positive");
}

void RealtimePacer::start(bool keep_stats) {
  t0_ = clock_.now();
  k_ = 0;
  release_ = t0_;
  if (!keep_stats) report_ = Report{};
}

std::int64_t RealtimePacer::wait() {
  const TimeNs now = clock_.now();
  report_.work.add(now - release_);
  ++report_.cycles;
  std::int64_t next = k_ + 1;
  TimeNs deadline = t0_ + next * period_;
  if (now > deadline) {
    // Overran one or more release points: skip to the first one still ahead.
    ++report_.overruns;
    const std::int64_t behind = (now - t0_) / period_ + 1;
    report_.missed_releases += static_cast<std::uint64_t>(behind - next);
    next = behind;
    deadline = t0_ + next * period_;
  }
  clock_.sleepUntil(deadline);
  const TimeNs woke = clock_.now();
  report_.lateness.add(woke - deadline);
  release_ = woke;
  k_ = next;
  return k_;
}

std::string RealtimePacer::Report::str() const {
  std::ostringstream os;
  auto us = [](double ns) { return ns / 1000.0; };
  os << cycles << " cycles, " << overruns << " overruns, " << missed_releases
     << " missed release points; work us min/mean/p99/max " << us(work.min()) << "/"
     << us(work.mean()) << "/" << us(work.quantile(0.99)) << "/" << us(work.max())
     << "; wake-up lateness us min/mean/p99/max " << us(lateness.min()) << "/"
     << us(lateness.mean()) << "/" << us(lateness.quantile(0.99)) << "/" << us(lateness.max());
  return os.str();
}

}  // namespace ttsim
