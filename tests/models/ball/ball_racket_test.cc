// The racket: a moving disc found exactly by a root function, audited by FCL.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/rng.h"
#include "engine/simulation.h"
#include "models/ball/ball_model.h"
#include "tests/models/ball/ball_test_util.h"

namespace ttsim::ball {
namespace {

struct Swing {
  Eigen::Vector3d p0, v0;          // ball launch
  Eigen::Vector3d n, v_racket;     // racket face normal (towards the ball) and velocity
  Eigen::Vector3d p_racket_at_tm;  // racket centre at the meeting time
  double t_meet;
};

// A ball flying towards the robot and a racket swung so that the ball meets its face at
// t_meet with a relative speed of exactly `rel_speed`, aimed within 60 % of the radius.
Swing randomSwing(RngStream& rng, const BallModel& ball, double rel_speed) {
  const TableGeometry& t = ball.table();
  const double g = ball.params().g_mps2;
  Swing s;
  s.t_meet = rng.uniform(0.05, 0.1);  // short enough that the ball starts above the table
  const Eigen::Vector3d p_meet(rng.uniform(-0.5, 0.5), t.y_near_m + rng.uniform(-0.1, 0.2),
                               t.z_top_m + rng.uniform(0.25, 0.5));
  const Eigen::Vector3d v_meet(rng.uniform(-0.9, 0.3), rng.uniform(1.9, 4.0), rng.uniform(-2.0, 1.2));
  const Eigen::Vector3d gv(0, 0, -g);
  s.v0 = v_meet - gv * s.t_meet;
  s.p0 = p_meet - s.v0 * s.t_meet - 0.5 * gv * s.t_meet * s.t_meet;
  // Face normal towards the opponent, tilted; relative velocity into the face.
  s.n = (Eigen::Vector3d(0, -1, 0) + 0.4 * Eigen::Vector3d(rng.uniform(-1, 1), 0, rng.uniform(-1, 1))).normalized();
  const Eigen::Vector3d u_dir = (-s.n + 0.3 * Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1),
                                                             rng.uniform(-1, 1))).normalized();
  const Eigen::Vector3d u = rel_speed * u_dir;  // ball velocity relative to the racket
  s.v_racket = v_meet - u;
  // Contact point on the face at most 0.6 R from the centre.
  Eigen::Vector3d e1 = s.n.unitOrthogonal(), e2 = s.n.cross(e1);
  const double R = ball.params().disc.radius_m;
  const double a = rng.uniform(0, 2 * M_PI), rho = 0.6 * R * std::sqrt(rng.uniform());
  const Eigen::Vector3d offset = rho * (std::cos(a) * e1 + std::sin(a) * e2);
  const double gap = ball.params().radius_m + 0.5 * ball.params().disc.thickness_m;
  s.p_racket_at_tm = p_meet - gap * s.n - offset;
  return s;
}

// Over many seeds a racket swung at 10 m/s relative speed always hits the ball, both with
// the arm's 500 Hz horizon and with an unbounded one (where only the proximity step limit
// prevents tunnelling); the FCL audit agrees on every step; the normal relative velocity
// is reversed with the racket restitution.
TEST(RacketContact, TenMetresPerSecondSwingIsAlwaysHit) {
  proto::BallModelConfig c = testing::dragFreeConfig();
  BallModel ball(c);
  const double e = ball.params().racket.restitution;
  int hits = 0, trials = 0;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    RngStream rng(seed, "ball_racket_test", "swing", 0);
    const Swing s = randomSwing(rng, ball, 10.0);
    ScriptedRacket racket(s.t_meet, s.p_racket_at_tm, s.n, s.v_racket);
    ball.setRacket(&racket);
    ball.launch(0.0, s.p0, s.v0);
    const bool grid = seed % 2 == 0;
    bool hit = false;
    for (int k = 1; k <= 100 && !hit; ++k) {   // 500 Hz ticks to 0.2 s
      const double tk = 0.002 * k;
      if (grid) racket.setHorizon(tk);
      while (ball.advanceToSeconds(tk).state_event) {
        const ContactRecord& cr = ball.contacts().back();
        if (cr.surface == proto::RACKET) {
          hit = true;
          EXPECT_NEAR(cr.t_s, s.t_meet, 1e-6) << seed;
          const double vn_in = s.n.dot(cr.v_in_W - s.v_racket);
          const double vn_out = s.n.dot(cr.v_out_W - s.v_racket);
          EXPECT_NEAR(vn_in, s.n.dot(s.v0 + Eigen::Vector3d(0, 0, -ball.params().g_mps2 * s.t_meet) - s.v_racket), 1e-6);
          EXPECT_NEAR(vn_out, -e * vn_in, 1e-9) << seed;
          break;
        }
      }
    }
    ++trials;
    hits += hit ? 1 : 0;
    EXPECT_TRUE(hit) << "seed " << seed;
    ball.setRacket(nullptr);
  }
  EXPECT_EQ(hits, trials);
  EXPECT_GT(ball.auditor().fclQueries(), 0u);
}

