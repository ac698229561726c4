// The CrKR agent "crkr_player" (IJRR 2013 §3.2, Appendix C) on the simulated arm: its flight
// helpers against the closed-form ballistic flight, its config errors, and short seeded P4 runs
// (scenarios/paper/p4_crkr.pbtxt with fewer trials): the bookkeeping of every trial (the hit rate
// does not rise on the arm: see plugins/crkr_agent/README.md), the same seed gives the same
// digest, and a study stopped mid-way resumes to the uninterrupted digest, also with the
// rebuilt model's optional parts. CrKR learning from costs alone: crkr_supervisor_test.cc.
#include "plugins/crkr_agent/crkr_agent.h"

#include <google/protobuf/text_format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/builder.h"
#include "engine/study.h"

namespace ttsim::crkr_agent {
namespace {

std::string scenarioText(int demos, int learn, const std::string& config = "") {
  std::ostringstream s;
  s << "schema_version: 1\nname: \"p4-test\"\nlauncher { mode: PAPER_SIMULATION }\noracle {}\n"
    << "arm {}\nstudy {\n  phase { name: \"demonstrate\" trials: " << demos << " learning: true }\n"
    << "  phase { name: \"learn\" trials: " << learn << " learning: true }\n}\n"
    << "plugin { name: \"crkr\" type: \"crkr_player\" config: \"" << config << "\" }\n";
  return s.str();
}

struct P4Run {
  std::vector<proto::TrialRecord> records;
  StudyResult result;
};

P4Run run(std::uint64_t seed, int demos, int learn, const std::string& out_dir = "",
          std::uint32_t stop_after = 0, const std::string& config = "") {
  P4Run r;
  StudyOptions o;
  o.seed = seed;
  o.out_dir = out_dir;
  o.stop_after = stop_after;
  o.on_trial = [&](const proto::TrialRecord& t) { r.records.push_back(t); };
  r.result = runStudy(
      loadScenarioText(scenarioText(demos, learn, config), "p4.pbtxt", app::validationEnv()),
      app::simulationBuilder(), o);
  return r;
}

double metric(const proto::TrialRecord& t, const std::string& name) {
  for (const auto& m : t.metric()) {
    if (m.name() == name) return m.value();
  }
  return -1.0;
}

TEST(CrkrAgentFlight, CrossingMatchesTheDragFreeClosedForm) {
  player::FlightModel m;
  m.drag_k_per_m = 0.0;
  const Eigen::Vector3d p0(0.1, -3.0, -0.6), v0(0.2, 4.0, 1.0);
  Vector6d s;
  double t = 0.0;
  ASSERT_TRUE(crossPlaneY(m, p0, v0, 0.5, -1.67, s, t));
  const double dt = (-1.67 - p0.y()) / v0.y();
  EXPECT_NEAR(t, 0.5 + dt, 1e-9);
  EXPECT_NEAR(s[0], p0.x() + v0.x() * dt, 1e-9);
  EXPECT_NEAR(s[2], p0.z() + v0.z() * dt - 0.5 * m.g_mps2 * dt * dt, 1e-9);
  EXPECT_NEAR(s[5], v0.z() - m.g_mps2 * dt, 1e-9);
  // Backwards from beyond the plane finds the same crossing.
  Eigen::Vector3d p = p0, v = v0;
  flyBy(m, p, v, 0.6);
  Vector6d s2;
  double t2 = 0.0;
  ASSERT_TRUE(crossPlaneY(m, p, v, 1.1, -1.67, s2, t2));
  EXPECT_NEAR(t2, t, 1e-9);
  EXPECT_LT((s2 - s).norm(), 1e-9);
}

TEST(CrkrAgentFlight, FlyingForwardThenBackWithDragReturnsToTheStart) {
  player::FlightModel m;  // drag on
  const Eigen::Vector3d p0(0.0, -3.0, -0.6), v0(0.3, 5.0, 1.5);
  Eigen::Vector3d p = p0, v = v0;
  flyBy(m, p, v, 0.7);
  player::FlightModel vacuum = m;
  vacuum.drag_k_per_m = 0.0;
  Eigen::Vector3d pv = p0, vv = v0;
  flyBy(vacuum, pv, vv, 0.7);
  EXPECT_LT(p.y() - p0.y(), pv.y() - p0.y());  // drag shortened the flight
  EXPECT_NEAR(pv.y(), p0.y() + 0.7 * v0.y(), 1e-9);
  flyBy(m, p, v, -0.7);
  EXPECT_LT((p - p0).norm(), 1e-9);
  EXPECT_LT((v - v0).norm(), 1e-9);
}

void expectConfigError(const std::string& text, const std::string& field) {
  proto::CrkrAgentConfig c;
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(text, &c)) << text;
  try {
    validatedConfig(c);
    FAIL() << "no error for " << text;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("expected"), std::string::npos) << e.what();
  }
}

