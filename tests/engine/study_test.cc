// Studies: determinism, parallel runs, resume after a kill, replay.
#include "engine/study.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "apps/builder.h"
#include "engine/recorder.h"

namespace ttsim {
namespace {

using ::testing::HasSubstr;

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

LoadedScenario scenario() { return loadDefaultScenario(app::validationEnv()); }

StudyResult run(std::uint64_t seed, std::uint32_t trials, const std::string& dir = "") {
  if (!dir.empty()) std::filesystem::remove_all(dir);
  StudyOptions o;
  o.seed = seed;
  o.max_trials = trials;
  o.out_dir = dir;
  return runStudy(scenario(), app::simulationBuilder(), o);
}

TEST(Study, SameSeedSameDigestOtherSeedOtherDigest) {
  const auto a = run(7, 30), b = run(7, 30), c = run(8, 30);
  EXPECT_EQ(a.digest_hex, b.digest_hex);
  EXPECT_NE(a.digest_hex, c.digest_hex);
  EXPECT_EQ(a.summary.trials(), 30u);
}

TEST(Study, ParallelRunsEqualSerialRuns) {
  const std::vector<std::uint64_t> seeds = {1, 2, 3, 4};
  std::vector<std::string> serial, parallel(seeds.size());
  for (auto s : seeds) serial.push_back(run(s, 20).digest_hex);
  std::vector<std::thread> th;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    th.emplace_back([&, i] { parallel[i] = run(seeds[i], 20).digest_hex; });
  }
  for (auto& t : th) t.join();
  EXPECT_EQ(serial, parallel);
}

TEST(Study, OutputsAgreeWithEachOther) {
  const std::string dir = testing::TempDir() + "/study_outputs";
  const auto r = run(3, 25, dir);
  const auto log = readLog(dir + "/log.ttlog");
  ASSERT_EQ(log.records.size(), 26u);  // manifest + 25 trials
  EXPECT_EQ(log.records[0].manifest().seed(), 3u);
  EXPECT_EQ(log.records[0].manifest().scenario_sha256(), scenario().sha256);
  // trials.csv: header + one row per trial, digests as in the log.
  std::istringstream csv(slurp(dir + "/trials.csv"));
  std::string line;
  std::getline(csv, line);
  int rows = 0;
  while (std::getline(csv, line)) {
    EXPECT_THAT(line, HasSubstr(Sha256::hex(log.records[rows + 1].trial().digest())));
    ++rows;
  }
  EXPECT_EQ(rows, 25);
  EXPECT_THAT(slurp(dir + "/summary.json"), HasSubstr("\"digest\": \"" + r.digest_hex + "\""));
}

// A study stopped after k trials (as a kill would), with a torn record at the end of the
// log and a torn row in trials.csv, resumes to the digest and bytes of an uninterrupted run.
TEST(Study, ResumeAfterAKillReachesTheUninterruptedDigest) {
  const std::string full = testing::TempDir() + "/study_full";
  const std::string cut = testing::TempDir() + "/study_cut";
  const auto whole = run(5, 40, full);
  std::filesystem::remove_all(cut);

  StudyOptions o;
  o.seed = 5;
  o.max_trials = 40;
  o.out_dir = cut;
  o.stop_after = 17;
  const auto partial = runStudy(scenario(), app::simulationBuilder(), o);
  EXPECT_FALSE(partial.completed);
  {
    std::ofstream log(cut + "/log.ttlog", std::ios::app | std::ios::binary);
    log << std::string("\x54\x54\x43\x52\x7f\x01\x02", 7);  // a record cut short
    std::ofstream csv(cut + "/trials.csv", std::ios::app);
    csv << "17,main,NOT_RET";
  }
  StudyOptions ro;
  const auto resumed = resumeStudy(cut, app::simulationBuilder(), app::validationEnv(), ro);
  EXPECT_TRUE(resumed.completed);
  EXPECT_EQ(resumed.digest_hex, whole.digest_hex);
  EXPECT_EQ(slurp(cut + "/trials.csv"), slurp(full + "/trials.csv"));
  EXPECT_EQ(slurp(cut + "/log.ttlog"), slurp(full + "/log.ttlog"));
  EXPECT_EQ(resumed.summary.trials(), 40u);
  EXPECT_EQ(resumed.summary.mean_landing_error_m(), whole.summary.mean_landing_error_m());
}

TEST(Replay, ARecordedRunReplaysIdentically) {
  const std::string dir = testing::TempDir() + "/replay_ok";
  run(11, 15, dir);
  const auto r = replayLog(dir + "/log.ttlog", app::simulationBuilder(), app::validationEnv());
  EXPECT_TRUE(r.identical) << r.message;
  EXPECT_EQ(r.trials_compared, 15u);
}

TEST(Replay, ADivergenceIsReportedAtTheFirstDifferingTrial) {
  const std::string dir = testing::TempDir() + "/replay_bad";
  run(11, 15, dir);
  // Rewrite the log with trial 6's record altered, as if another build had produced it.
  auto log = readLog(dir + "/log.ttlog");
  auto w = LogWriter::create(dir + "/log.ttlog");
  for (auto& rec : log.records) {
    if (rec.has_trial() && rec.trial().index() == 6) {
      std::string d = rec.trial().digest();
      d[0] ^= 1;
      rec.mutable_trial()->set_digest(d);
    }
    w.append(rec);
  }
  const auto r = replayLog(dir + "/log.ttlog", app::simulationBuilder(), app::validationEnv());
  EXPECT_FALSE(r.identical);
  EXPECT_EQ(r.trials_compared, 7u);
  EXPECT_THAT(r.message, HasSubstr("first divergence in trial 6"));
}

TEST(Replay, ATruncatedLogReplaysItsCompleteTrials) {
  const std::string dir = testing::TempDir() + "/replay_trunc";
  run(2, 10, dir);
  std::string bytes = slurp(dir + "/log.ttlog");
  bytes.resize(bytes.size() - 5);
  std::ofstream(dir + "/log.ttlog", std::ios::binary | std::ios::trunc) << bytes;
  const auto r = replayLog(dir + "/log.ttlog", app::simulationBuilder(), app::validationEnv());
  EXPECT_TRUE(r.identical) << r.message;
  EXPECT_EQ(r.trials_compared, 9u);
  EXPECT_THAT(r.message, HasSubstr("file ends inside a record"));
}

}  // namespace
}  // namespace ttsim