// The auditor itself: a step in which the ball passes straight through the racket without
// a root is a loud failure, and so is a root reported with the ball far from the racket.
TEST(CcdAudit, DisagreementsFailLoudly) {
  BallModel ball(testing::dragFreeConfig());
  CcdAuditor audit(ball.table(), ball.params().radius_m, ball.params().disc);
  AuditStep s;
  s.ta_s = 0.0;
  s.tb_s = 0.01;
  s.p_a = Eigen::Vector3d(0.0, -0.2, 0.0);
  s.p_b = Eigen::Vector3d(0.0, 0.2, 0.0);   // 40 cm in one step: through a 1 cm disc
  s.p_mid = 0.5 * (s.p_a + s.p_b);
  s.has_racket = true;
  s.r_a.p_W_center = s.r_mid.p_W_center = s.r_b.p_W_center = Eigen::Vector3d::Zero();
  s.r_a.n_W = s.r_mid.n_W = s.r_b.n_W = Eigen::Vector3d::UnitY();
  try {
    audit.audit(s);
    FAIL() << "expected CcdAuditError";
  } catch (const CcdAuditError& err) {
    EXPECT_NE(std::string(err.what()).find("missed"), std::string::npos) << err.what();
  }
  s.p_a = Eigen::Vector3d(1.0, -0.2, 0.0);
  s.p_b = Eigen::Vector3d(1.0, 0.2, 0.0);
  s.p_mid = 0.5 * (s.p_a + s.p_b);
  EXPECT_NO_THROW(audit.audit(s));
  s.root_at_tb = kAuditRacket;
  EXPECT_THROW(audit.audit(s), CcdAuditError);
}

}  // namespace
}  // namespace ttsim::ball

namespace ttsim::ball {
namespace {

// Optional friction on the racket: an oblique hit on a still racket gives the ball spin and
// takes tangential speed; without friction only the normal component changes (optimpoly).
TEST(RacketContact, FrictionTransfersSpinAsAnOption) {
  for (double mu : {0.0, 0.3}) {
    proto::BallModelConfig c = testing::dragFreeConfig();
    c.mutable_contact()->set_racket_friction(mu);
    BallModel ball(c);
    const TableGeometry& t = ball.table();
    const Eigen::Vector3d centre(0.0, t.y_near_m + 0.3, t.z_top_m + 0.5);
    ScriptedRacket racket(0.0, centre, Eigen::Vector3d(0, -1, 0), Eigen::Vector3d::Zero());
    ball.setRacket(&racket);
    ball.launch(0.0, centre + Eigen::Vector3d(-0.1, -0.3, 0.0), Eigen::Vector3d(1.0, 4.0, 0.0));
    Advance a;
    ASSERT_TRUE(testing::runToContact(ball, 1.0, &a));
    const ContactRecord& cr = ball.contacts().back();
    ASSERT_EQ(cr.surface, proto::RACKET);
    EXPECT_NEAR(cr.v_out_W.y(), -ball.params().racket.restitution * cr.v_in_W.y(), 1e-9);
    if (mu == 0.0) {
      EXPECT_EQ(cr.w_out_W, cr.w_in_W);
      EXPECT_EQ(cr.v_out_W.x(), cr.v_in_W.x());
    } else {
      EXPECT_GT(cr.w_out_W.norm(), 1.0);
      EXPECT_LT(cr.v_out_W.x(), cr.v_in_W.x());
    }
  }
}

}  // namespace
}  // namespace ttsim::ball