TEST(CrkrAgentConfig, ErrorsNameTheField) {
  expectConfigError("ridge: -1", "ridge = -1");
  expectConfigError("kernel_length_scale: [1, 1, 1]", "kernel_length_scale (count) = 3");
  expectConfigError("kernel_length_scale: [1, 1, 0, 1, 1, 1]", "kernel_length_scale[2] = 0");
  expectConfigError("exploration_q_rad: 0", "exploration_q_rad");
  expectConfigError("cost_distance_m: -0.1", "cost_distance_m");
  expectConfigError("estimate_topic: \"\"", "estimate_topic");
  expectConfigError("stroke { velocity_margin: 1.5 }", "stroke.velocity_margin = 1.5");
  expectConfigError("exploration_demonstration_fraction: -0.5",
                    "exploration_demonstration_fraction = -0.5");
  expectConfigError("kernel_hit_length_scale: [0.3, 0.3]", "kernel_hit_length_scale (count) = 2");
  expectConfigError("kernel_hit_length_scale: [0.3, 0, 0.1]", "kernel_hit_length_scale[1] = 0");
  expectConfigError("kernel_hit_ridge: -1", "kernel_hit_ridge = -1");
  expectConfigError("teacher_speed_scale: 0", "teacher_speed_scale = 0");
  expectConfigError("teacher_ik_restarts: 1000", "teacher_ik_restarts = 1000");
  expectConfigError("prior_linear_ridge: inf", "prior_linear_ridge = inf");
  expectConfigError("finish_delay_s: -0.01", "finish_delay_s = -0.01");
  expectConfigError("finish_deceleration: 0", "finish_deceleration = 0");
  expectConfigError("finish_deceleration: 1.5", "finish_deceleration = 1.5");
  expectConfigError("prior_teacher_plan: true prior_linear_ridge: 0.01",
                    "prior_linear_ridge = 0.01");
  expectConfigError("prior_teacher_fallback_speed_scale: [0.5, 0]",
                    "prior_teacher_fallback_speed_scale[1] = 0");
  // Defaults are valid and fill the kernel's six length scales.
  EXPECT_EQ(validatedConfig(proto::CrkrAgentConfig()).kernel_length_scale_size(), 6);
}

// The two cost forms against their closed forms: u = max(d, floor) / scale; u² and exp(u²/2)
// (the inverse of a Gaussian reward), the latter capped at exp(300).
TEST(CrkrAgentCost, QuadraticAndInverseGaussianRewardForms) {
  proto::CrkrAgentConfig c = validatedConfig(proto::CrkrAgentConfig());
  c.set_cost_distance_m(0.05);
  c.set_cost_floor_m(0.01);
  EXPECT_DOUBLE_EQ(trialCost(c, 0.1), 4.0);
  EXPECT_DOUBLE_EQ(trialCost(c, 0.001), 0.04);
  c.set_cost_form(proto::CrkrAgentConfig::INVERSE_GAUSSIAN_REWARD);
  EXPECT_DOUBLE_EQ(trialCost(c, 0.1), std::exp(2.0));
  EXPECT_DOUBLE_EQ(trialCost(c, 0.05), std::exp(0.5));
  EXPECT_DOUBLE_EQ(trialCost(c, 0.001), std::exp(0.02));
  EXPECT_DOUBLE_EQ(trialCost(c, 100.0), std::exp(300.0));
  EXPECT_TRUE(std::isfinite(trialCost(c, 1e6)));
}

