// Stage-1 world: exact ballistic flight, bounces, the launcher's aim, the referee's rules.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/scenario.h"
#include "engine/study.h"
#include "models/world/geometry.h"
#include "models/world/launcher.h"
#include "models/world/referee.h"
#include "models/world/world.h"

namespace ttsim::models {
namespace {

// The default scenario's serves and sensing without its arm (whose resting racket would be
// in some serves' way): these tests are about the ball, the launcher and the referee.
LoadedScenario sc() {
  LoadedScenario s = loadDefaultScenario();
  s.scenario.clear_arm();
  return s;
}

class ContactLog : public Component {
 public:
  ContactLog() : Component("contact_log") {}
  void declare(Wiring& w) override {
    w.subscribe<proto::BallContact>("ball/contact", 0,
                                    [this](EngineContext& ctx, const proto::BallContact& c) {
                                      contacts.push_back(c);
                                      handled_at.push_back(ctx.now());
                                    });
  }
  std::vector<proto::BallContact> contacts;
  std::vector<TimeNs> handled_at;
};

// The paper's simulation setting, served through the engine into the CVODE ball: every first
// bounce lies in the setting's 1.1 m x 0.3 m area on the robot's court, and is handled at the
// tick after its exact time.
TEST(Launcher, PaperServesLandInTheirAreaOnTheRobotsCourt) {
  const auto s = sc();
  Simulation sim(simulationConfig(s.scenario, 1));
  addWorld(sim, s);
  auto& log = sim.add(std::make_unique<ContactLog>());
  const ball::TableGeometry geo = worldTable(s.scenario.world());
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (std::uint32_t t = 0; t < 100; ++t) {
    proto::TrialRecord rec;
    log.contacts.clear();
    log.handled_at.clear();
    sim.runTrial(t, rec);
    ASSERT_FALSE(log.contacts.empty());
    const auto& first = log.contacts.front();
    ASSERT_EQ(first.surface(), proto::TABLE_ROBOT_SIDE) << "trial " << t;
    EXPECT_TRUE(geo.onRobotCourt(first.px(), first.py()));
    EXPECT_EQ(first.px(), rec.serve_landing_m().x());
    EXPECT_EQ(log.handled_at.front(), ceilToNs(first.t_s()));
    EXPECT_EQ(rec.outcome(), proto::NOT_RETURNED);  // no arm in this world
    EXPECT_EQ(rec.landing_error_m(), 5.0);
    min_x = std::min(min_x, first.px());
    max_x = std::max(max_x, first.px());
    min_y = std::min(min_y, first.py());
    max_y = std::max(max_y, first.py());
  }
  // Uniform over 1.1 m x 0.3 m: 100 serves span most of it, and no more.
  EXPECT_GT(max_x - min_x, 0.9);
  EXPECT_LE(max_x - min_x, 1.1 + 1e-9);
  EXPECT_GT(max_y - min_y, 0.2);
  EXPECT_LE(max_y - min_y, 0.3 + 1e-9);
}

// UNIFORM_AREA aims by shooting through the ball's equations: with air drag and Magnus on, the
// CVODE ball still lands on the aimed point.
TEST(Launcher, AimedServesLandOnTheirAimWithDrag) {
  const auto s = loadScenarioText(
      "schema_version: 1\nlauncher { mode: UNIFORM_AREA }\n"
      "world { ball_model { flight { drag_enabled: true magnus_enabled: true } } }\n", "aimed");
  Simulation sim(simulationConfig(s.scenario, 2));
  addWorld(sim, s);
  auto& log = sim.add(std::make_unique<ContactLog>());
  auto* launcher = dynamic_cast<Launcher*>(sim.find("launcher"));
  ASSERT_NE(launcher, nullptr);
  for (std::uint32_t t = 0; t < 20; ++t) {
    proto::TrialRecord rec;
    log.contacts.clear();
    log.handled_at.clear();
    sim.runTrial(t, rec);
    RngStream rng(2, "launcher", "serve", t);  // the trial's own stream, replayed
    const auto serve = launcher->sample(rng);
    ASSERT_FALSE(log.contacts.empty());
    EXPECT_NEAR(log.contacts.front().px(), serve.bounce_W.x(), 1e-5);
    EXPECT_NEAR(log.contacts.front().py(), serve.bounce_W.y(), 1e-5);
    EXPECT_NEAR(log.contacts.front().t_s(), serve.time_to_bounce_s, 1e-6);
  }
}

// The referee's rules, fed scripted contacts.
class Script : public Component {
 public:
  explicit Script(std::vector<proto::BallContact> c) : Component("script"), c_(std::move(c)) {}
  void onTrialStart(EngineContext& ctx) override {
    for (std::size_t i = 0; i < c_.size(); ++i) {
      ctx.scheduleAt(static_cast<TimeNs>(i + 1) * 1000, Phase::kPhysics,
                     [this, i](EngineContext& x) { x.publish("ball/contact", c_[i]); });
    }
  }
  std::vector<proto::BallContact> c_;
};

proto::BallContact at(proto::Surface s, double x = 0, double y = 0) {
  proto::BallContact c;
  c.set_surface(s);
  c.set_px(x);
  c.set_py(y);
  return c;
}

proto::TrialRecord judge(std::vector<proto::BallContact> cs) {
  const auto s = sc();
  Simulation sim(simulationConfig(s.scenario, 1));
  sim.add(std::make_unique<Script>(std::move(cs)));
  sim.add(std::make_unique<Referee>("referee", s.scenario));
  proto::TrialRecord rec;
  sim.runTrial(0, rec);
  return rec;
}

TEST(Referee, JudgesStrokesAsThePaperDoes) {
  const double ty = 0.5 * ((-0.3 - 2.74) + (-0.3 - 1.37));  // centre of the opponent's court
  auto r = judge({at(proto::TABLE_ROBOT_SIDE, 0, -0.8), at(proto::RACKET),
                  at(proto::TABLE_OPPONENT_SIDE, 0.3, ty + 0.4)});
  EXPECT_EQ(r.outcome(), proto::RETURNED_ON);
  EXPECT_TRUE(r.success());
  EXPECT_NEAR(r.landing_error_m(), 0.5, 1e-12);
  EXPECT_NEAR(r.reward(), std::exp(-0.5), 1e-12);
  EXPECT_EQ(judge({at(proto::TABLE_ROBOT_SIDE), at(proto::RACKET), at(proto::NET)}).outcome(),
            proto::RETURNED_NET);
  r = judge({at(proto::TABLE_ROBOT_SIDE), at(proto::RACKET), at(proto::FLOOR)});
  EXPECT_EQ(r.outcome(), proto::RETURNED_OUT);
  EXPECT_EQ(r.landing_error_m(), 5.0);  // paper §3.3.2: a miss counts as 5 m
  EXPECT_EQ(judge({at(proto::TABLE_OPPONENT_SIDE)}).outcome(), proto::SERVE_FAULT);
  EXPECT_EQ(judge({at(proto::TABLE_ROBOT_SIDE), at(proto::TABLE_ROBOT_SIDE)}).outcome(),
            proto::NOT_RETURNED);
  EXPECT_EQ(judge({at(proto::TABLE_ROBOT_SIDE)}).outcome(), proto::TIMEOUT);
}

}  // namespace
}  // namespace ttsim::models