namespace ttsim::ball {
namespace {

// An arm-like lookahead model: it advances to its next 500 Hz control tick at or after the
// frontier and exposes the racket up to that tick (the contract the WAM model implements).
class ScriptedArm : public ContinuousModel {
 public:
  explicit ScriptedArm(ScriptedRacket& racket) : ContinuousModel("arm"), racket_(racket) {}
  void onTrialStart(EngineContext&) override { tick_ = 0; racket_.setHorizon(0.0); }
  Advance advanceTo(TimeNs frontier_ns) override {
    while (tick_ * kTickNs < frontier_ns) ++tick_;
    racket_.setHorizon(nsToSeconds(tick_ * kTickNs));
    return {};
  }

 private:
  static constexpr TimeNs kTickNs = 2'000'000;
  ScriptedRacket& racket_;
  std::int64_t tick_ = 0;
};

class SwingLauncher : public Component {
 public:
  SwingLauncher(BallModel& b, Eigen::Vector3d p, Eigen::Vector3d v)
      : Component("launcher"), ball_(b), p_(p), v_(v) {}
  void onTrialStart(EngineContext& ctx) override {
    ctx.scheduleAt(0, Phase::kPhysics, [this](EngineContext& c) { ball_.launch(c.nowSeconds(), p_, v_); });
  }

 private:
  BallModel& ball_;
  Eigen::Vector3d p_, v_;
};

class ContactSink : public Component {
 public:
  ContactSink() : Component("referee") {}
  void declare(Wiring& w) override {
    w.subscribe<proto::BallContact>("ball/contact", 0, [this](EngineContext& ctx, const proto::BallContact& m) {
      contacts_.push_back(m);
      handled_ns_.push_back(ctx.now());
    });
  }
  std::vector<proto::BallContact> contacts_;
  std::vector<TimeNs> handled_ns_;
};

// In an engine trial, with the arm declared before the ball, the racket hit is found at its
// exact time, published on "ball/contact" and delivered at the first tick at or after it.
TEST(RacketContact, HitInsideAnEngineTrialWithALookaheadArm) {
  BallModel probe(testing::dragFreeConfig());
  RngStream rng(77, "ball_racket_test", "engine", 0);
  const Swing s = randomSwing(rng, probe, 10.0);
  ScriptedRacket racket(s.t_meet, s.p_racket_at_tm, s.n, s.v_racket);
  SimulationConfig cfg;
  cfg.trial_timeout_ns = kNsPerSecond / 2;
  Simulation sim(cfg);
  sim.add(std::make_unique<ScriptedArm>(racket));
  auto& ball = sim.add(std::make_unique<BallModel>(testing::dragFreeConfig()));
  ball.setRacket(&racket);
  sim.add(std::make_unique<SwingLauncher>(ball, s.p0, s.v0));
  auto& sink = sim.add(std::make_unique<ContactSink>());
  sim.assemble();
  proto::TrialRecord rec;
  sim.runTrial(0, rec);
  ASSERT_FALSE(sink.contacts_.empty());
  EXPECT_EQ(sink.contacts_.front().surface(), proto::RACKET);
  EXPECT_NEAR(sink.contacts_.front().t_s(), s.t_meet, 1e-6);
  EXPECT_EQ(sink.handled_ns_.front(), ceilToNs(sink.contacts_.front().t_s()));
}

}  // namespace
}  // namespace ttsim::ball