TEST(CrkrAgentConfig, AScenarioWithABadConfigIsRejectedNamingTheField) {
  StudyOptions o;
  o.max_trials = 1;
  try {
    runStudy(loadScenarioText(scenarioText(1, 1, "ridge: 0"), "p4.pbtxt", app::validationEnv()),
             app::simulationBuilder(), o);
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("ridge"), std::string::npos) << e.what();
  }
}

double rate(const std::vector<proto::TrialRecord>& r, const std::string& name, std::size_t from,
            std::size_t to) {
  double s = 0.0;
  for (std::size_t k = from; k < to; ++k) s += metric(r[k], name);
  return s / static_cast<double>(to - from);
}

// A short P4 (150 learning trials; TTSIM_CRKR_TRIALS, _DEMOS, _CONFIG override it,
// TTSIM_CRKR_BLOCKS prints the curve in blocks of 50, TTSIM_CRKR_DEBUG every trial): the
// teacher's playable strokes hit, every trial of a learning phase adds exactly one sample
// (incrementally; the demonstrations are the first ones), the reported cost is the cost of the
// reported distance, and σ² of each draw is within (0, 1 + λ]. The hit rates of the curve's two
// ends are printed: on the simulated arm they do not rise within this study's length (see the
// closing note of issue 7 and RESULTS.md).
TEST(CrkrAgentP4, EveryLearningTrialAddsOneSampleToTheTeachersDemonstrations) {
  const char* env = std::getenv("TTSIM_CRKR_TRIALS");
  const char* env_demos = std::getenv("TTSIM_CRKR_DEMOS");
  const char* env_config = std::getenv("TTSIM_CRKR_CONFIG");
  const int learn = env ? std::atoi(env) : 150, demos = env_demos ? std::atoi(env_demos) : 8;
  const std::string config = env_config ? env_config : "";
  const P4Run r = run(1, demos, learn, "", 0, config);
  ASSERT_EQ(r.records.size(), static_cast<std::size_t>(demos + learn));
  proto::CrkrAgentConfig cfg;
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(config, &cfg));
  cfg = validatedConfig(cfg);
  int teacher_played = 0, teacher_hits = 0;
  double samples = 0.0;
  for (std::size_t k = 0; k < r.records.size(); ++k) {
    const proto::TrialRecord& t = r.records[k];
    const bool demo = k < static_cast<std::size_t>(demos);
    EXPECT_EQ(t.agent().mode(), demo ? "crkr_demonstration" : "crkr") << "trial " << k;
    if (demo && !t.agent().executed()) {
      // A ball the teacher could not play is no demonstration: nothing was learned.
      EXPECT_FALSE(t.agent().refused().empty());
      EXPECT_EQ(t.agent().crkr_delta_size(), 0);
      continue;
    }
    ASSERT_EQ(t.agent().crkr_delta_size(), 15) << "trial " << k;
    samples += 1.0;
    EXPECT_EQ(metric(t, "crkr.samples"), samples) << "trial " << k;
    EXPECT_DOUBLE_EQ(t.agent().crkr_cost(), trialCost(cfg, t.agent().ball_racket_distance_m()));
    EXPECT_EQ(metric(t, "crkr.cost"), t.agent().crkr_cost());
    if (demo) {
      ++teacher_played;
      teacher_hits += metric(t, "crkr.hit") == 1.0;
    } else {
      EXPECT_GT(t.agent().crkr_variance(), 0.0);
      EXPECT_LE(t.agent().crkr_variance(), 1.0 + cfg.ridge() + 1e-12);
    }
  }
  // The analytic player's strokes, played open loop from the first prediction, meet the ball.
  ASSERT_GT(teacher_played, 0);
  EXPECT_GE(teacher_hits, (3 * teacher_played + 3) / 4);
  const std::size_t a = demos, n = r.records.size(), w = 20;
  std::printf(
      "teacher: %d of %d played, %d hits; learn: first %zu hit %.2f dist %.3f m, "
      "last %zu hit %.2f dist %.3f m\n",
      teacher_played, demos, teacher_hits, w, rate(r.records, "crkr.hit", a, a + w),
      rate(r.records, "crkr.ball_racket_distance_m", a, a + w), w,
      rate(r.records, "crkr.hit", n - w, n),
      rate(r.records, "crkr.ball_racket_distance_m", n - w, n));
  if (std::getenv("TTSIM_CRKR_BLOCKS")) {
    for (std::size_t b = a; b + 50 <= n; b += 50)
      std::printf("trials %zu-%zu: hit %.2f dist %.3f executed %.2f\n", b, b + 50,
                  rate(r.records, "crkr.hit", b, b + 50),
                  rate(r.records, "crkr.ball_racket_distance_m", b, b + 50),
                  rate(r.records, "crkr.executed", b, b + 50));
  }
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

