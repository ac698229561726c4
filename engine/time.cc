#include "engine/time.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ttsim {
namespace {

void checkRange(double t_s) {
  // 9.2e9 s is the int64 ns limit; stay well inside it.
  if (!std::isfinite(t_s) || std::fabs(t_s) > 9.0e9) {
    throw std::invalid_argument("time " + std::to_string(t_s) +
                                " s is not finite or outside the int64 nanosecond timeline");
  }
}

}  // namespace

TimeNs secondsToNs(double t_s) {
  checkRange(t_s);
  return static_cast<TimeNs>(std::llround(t_s * 1e9));
}

TimeNs ceilToNs(double t_s) {
  checkRange(t_s);
  // t_s·1e9 is rounded once; ceil of that is the tick. A state event exactly on a tick
  // (to double precision) lands on that tick.
  return static_cast<TimeNs>(std::ceil(t_s * 1e9));
}

PeriodicGrid::PeriodicGrid(std::uint64_t rate_num, std::uint64_t rate_den, TimeNs offset_ns)
    : num_(rate_num), den_(rate_den), offset_(offset_ns) {
  if (num_ == 0 || den_ == 0) {
    throw std::invalid_argument("periodic rate " + std::to_string(num_) + "/" +
                                std::to_string(den_) + " Hz: expected a positive rate");
  }
  if (static_cast<__int128>(kNsPerSecond) * den_ < static_cast<__int128>(num_)) {
    throw std::invalid_argument("periodic rate " + std::to_string(num_) + "/" +
                                std::to_string(den_) +
                                " Hz: period below the 1 ns timeline resolution");
  }
}

TimeNs PeriodicGrid::time(std::int64_t k) const {
  const __int128 num = static_cast<__int128>(k) * kNsPerSecond * den_;
  return offset_ + static_cast<TimeNs>(num / num_);
}

std::int64_t PeriodicGrid::firstIndexAtOrAfter(TimeNs t) const {
  if (t <= offset_) return 0;
  // time(k) >= t  <=>  floor(k·P) >= t - offset  <=>  k·1e9·den >= (t - offset)·num
  const __int128 rhs = static_cast<__int128>(t - offset_) * num_;
  const __int128 per = static_cast<__int128>(kNsPerSecond) * den_;
  return static_cast<std::int64_t>((rhs + per - 1) / per);
}

}  // namespace ttsim
