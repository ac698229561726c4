// Stage-1 world: exact ballistic flight, bounces, the launcher's aim, the referee's rules.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/scenario.h"
#include "engine/study.h"
#include "models/world/ballistic_ball.h"
#include "models/world/launcher.h"
#include "models/world/referee.h"
#include "models/world/world.h"

namespace ttsim::models {
namespace {

LoadedScenario sc() { return loadDefaultScenario(); }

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

TEST(BallisticBall, FlightIsTheAnalyticParabolaAndContactsAreExact) {
  const auto s = sc();
  const double g = s.scenario.world().gravity_mps2();
  BallisticBall ball("ball", s.scenario.world());
  const TableGeometry geo = TableGeometry::fromWorld(s.scenario.world());
  const double r = s.scenario.world().ball().radius_m();
  // Dropped from 30 cm above the table top (bottom of the ball), at rest.
  const double h = 0.30;
  ball.launch(0.0, {0.1, -1.0, geo.z_top_m + r + h}, {0, 0, 0});
  const auto p = ball.position(0.1);
  EXPECT_DOUBLE_EQ(p[2], geo.z_top_m + r + h - 0.5 * g * 0.01);
  const Advance a = ball.advanceTo(secondsToNs(1.0));
  ASSERT_TRUE(a.state_event);
  EXPECT_NEAR(a.t_event_s, std::sqrt(2 * h / g), 1e-15);
  // ITTF: rebounds to 23 cm from 30 cm with e = sqrt(23/30).
  const auto v = ball.velocity(a.t_event_s);
  const double apex = v[2] * v[2] / (2 * g);
  EXPECT_NEAR(apex, 0.23, 0.0015);
  // Each bounce loses energy; the ball comes to rest and is never below the surface.
  double prev_v = v[2];
  int bounces = 1;
  for (;;) {
    const Advance b = ball.advanceTo(secondsToNs(100.0));
    if (!b.state_event) break;
    ++bounces;
    const double vz = ball.velocity(b.t_event_s)[2];
    EXPECT_LT(vz, prev_v);
    EXPECT_EQ(ball.position(b.t_event_s)[2], geo.z_top_m + r);
    prev_v = vz;
    ASSERT_LT(bounces, 200) << "no rest: Zeno";
  }
  EXPECT_FALSE(ball.inFlight());
}

TEST(BallisticBall, FallsPastTheEdgeToTheFloor) {
  const auto s = sc();
  BallisticBall ball("ball", s.scenario.world());
  const TableGeometry geo = TableGeometry::fromWorld(s.scenario.world());
  ball.launch(0.0, {1.0, -1.0, 0.0}, {0, 0, 0});  // beside the table
  const Advance a = ball.advanceTo(secondsToNs(5.0));
  ASSERT_TRUE(a.state_event);
  EXPECT_EQ(a.event_id, static_cast<std::uint32_t>(proto::FLOOR));
  EXPECT_NEAR(a.t_event_s, std::sqrt(2 * (0.0 - geo.z_floor_m - 0.02) / 9.81), 1e-15);
}

TEST(Launcher, ServesLandExactlyOnTheirAimInsideTheArea) {
  const auto s = sc();
  Simulation sim(simulationConfig(s.scenario, 1));
  addWorld(sim, s);
  auto& log = sim.add(std::make_unique<ContactLog>());
  const auto& area = s.scenario.launcher().bounce_area();
  double min_x = 1e9, max_x = -1e9;
  for (std::uint32_t t = 0; t < 200; ++t) {
    proto::TrialRecord rec;
    log.contacts.clear();
    log.handled_at.clear();
    sim.runTrial(t, rec);
    ASSERT_FALSE(log.contacts.empty());
    const auto& first = log.contacts.front();
    ASSERT_EQ(first.surface(), proto::TABLE_ROBOT_SIDE);
    EXPECT_LE(std::fabs(first.px() - area.center_x_m()), 0.5 * area.width_x_m());
    EXPECT_LE(std::fabs(first.py() - area.center_y_m()), 0.5 * area.depth_y_m());
    EXPECT_NEAR(first.px(), rec.serve_landing_m().x(), 0);
    min_x = std::min(min_x, first.px());
    max_x = std::max(max_x, first.px());
    // The contact is handled at the tick that follows its exact time.
    EXPECT_EQ(log.handled_at.front(), ceilToNs(first.t_s()));
    EXPECT_EQ(rec.outcome(), proto::NOT_RETURNED);
    EXPECT_EQ(rec.landing_error_m(), 5.0);
  }
  // Uniform over the area: 200 serves span most of its width.
  EXPECT_GT(max_x - min_x, 0.9 * area.width_x_m());
}

TEST(Launcher, AimedServeMatchesClosedFormFlightTime) {
  const auto s = sc();
  BallisticBall ball("ball", s.scenario.world());
  Launcher launcher("launcher", s.scenario, ball);
  RngStream rng(1, "launcher", "serve", 0);
  const auto serve = launcher.sample(rng);
  ball.launch(0.0, serve.p0, serve.v0);
  const Advance a = ball.advanceTo(secondsToNs(3.0));
  ASSERT_TRUE(a.state_event);
  EXPECT_NEAR(a.t_event_s, serve.flight_time_s, 1e-12);
  EXPECT_NEAR(ball.position(a.t_event_s)[0], serve.aim[0], 1e-12);
  EXPECT_NEAR(ball.position(a.t_event_s)[1], serve.aim[1], 1e-12);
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