namespace ttsim {
namespace {

// A paced scenario runs no faster than the wall clock, reports its cycle statistics, and has
// the digest of the same scenario run unpaced (the pacer's ticks are ordinary events).
TEST(Realtime, PacedRunFollowsTheWallClockWithTheUnpacedDigest) {
  const auto sc = loadScenarioText(
      "schema_version: 1\nengine { trial_timeout_s: 0.25 }\n"
      "launcher { flight_time_s { min: 0.5 max: 0.6 } }\n"
      "study { phase { name: \"main\" trials: 2 } }\nrealtime { enabled: true rate_hz: 100 }\n",
      "paced", app::validationEnv());
  StudyOptions o;
  o.seed = 4;
  const auto t0 = std::chrono::steady_clock::now();
  const auto paced = runStudy(sc, app::simulationBuilder(), o);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  o.pace = false;
  const auto unpaced = runStudy(sc, app::simulationBuilder(), o);
  EXPECT_EQ(paced.digest_hex, unpaced.digest_hex);
  EXPECT_GE(wall, 0.45);  // two trials of 0.25 s simulated time, the first tick at t = 0
  ASSERT_TRUE(paced.summary.has_realtime());
  EXPECT_EQ(paced.summary.realtime().cycles(), 2u * 24u);
  EXPECT_FALSE(unpaced.summary.has_realtime());
}

}  // namespace
}  // namespace ttsim
