// The closed loop: launcher → ball → (oracle | cameras + EKF) → analytic player → arm →
// racket contact → referee. Short seeded versions of the issue's 1,000-serve studies.
#include <gtest/gtest.h>

#include "apps/builder.h"
#include "engine/study.h"

namespace ttsim {
namespace {

std::string scenarioText(bool oracle, bool drag, int trials, const std::string& player = "") {
  std::string s = R"(schema_version: 1
name: "rally-test"
launcher { mode: PAPER_SIMULATION }
arm {}
)";
  s += "study { phase { name: \"main\" trials: " + std::to_string(trials) + " } }\n";
  s += drag ? "" : "world { ball_model { flight { drag_enabled: false magnus_enabled: false } } }\n";
  if (oracle) {
    s += "oracle {}\n";
  } else {
    s += "cameras { rate_hz: 60 }\nplugin { name: \"ball_ekf\" type: \"ball_ekf\" }\n";
  }
  s += std::string("plugin { name: \"player\" type: \"analytic_player\" config: \"") +
       (drag ? "" : "drag_k_per_m: 0 ") + player + "\" }\n";
  return s;
}

struct Rally {
  std::vector<proto::TrialRecord> records;
  StudyResult result;
};

Rally run(bool oracle, bool drag, std::uint64_t seed, int trials, const std::string& player = "") {
  Rally r;
  StudyOptions o;
  o.seed = seed;
  o.on_trial = [&](const proto::TrialRecord& t) { r.records.push_back(t); };
  r.result = runStudy(loadScenarioText(scenarioText(oracle, drag, trials, player), "rally.pbtxt", app::validationEnv()),
                      app::simulationBuilder(), o);
  return r;
}

double metric(const proto::TrialRecord& t, const std::string& name) {
  for (const auto& m : t.metric()) {
    if (m.name() == name) return m.value();
  }
  return -1.0;
}

// With the true ball state the player's flight model is the world's (drag off in both), so
// a return it plans lands where it aimed: within a few centimetres of the target. 40 serves
// at a true rate near 0.8 put the observed rate above 0.6 with probability > 0.99.
TEST(Rally, OracleReturnsServesToTheTarget) {
  const Rally r = run(true, false, 3, 40);
  ASSERT_EQ(r.records.size(), 40u);
  int on = 0;
  for (const auto& t : r.records) {
    if (t.outcome() == proto::RETURNED_ON) {
      ++on;
      EXPECT_LT(t.landing_error_m(), 0.05) << "trial " << t.index();
      EXPECT_EQ(metric(t, "player.planned"), 1.0);
    }
  }
  EXPECT_GE(on, 24);
  // The summary agrees with the records.
  EXPECT_NEAR(r.result.summary.success_rate(), on / 40.0, 1e-12);
}

// Falling back on slower-racket flight times only adds balls: with the oracle a ball is
// planned once, so a trial the slowest racket's flight time could play is played the same
// way with fallbacks (same record, bit for bit), and balls it could not play are now played
// and returned.
TEST(Rally, FlightTimeFallbacksOnlyAddBalls) {
  const Rally none = run(true, true, 7, 60, "flight_time_fallbacks: 0");
  const Rally some = run(true, true, 7, 60, "flight_time_fallbacks: 5");
  ASSERT_EQ(none.records.size(), some.records.size());
  int rescued = 0, rescued_on = 0;
  for (std::size_t i = 0; i < none.records.size(); ++i) {
    const proto::TrialRecord& a = none.records[i];
    const proto::TrialRecord& b = some.records[i];
    if (metric(a, "player.planned") == 1.0) {
      EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString()) << "trial " << i;
    } else if (metric(b, "player.planned") == 1.0) {
      ++rescued;
      rescued_on += b.outcome() == proto::RETURNED_ON;
    }
  }
  EXPECT_GT(rescued, 0);
  EXPECT_GT(rescued_on, 0);
  EXPECT_GT(some.result.summary.success_rate(), none.result.summary.success_rate());
}

TEST(Rally, SameSeedSameDigest) {
  const Rally a = run(false, true, 5, 12), b = run(false, true, 5, 12);
  EXPECT_EQ(a.result.digest_hex, b.result.digest_hex);
  // The EKF player returns some balls with drag on in the world and in its model.
  int on = 0;
  for (const auto& t : a.records) on += t.outcome() == proto::RETURNED_ON;
  EXPECT_GT(on, 0);
}

}  // namespace
}  // namespace ttsim