// Same seed, same digest; the learning agent's records are part of what is hashed.
TEST(CrkrAgentStudy, SameSeedSameDigest) {
  const P4Run a = run(4, 6, 14), b = run(4, 6, 14);
  EXPECT_EQ(a.result.digest_hex, b.result.digest_hex);
  ASSERT_EQ(a.records.size(), 20u);
  // The demonstrations fed CrKR, and the learning trials drew from it.
  EXPECT_GT(metric(a.records.back(), "crkr.samples"), 14.0);
  EXPECT_EQ(a.records.back().agent().mode(), "crkr");
  EXPECT_EQ(a.records.back().agent().crkr_delta_size(), 15);
  EXPECT_GT(a.records.back().agent().crkr_variance(), 0.0);
}

// Killed after the demonstrations and a few learning trials (the snapshot then holds the
// rebuilt model and later samples), and killed inside the demonstrations (before the rebuild):
// both resume to the uninterrupted digest and log — with the default model, and with the
// rebuilt model's optional parts (the demonstrations' exploration covariance, the affine prior,
// the hit-point kernel metric, the Gaussian-reward cost, the single-branch slower teacher),
// which the snapshot must carry.
void expectResumeEqualsUninterrupted(const std::string& config, const std::string& tag) {
  const std::string full = testing::TempDir() + "/crkr_full" + tag;
  std::filesystem::remove_all(full);
  const P4Run whole = run(6, 6, 14, full, 0, config);
  for (std::uint32_t stop : {3u, 11u}) {
    const std::string cut = testing::TempDir() + "/crkr_cut" + tag + std::to_string(stop);
    std::filesystem::remove_all(cut);
    StudyOptions o;
    o.seed = 6;
    o.out_dir = cut;
    o.stop_after = stop;
    o.checkpoint_interval_s = 0.0;
    const StudyResult partial =
        runStudy(loadScenarioText(scenarioText(6, 14, config), "p4.pbtxt", app::validationEnv()),
                 app::simulationBuilder(), o);
    EXPECT_FALSE(partial.completed);
    const StudyResult resumed =
        resumeStudy(cut, app::simulationBuilder(), app::validationEnv(), StudyOptions());
    EXPECT_TRUE(resumed.completed) << "stop " << stop;
    EXPECT_EQ(resumed.digest_hex, whole.result.digest_hex) << "stop " << stop;
    EXPECT_TRUE(slurp(cut + "/log.ttlog") == slurp(full + "/log.ttlog")) << "stop " << stop;
  }
}

TEST(CrkrAgentStudy, ResumeFromACheckpointEqualsAnUninterruptedRun) {
  expectResumeEqualsUninterrupted("", "default");
}

TEST(CrkrAgentStudy, ResumeWithTheRebuiltModelsOptionalParts) {
  expectResumeEqualsUninterrupted(
      "teacher_fallback_seeds: false teacher_speed_scale: 0.5 "
      "exploration_demonstration_fraction: 0.5 prior_linear_ridge: 0.01 "
      "kernel_hit_length_scale: [0.3, 0.3, 0.08] cost_form: INVERSE_GAUSSIAN_REWARD",
      "options");
  // And the options change the run (they are not ignored).
  const P4Run a = run(6, 6, 14), b = run(6, 6, 14, "", 0,
                                         "exploration_demonstration_fraction: 0.5 "
                                         "kernel_hit_length_scale: [0.3, 0.3, 0.08]");
  EXPECT_NE(a.result.digest_hex, b.result.digest_hex);
}


