// The real-time pacer, driven by a manual clock.
#include "engine/pacer.h"

#include <gtest/gtest.h>

namespace ttsim {
namespace {

// A clock that only moves when told; sleepUntil jumps to the deadline plus a scripted
// wake-up lateness.
class ManualClock : public Clock {
 public:
  TimeNs now() override { return t_; }
  void sleepUntil(TimeNs t) override {
    sleeps.push_back(t);
    if (t > t_) t_ = t;
    t_ += late_ns;
  }
  void work(TimeNs d) { t_ += d; }
  TimeNs t_ = 1'000'000'000;
  TimeNs late_ns = 0;
  std::vector<TimeNs> sleeps;
};

TEST(Pacer, DeadlinesAreAbsoluteSoLatenessDoesNotAccumulate) {
  ManualClock clk;
  RealtimePacer p(clk, 2'000'000);
  p.start();
  clk.late_ns = 30'000;  // every wake-up 30 µs late
  for (int k = 1; k <= 1000; ++k) {
    clk.work(500'000);
    EXPECT_EQ(p.wait(), k);
  }
  // The 1000th release point is at t0 + 1000 periods, not t0 + 1000·(period + 30 µs).
  EXPECT_EQ(clk.sleeps.back(), TimeNs{1'000'000'000} + 1000 * TimeNs{2'000'000});
  const auto& r = p.report();
  EXPECT_EQ(r.cycles, 1000u);
  EXPECT_EQ(r.overruns, 0u);
  EXPECT_EQ(r.lateness.min(), 30'000);
  EXPECT_EQ(r.lateness.max(), 30'000);
  // Work: 0.5 ms of work plus the lateness of the previous wake-up counted to the release.
  EXPECT_EQ(r.work.max(), 500'000);
}

TEST(Pacer, AnOverrunSkipsMissedReleasePointsInsteadOfCatchingUp) {
  ManualClock clk;
  RealtimePacer p(clk, 2'000'000);
  p.start();
  clk.work(1'000'000);
  EXPECT_EQ(p.wait(), 1);
  clk.work(7'300'000);  // overruns release points 2, 3, 4 (at 4, 6, 8 ms)
  EXPECT_EQ(p.wait(), 5);  // next release still ahead: 10 ms
  EXPECT_EQ(clk.now(), 1'000'000'000 + 10'000'000);
  clk.work(100'000);
  EXPECT_EQ(p.wait(), 6);
  const auto& r = p.report();
  EXPECT_EQ(r.overruns, 1u);
  EXPECT_EQ(r.missed_releases, 3u);
  EXPECT_EQ(r.work.max(), 7'300'000);
}

TEST(Pacer, CycleStatisticsPercentiles) {
  ManualClock clk;
  RealtimePacer p(clk, 2'000'000);
  p.start();
  for (int k = 0; k < 100; ++k) {
    clk.work(k == 99 ? 1'500'000 : 100'000 + 1000 * k);  // 100..198 µs, one 1.5 ms spike
    p.wait();
  }
  const auto& w = p.report().work;
  EXPECT_EQ(w.min(), 100'000);
  EXPECT_EQ(w.max(), 1'500'000);
  EXPECT_EQ(w.quantile(0.99), 199'000);  // 99th of 100 samples: 198 µs, 1 µs bins (upper edge)
  EXPECT_NEAR(w.mean(), (100'000.0 * 99 + 1000.0 * 98 * 99 / 2 + 1'500'000) / 100, 1e-6);
  EXPECT_NE(p.report().str().find("100 cycles"), std::string::npos);
}

TEST(Pacer, RealClockPacesWithinReason) {
  // One short real run to exercise MonotonicClock; asserts only ordering, not timing.
  MonotonicClock clk;
  RealtimePacer p(clk, 1'000'000);
  p.start();
  const TimeNs t0 = clk.now();
  for (int k = 0; k < 5; ++k) p.wait();
  EXPECT_GE(clk.now() - t0, 4'000'000);  // at least four whole periods elapsed
}

}  // namespace
}  // namespace ttsim