namespace ttsim::models {
namespace {

// Observation invariance: a tracer at any rate changes no contact time or state bit.
TEST(Tracer, TracingAtAnyRateLeavesThePhysicsBitIdentical) {
  auto contacts = [](unsigned rate) {
    auto s = loadScenarioText(
        "schema_version: 1\nstudy { phase { name: \"m\" trials: 5 } }\nrecording { trace_rate_hz: " +
            std::to_string(rate) + " }\n",
        "t");
    Simulation sim(simulationConfig(s.scenario, 3));
    addWorld(sim, s);
    auto& log = sim.add(std::make_unique<ContactLog>());
    std::vector<double> bits;
    for (std::uint32_t t = 0; t < 5; ++t) {
      proto::TrialRecord rec;
      sim.runTrial(t, rec);
      if (rate) {
        EXPECT_GT(rec.trace().ball_size(), 0);
        EXPECT_EQ(rec.trace().contact_size(), static_cast<int>(rec.contacts()));
      }
    }
    for (const auto& c : log.contacts) {
      bits.insert(bits.end(), {c.t_s(), c.px(), c.py(), c.pz(), c.vx_out(), c.vy_out(), c.vz_out()});
    }
    return bits;
  };
  const auto none = contacts(0);
  ASSERT_FALSE(none.empty());
  EXPECT_EQ(none, contacts(37));
  EXPECT_EQ(none, contacts(60));
  EXPECT_EQ(none, contacts(1000));
}

}  // namespace
}  // namespace ttsim::models
