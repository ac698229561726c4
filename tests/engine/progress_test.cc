#include "engine/progress.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace ttsim {
namespace {

TEST(ProgressBar, RendersCountRateAndEta) {
  EXPECT_EQ(ProgressBar::render("run", 25, 100, 5.0, 20),
            "run [#####...............] 25/100  5.0 trials/s  ETA 15s");
  EXPECT_EQ(ProgressBar::render("run", 100, 100, 10.0, 10), "run [##########] 100/100  10.0 trials/s");
}

TEST(ProgressBar, SilentWhenNotATerminal) {
  char buf[256] = {0};
  std::FILE* f = fmemopen(buf, sizeof buf, "w");
  ProgressBar bar(f, /*enabled=*/false, "run");
  bar.update(5, 10);
  bar.update(10, 10);
  bar.finish();
  std::fclose(f);
  EXPECT_EQ(std::string(buf), "");
}

}  // namespace
}  // namespace ttsim
