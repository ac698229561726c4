#include "engine/time.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace ttsim {
namespace {

TEST(PeriodicGrid, TimesComeFromTheIndexNotAccumulation) {
  const PeriodicGrid g60(60);
  EXPECT_EQ(g60.time(0), 0);
  EXPECT_EQ(g60.time(1), 16'666'666);       // floor(1e9/60)
  EXPECT_EQ(g60.time(2), 33'333'333);
  EXPECT_EQ(g60.time(3), 50'000'000);       // exact: no drift from 16'666'666·3
  EXPECT_EQ(g60.time(60 * 3600), 3600 * kNsPerSecond);  // one hour later, still exact
  EXPECT_FALSE(g60.exact());
  EXPECT_TRUE(PeriodicGrid(500).exact());
}

TEST(PeriodicGrid, SixtyAndFiveHundredHzCoincideExactlyEveryTwentiethOfASecond) {
  const PeriodicGrid g60(60), g500(500);
  std::set<TimeNs> t60, t500;
  for (int k = 0; k <= 60 * 10; ++k) t60.insert(g60.time(k));
  for (int k = 0; k <= 500 * 10; ++k) t500.insert(g500.time(k));
  std::set<TimeNs> common;
  for (TimeNs t : t60) {
    if (t500.count(t)) common.insert(t);
  }
  // lcm(1/60, 1/500) = 1/20 s: 201 coincidences over 10 s (including t = 0 and 10 s).
  ASSERT_EQ(common.size(), 201u);
  TimeNs k = 0;
  for (TimeNs t : common) EXPECT_EQ(t, (k++) * 50'000'000);
}

TEST(PeriodicGrid, RationalRatesAndOffsets) {
  const PeriodicGrid g(1000, 3, 7);  // 333.33 Hz, offset 7 ns: period 3 ms exactly
  EXPECT_EQ(g.time(0), 7);
  EXPECT_EQ(g.time(5), 7 + 15'000'000);
  EXPECT_TRUE(g.exact());
}

TEST(PeriodicGrid, FirstIndexAtOrAfterInvertsTime) {
  for (std::uint64_t rate : {60u, 500u, 37u, 1000u, 7u}) {
    const PeriodicGrid g(rate, 1, 123);
    for (std::int64_t k = 0; k < 200; ++k) {
      const TimeNs t = g.time(k);
      EXPECT_EQ(g.firstIndexAtOrAfter(t), k) << rate;
      EXPECT_EQ(g.firstIndexAtOrAfter(t + 1), k + 1) << rate;
      EXPECT_LE(g.firstIndexAtOrAfter(t - 1), k);
    }
  }
}

TEST(PeriodicGrid, RejectsBadRates) {
  EXPECT_THROW(PeriodicGrid(0), std::invalid_argument);
  EXPECT_THROW(PeriodicGrid(2'000'000'000), std::invalid_argument);  // period below 1 ns
}

TEST(Time, ConversionsRoundAndCeil) {
  EXPECT_EQ(secondsToNs(0.0167), 16'700'000);
  EXPECT_EQ(secondsToNs(-1.5), -1'500'000'000);
  EXPECT_EQ(ceilToNs(1.0000000001), 1'000'000'001);
  EXPECT_EQ(ceilToNs(0.5), 500'000'000);
  EXPECT_THROW(secondsToNs(std::nan("")), std::invalid_argument);
  EXPECT_THROW(ceilToNs(1e300), std::invalid_argument);
}

}  // namespace
}  // namespace ttsim