// The teacher's IK restarts (teacher_ik_restarts) with the rest seed alone
// (teacher_fallback_seeds false): they only add demonstrations. Every ball the seed alone
// demonstrates (0 restarts) is the same demonstration with the IK's own restarts, bit for bit;
// the balls only the restarts reach include other IK branches, with joint 1 turned over to the
// other side of its range.
TEST(CrkrAgentTeacher, IkRestartsOnlyAddDemonstrations) {
  const int demos = 80;
  const std::string one_seed =
      "teacher_fallback_seeds: false finish_at_rest: true stroke { swing_s: 0.1 }";
  const P4Run all = run(1, demos, 1, "", 0, one_seed),
              seed_only = run(1, demos, 1, "", 0, one_seed + " teacher_ik_restarts: 0");
  int added = 0, turned_over = 0;
  for (int k = 0; k < demos; ++k) {
    const proto::AgentTrialRecord &a = all.records[k].agent(), &b = seed_only.records[k].agent();
    if (b.executed()) {
      EXPECT_TRUE(a.executed()) << "trial " << k;
      EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString()) << "trial " << k;
    } else if (a.executed()) {
      ++added;
      ASSERT_EQ(a.crkr_delta_size(), 15);
      turned_over += a.crkr_delta(0) > 0.0;
    }
  }
  EXPECT_GT(added, 0);
  EXPECT_GT(turned_over, 0);
}

// finish_at_rest on the teacher's strokes, paired with the same balls without it: every
// stroke playable without it is played the same (no braking, the same δ and distance); the
// strokes it adds are braked ones that were refused before (their faults came after the hit),
// and they hit, since the racket's path up to 20 ms past the hit is the stroke's own.
TEST(CrkrAgentFinish, BrakingAfterTheHitOnlyAddsStrokesAndTheyHit) {
  const int demos = 50;
  const P4Run a = run(1, demos, 1), b = run(1, demos, 1, "", 0, "finish_at_rest: true");
  int braked = 0;
  for (int k = 0; k < demos; ++k) {
    const proto::AgentTrialRecord &ra = a.records[k].agent(), &rb = b.records[k].agent();
    if (ra.executed()) {
      EXPECT_TRUE(rb.executed()) << "trial " << k;
      EXPECT_EQ(metric(b.records[k], "crkr.finished_at_rest"), 0.0) << "trial " << k;
      EXPECT_EQ(rb.ball_racket_distance_m(), ra.ball_racket_distance_m()) << "trial " << k;
      ASSERT_EQ(rb.crkr_delta_size(), ra.crkr_delta_size());
      for (int i = 0; i < ra.crkr_delta_size(); ++i)
        EXPECT_EQ(rb.crkr_delta(i), ra.crkr_delta(i)) << "trial " << k;
    } else if (rb.executed()) {
      ++braked;
      EXPECT_EQ(metric(b.records[k], "crkr.finished_at_rest"), 1.0) << "trial " << k;
      EXPECT_EQ(metric(b.records[k], "crkr.hit"), 1.0) << "trial " << k;
    } else {
      // Still refused: no plan (the teacher's IK or hitting velocity), or a stroke whose
      // first fault is before the cut, or whose braking has a fault of its own.
      const std::string& why = rb.refused();
      const auto at = why.find(" s from the hit");
      if (at == std::string::npos) {
        EXPECT_EQ(why.find("stroke"), std::string::npos) << why;
        continue;
      }
      const double t = std::stod(why.substr(why.rfind(' ', at - 1) + 1));
      if (why.find("braking after the hit instead") == std::string::npos) {
        EXPECT_LE(t, 0.02) << why;
      }
    }
  }
  EXPECT_GT(braked, 0);
  EXPECT_EQ(metric(a.records[0], "crkr.finished_at_rest"), -1.0);  // not reported when off
}

TEST(CrkrAgentStudy, ResumeWithBrakingAndTheTeachersPlanAsPrior) {
  expectResumeEqualsUninterrupted(
      "finish_at_rest: true prior_teacher_plan: true prior_teacher_fallback_speed_scale: [0.5]",
      "teacher_prior");
  const P4Run a = run(6, 6, 14, "", 0, "finish_at_rest: true"),
              b = run(6, 6, 14, "", 0, "finish_at_rest: true prior_teacher_plan: true");
  EXPECT_NE(a.result.digest_hex, b.result.digest_hex);
}

}  // namespace
}  // namespace ttsim::crkr_agent
