// The MoMP agent (plugins/momp_agent): the sampled trajectory, the four-stage mixed stroke and
// the agent on the simulated arm, with a small library made the way the paper's are — a short
// teacher run of the analytic player, segmented and imitated by `ttsim library`'s builder.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "apps/builder.h"
#include "apps/movement_library.h"
#include "engine/scenario.h"
#include "engine/study.h"
#include "models/arm/arm_params.h"
#include "models/arm/trajectory.h"
#include "plugins/crkr_agent/crkr_agent.h"
#include "plugins/kinematics/wam_kinematics_proto.h"
#include "plugins/builtin/rally.h"
#include "plugins/momp_agent/mixed_stroke.h"
#include "plugins/primitives/serialization.h"

namespace ttsim {
namespace {

namespace ma = ttsim::momp_agent;
namespace tl = ttsim::learning;
namespace tp = ttsim::primitives;
using Vector7d = arm::Vector7d;

const char* kTeacher = R"(schema_version: 1
name: "momp-teacher"
world { ball_model { flight { drag_enabled: false magnus_enabled: false } } }
launcher { mode: PAPER_SIMULATION }
oracle {}
arm {}
study { phase { name: "teach" trials: 14 } }
plugin { name: "player" type: "analytic_player"
         config: "drag_k_per_m: 0 teacher {} record_demonstration: true" }
)";

// The library of a 14-serve teacher run (successful strokes), written once to a temp file.
const std::string& libraryPath() {
  static const std::string path = [] {
    std::vector<proto::TrialRecord> records;
    StudyOptions o;
    o.seed = 5;
    o.on_trial = [&](const proto::TrialRecord& t) { records.push_back(t); };
    runStudy(loadScenarioText(kTeacher, "teacher.pbtxt", app::validationEnv()),
             app::simulationBuilder(), o);
    app::LibraryOptions lo;
    lo.successful_only = true;
    const app::LibraryBuild b = app::buildMovementLibrary(records, "momp-teacher seed=5", "t", lo);
    // ctest runs every test of this file as its own process, two at a time: each writes its
    // own copy and renames it into place (atomic), so no process reads a half-written file.
    const auto dir = std::filesystem::temp_directory_path();
    const std::string p = (dir / "ttsim_momp_agent_test_library.pb").string();
    const std::string mine =
        (dir / ("ttsim_momp_agent_test_library.pb." + std::to_string(::getpid()))).string();
    tp::writeLibrary(b.library, mine);
    std::filesystem::rename(mine, p);
    return p;
  }();
  return path;
}

ma::StrokeLibrary library() {
  return ma::groupStrokes(tp::fromProto(tp::readLibrary(libraryPath())), 0, "test library");
}

tl::MompConfig policyConfig() {
  tl::MompConfig c;
  c.fields = {proto::AUGMENTED_FIELD_HIT_POSITION, proto::AUGMENTED_FIELD_RACKET_VELOCITY};
  c.gating.length_scale = Eigen::VectorXd::Constant(6, 0.1);
  return c;
}

struct Policies {
  explicit Policies(const ma::StrokeLibrary& lib) {
    for (int s = 0; s < ma::kStages; ++s) {
      own[static_cast<std::size_t>(s)] =
          std::make_unique<tl::MompPolicy>(lib.stage[static_cast<std::size_t>(s)], policyConfig());
      ptr[static_cast<std::size_t>(s)] = own[static_cast<std::size_t>(s)].get();
    }
  }
  std::array<std::unique_ptr<tl::MompPolicy>, ma::kStages> own;
  std::array<const tl::MompPolicy*, ma::kStages> ptr{};
};

// Stroke i's own situation: its start posture and hitting state, its demonstrated timing.
struct Situation {
  Vector7d q0;
  ma::Goal goal;
};
Situation ownSituation(const ma::StrokeLibrary& lib, int i, double t0) {
  const auto& prep = lib.stage[ma::kPrepare][static_cast<std::size_t>(i)];
  const auto& hit = lib.stage[ma::kHit][static_cast<std::size_t>(i)];
  Situation s;
  s.q0 = prep.start_position;
  s.goal.t_hit_s = t0 + prep.duration_s + hit.duration_s;
  s.goal.q_hit = hit.goal_position;
  s.goal.qd_hit = hit.goal_velocity;
  return s;
}

Eigen::VectorXd oneHot(int n, int i) {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
  c(i) = 1.0;
  return c;
}

const Vector7d kLo = Vector7d::Constant(-10.0), kHi = Vector7d::Constant(10.0);

TEST(SampledTrajectory, ReproducesAQuinticBetweenItsSamples) {
  // The quintic Hermite interpolant of a quintic's own samples is that quintic.
  Vector7d q0, q1, v0, v1, a0, a1;
  for (int i = 0; i < 7; ++i) {
    q0[i] = 0.1 * i;
    q1[i] = -0.3 + 0.05 * i;
    v0[i] = 0.2;
    v1[i] = -1.0 + 0.3 * i;
    a0[i] = 0.5;
    a1[i] = -2.0;
  }
  const arm::QuinticTrajectory ref(0.1, 0.5, q0, v0, a0, q1, v1, a1);
  std::vector<ma::SampledTrajectory::Sample> samples;
  for (double t : {0.1, 0.102, 0.2, 0.3013, 0.5}) {
    ma::SampledTrajectory::Sample s{t, {}, {}, {}};
    ref.evaluate(t, s.q, s.qd, s.qdd);
    samples.push_back(s);
  }
  const ma::SampledTrajectory traj(samples);
  for (double t = 0.1; t <= 0.5; t += 0.0037) {
    Vector7d q, qd, qdd, rq, rqd, rqdd;
    traj.evaluate(t, q, qd, qdd);
    ref.evaluate(t, rq, rqd, rqdd);
    EXPECT_LT((q - rq).cwiseAbs().maxCoeff(), 1e-12) << t;
    EXPECT_LT((qd - rqd).cwiseAbs().maxCoeff(), 1e-10) << t;
    EXPECT_LT((qdd - rqdd).cwiseAbs().maxCoeff(), 1e-8) << t;
  }
  Vector7d q, qd, qdd;
  traj.evaluate(1.0, q, qd, qdd);  // after the end: the last posture, at rest
  EXPECT_EQ(q, samples.back().q);
  EXPECT_EQ(qd, Vector7d::Zero());
  EXPECT_THROW(ma::SampledTrajectory({samples[1], samples[0]}), std::invalid_argument);
}

TEST(StrokeLibrary, GroupsFourSegmentsPerStrokeAndNamesWhatIsMissing) {
  const auto prims = tp::fromProto(tp::readLibrary(libraryPath()));
  const ma::StrokeLibrary lib = ma::groupStrokes(prims, 0, "lib");
  ASSERT_GE(lib.size(), 5);
  EXPECT_EQ(static_cast<std::size_t>(lib.size()) * 4, prims.size());
  for (int s = 0; s < ma::kStages; ++s) {
    for (int i = 0; i < lib.size(); ++i) {
      const auto& p = lib.stage[static_cast<std::size_t>(s)][static_cast<std::size_t>(i)];
      EXPECT_EQ(p.provenance.segment(), ma::stageName(s));
      EXPECT_EQ(p.provenance.source(), lib.source[static_cast<std::size_t>(i)]);
    }
  }
  EXPECT_EQ(ma::groupStrokes(prims, 2, "lib").size(), 2);
  std::vector<tp::PrimitiveParameters> broken(prims.begin() + 1, prims.end());
  try {
    ma::groupStrokes(broken, 0, "lib.pb");
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lib.pb: stroke \"" + lib.source[0] + "\" has no"),
              std::string::npos)
        << e.what();
  }
}

// One primitive alone, in its own demonstration's situation, reproduces the demonstrated stroke:
// it meets its hitting state at the demonstrated time and comes back to rest.
TEST(MixedStroke, APrimitiveInItsOwnSituationMeetsItsHit) {
  const ma::StrokeLibrary lib = library();
  const Policies pol(lib);
  const Vector7d rest = lib.stage[ma::kReturn][0].goal_position;
  for (int i = 0; i < lib.size(); ++i) {
    const Situation s = ownSituation(lib, i, 0.2);
    const ma::MixedStroke stroke(pol.ptr, lib, oneHot(lib.size(), i), 0.2, s.q0, Vector7d::Zero(),
                                 Vector7d::Zero(), s.goal, rest, kLo, kHi, 0.002);
    ASSERT_TRUE(stroke.prepares());
    const auto traj = stroke.rollOut();
    Vector7d q, qd, qdd;
    traj->evaluate(s.goal.t_hit_s, q, qd, qdd);
    EXPECT_LT((q - s.goal.q_hit).cwiseAbs().maxCoeff(), 2e-3) << "stroke " << i;
    EXPECT_LT((qd - s.goal.qd_hit).cwiseAbs().maxCoeff(), 0.05) << "stroke " << i;
    traj->evaluate(traj->endTime_s(), q, qd, qdd);
    EXPECT_LT((q - rest).cwiseAbs().maxCoeff(), 5e-3) << "stroke " << i;
    // The backswing is the demonstration's (the shift Δ is zero in its own situation).
    const double t_back = s.goal.t_hit_s - lib.stage[ma::kHit][static_cast<std::size_t>(i)].duration_s;
    traj->evaluate(t_back, q, qd, qdd);
    EXPECT_LT((q - Vector7d(lib.stage[ma::kPrepare][static_cast<std::size_t>(i)].goal_position))
                  .cwiseAbs()
                  .maxCoeff(),
              2e-2)
        << "stroke " << i;
  }
}

// A re-plan leaves what was already executed untouched and meets the new goal on time.
TEST(MixedStroke, GoalChangeKeepsThePastAndMeetsTheNewHit) {
  const ma::StrokeLibrary lib = library();
  const Policies pol(lib);
  const Vector7d rest = lib.stage[ma::kReturn][0].goal_position;
  Eigen::VectorXd c = Eigen::VectorXd::Ones(lib.size());
  const Situation s = ownSituation(lib, 0, 0.0);
  ma::MixedStroke stroke(pol.ptr, lib, c, 0.0, s.q0, Vector7d::Zero(), Vector7d::Zero(), s.goal,
                         rest, kLo, kHi, 0.002);
  const auto before = stroke.rollOut();
  ma::Goal g = s.goal;
  g.t_hit_s += 0.01;
  g.q_hit += Vector7d::Constant(0.03);
  g.qd_hit += Vector7d::Constant(0.2);
  const double t_change = 0.2;  // a control tick inside the preparing stage
  ASSERT_TRUE(stroke.changeGoal(t_change, g));
  EXPECT_FALSE(stroke.changeGoal(t_change, g)) << "a second change at the same tick";
  EXPECT_FALSE(stroke.changeGoal(0.2011, g)) << "not a control tick";
  const auto after = stroke.rollOut();
  for (std::size_t k = 0; k < before->samples().size(); ++k) {
    const auto& a = before->samples()[k];
    if (a.t_s > t_change) break;
    const auto& b = after->samples()[k];
    ASSERT_EQ(a.t_s, b.t_s);
    EXPECT_EQ(a.q, b.q) << a.t_s;
    EXPECT_EQ(a.qd, b.qd) << a.t_s;
  }
  Vector7d q, qd, qdd;
  after->evaluate(g.t_hit_s, q, qd, qdd);
  EXPECT_LT((q - g.q_hit).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_LT((qd - g.qd_hit).cwiseAbs().maxCoeff(), 0.05);
}

// Changes at every tick around the end of the preparing stage, with the hit moved later: each
// is either refused or rolled out (a P7 seed once died here: the preparing primitive was asked
// for a new goal 62 µs before its end).
TEST(MixedStroke, ChangesNearAStageEndAreRefusedOrApplied) {
  const ma::StrokeLibrary lib = library();
  const Policies pol(lib);
  const Vector7d rest = lib.stage[ma::kReturn][0].goal_position;
  const Situation s = ownSituation(lib, 0, 0.0);
  const double hit_s = lib.stage[ma::kHit][0].duration_s;
  for (double late : {0.000062, 0.001, 0.004}) {
    ma::Goal g0 = s.goal;
    g0.t_hit_s = std::floor((s.goal.t_hit_s - hit_s) / 0.002) * 0.002 + late + hit_s;
    const double prep_end = g0.t_hit_s - hit_s;
    for (int k = -3; k <= 3; ++k) {
      ma::MixedStroke stroke(pol.ptr, lib, oneHot(lib.size(), 0), 0.0, s.q0, Vector7d::Zero(),
                             Vector7d::Zero(), g0, rest, kLo, kHi, 0.002);
      ma::Goal g = g0;
      g.t_hit_s += 0.01;
      const double t = (std::floor(prep_end / 0.002) + k) * 0.002;
      if (stroke.changeGoal(t, g)) {
        EXPECT_NO_THROW(stroke.rollOut()) << "late " << late << " k " << k;
      }
    }
  }
}

// --- The agent on the simulated arm --------------------------------------------------------

// A scenario's head: the paper's simulation setting (no drag, the true ball state), the arm.
std::string oracleHead(const std::string& name) {
  return "schema_version: 1\nname: \"" + name + R"("
world { ball_model { flight { drag_enabled: false magnus_enabled: false } } }
launcher { mode: PAPER_SIMULATION }
oracle {}
arm {}
)";
}

std::string agentScenario(int untrained, int train, const std::string& extra = "") {
  std::string s = oracleHead("momp-agent-test");
  s += "study { phase { name: \"untrained\" trials: " + std::to_string(untrained) + " }";
  if (train > 0) s += " phase { name: \"train\" trials: " + std::to_string(train) + " learning: true }";
  s += " }\n";
  s += "plugin { name: \"momp\" type: \"momp_player\" config: \"library: '" + libraryPath() +
       "' planner { drag_k_per_m: 0 }" + extra + "\" }\n";
  s += "plugin { name: \"rally\" type: \"rally\" config: \"good_shot_m=0.5\" }\n";
  return s;
}

struct AgentRun {
  std::vector<proto::TrialRecord> records;
  StudyResult result;
};

AgentRun runAgent(const std::string& text, std::uint64_t seed, const std::string& out = "",
             std::uint32_t stop_after = 0) {
  AgentRun r;
  StudyOptions o;
  o.seed = seed;
  o.out_dir = out;
  o.stop_after = stop_after;
  o.checkpoint_interval_s = 0.0;
  o.on_trial = [&](const proto::TrialRecord& t) { r.records.push_back(t); };
  r.result = runStudy(loadScenarioText(text, "momp.pbtxt", app::validationEnv()),
                      app::simulationBuilder(), o);
  return r;
}

// Runs `text` with `seed` into a fresh temporary folder `name`, killed after `stop_after`
// trials, and resumes it from that folder into `resumed` (the folder is removed after).
void killAndResume(const std::string& text, std::uint64_t seed, const std::string& name,
                   std::uint32_t stop_after, StudyResult& resumed) {
  const std::string dir = (std::filesystem::temp_directory_path() / name).string();
  std::filesystem::remove_all(dir);
  const AgentRun part = runAgent(text, seed, dir, stop_after);
  ASSERT_FALSE(part.result.completed);
  resumed = resumeStudy(dir, app::simulationBuilder(), app::validationEnv(), StudyOptions{});
  std::filesystem::remove_all(dir);
}

double metric(const proto::TrialRecord& t, const std::string& name) {
  for (const auto& m : t.metric()) {
    if (m.name() == name) return m.value();
  }
  return std::nan("");
}

TEST(MompAgent, ReturnsServedBallsAndRecordsItsMixture) {
  const AgentRun r = runAgent(agentScenario(24, 0), 2);
  ASSERT_EQ(r.records.size(), 24u);
  int executed = 0, returned = 0;
  for (const auto& t : r.records) {
    ASSERT_TRUE(t.has_agent());
    const proto::AgentTrialRecord& a = t.agent();
    EXPECT_EQ(a.mode(), "mix");
    EXPECT_FALSE(a.learned()) << "no learning in the untrained phase";
    if (!a.executed()) {
      EXPECT_NE(t.outcome(), proto::RETURNED_ON);
      continue;
    }
    ++executed;
    returned += t.outcome() == proto::RETURNED_ON ? 1 : 0;
    // The recorded mixture: largest first, normalised, the dominant one first.
    ASSERT_GE(a.primitive_size(), 1);
    EXPECT_EQ(a.dominant(), a.primitive(0));
    double sum = 0.0;
    for (int k = 0; k < a.coefficient_size(); ++k) {
      sum += a.coefficient(k);
      if (k > 0) {
        EXPECT_LE(a.coefficient(k), a.coefficient(k - 1));
      }
    }
    EXPECT_LE(sum, 1.0 + 1e-12);
    EXPECT_GE(a.effective_mixed(), 1.0);
    EXPECT_EQ(metric(t, "momp.primitive"), a.dominant());
  }
  // Measured: 19 of 24 executed, all 19 returned. A stroke the checks let through is the
  // mixture of strokes that each returned a ball: it must not miss more than now and then.
  EXPECT_GE(executed, 14);
  EXPECT_GE(returned, executed - 2);
}

TEST(MompAgent, SameSeedSameDigestAndLearningChangesTheGate) {
  const std::string text = agentScenario(4, 16);
  const AgentRun a = runAgent(text, 9), b = runAgent(text, 9);
  EXPECT_EQ(a.result.digest_hex, b.result.digest_hex);
  int learned = 0;
  for (const auto& t : a.records) {
    if (t.phase() == "train" && t.agent().executed()) {
      EXPECT_TRUE(t.agent().learned());
      EXPECT_DOUBLE_EQ(t.agent().reward(), t.reward());
    }
    learned += t.agent().learned() ? 1 : 0;
  }
  EXPECT_GE(learned, 8);
  // Untrained mode never learns: the same serves, the same choices in every trial.
  const AgentRun u = runAgent(agentScenario(4, 16, " mode: 'untrained'"), 9);
  bool differs = false;
  for (std::size_t k = 4; k < a.records.size(); ++k) {
    const auto& x = a.records[k].agent();
    const auto& y = u.records[k].agent();
    EXPECT_FALSE(y.learned());
    if (x.coefficient_size() > 0 && y.coefficient_size() > 0 &&
        (x.dominant() != y.dominant() || x.coefficient(0) != y.coefficient(0))) {
      differs = true;
    }
  }
  EXPECT_TRUE(differs) << "learning left every later mixture as the untrained gate had it";
}

// refusal_updates: in a learning phase a refused stroke is learned at once as a miss and the
// gate chooses again; never more than refusal_updates times a trial, never outside learning.
TEST(MompAgent, LearnsRefusedStrokesAtOnceOnlyWhileLearning) {
  const AgentRun a = runAgent(agentScenario(8, 24, " refusal_updates: 3"), 5);
  int refusal_trials = 0;
  for (const auto& t : a.records) {
    const proto::AgentTrialRecord& r = t.agent();
    const double n = metric(t, "momp.refusal_updates");
    EXPECT_EQ(n, r.refusal_updates());
    EXPECT_LE(r.refusal_updates(), 3u);
    if (t.phase() != "train") {
      EXPECT_EQ(r.refusal_updates(), 0u) << "trial " << t.index() << " does not learn";
      continue;
    }
    if (r.refusal_updates() == 0) continue;
    ++refusal_trials;
    EXPECT_TRUE(r.learned());
    // Refused strokes were tried before: the record's reason is the first attempt's.
    if (!r.executed()) {
      EXPECT_FALSE(r.refused().empty());
    }
  }
  // Measured with this seed: refusals in a few of the 24 learning trials.
  EXPECT_GE(refusal_trials, 1);
  const AgentRun off = runAgent(agentScenario(8, 24, " refusal_updates: 0"), 5);
  for (const auto& t : off.records) EXPECT_EQ(t.agent().refusal_updates(), 0u);
  // The untrained phase is identical with and without it: nothing learned there.
  for (std::size_t k = 0; k < 8; ++k) {
    EXPECT_EQ(a.records[k].digest(), off.records[k].digest()) << "trial " << k;
  }
}

// finish_at_rest: a stroke whose only fault is after the hit brakes to a stop instead of being
// refused. Such strokes still return the ball, and with the option off they are refused.
TEST(MompAgent, StrokesFaultyOnlyAfterTheHitBrakeInsteadOfBeingRefused) {
  const AgentRun on = runAgent(agentScenario(40, 0), 11);
  const AgentRun off = runAgent(agentScenario(40, 0, " finish_at_rest: false"), 11);
  int braked = 0, braked_returned = 0, executed_on = 0, executed_off = 0;
  for (std::size_t k = 0; k < on.records.size(); ++k) {
    const auto& t = on.records[k];
    executed_on += t.agent().executed() ? 1 : 0;
    executed_off += off.records[k].agent().executed() ? 1 : 0;
    if (metric(t, "momp.finished_at_rest") != 1.0) continue;
    ++braked;
    braked_returned += t.outcome() == proto::RETURNED_ON ? 1 : 0;
    EXPECT_EQ(metric(t, "arm.stops"), 0.0) << "trial " << k << ": the arm's own guard stopped it";
  }
  // Measured with this seed: some strokes need the brake, and they return their balls.
  EXPECT_GE(braked, 1);
  EXPECT_GE(braked_returned, braked - 1);
  EXPECT_GT(executed_on, executed_off);
}

// ik_seed: MIXTURE and PLANNER choose among the same hitting postures' IK solutions; both meet
// the ball (a stroke the checks pass returns it), and they differ in which solution they take.
TEST(MompAgent, MixtureSeededIkReturnsBallsAsThePlannersDoes) {
  const AgentRun m = runAgent(agentScenario(16, 0), 3);
  const AgentRun p = runAgent(agentScenario(16, 0, " ik_seed: PLANNER"), 3);
  int executed = 0, returned = 0;
  for (const auto& t : m.records) {
    executed += t.agent().executed() ? 1 : 0;
    returned += t.agent().executed() && t.outcome() == proto::RETURNED_ON ? 1 : 0;
  }
  EXPECT_GE(executed, 10);
  EXPECT_GE(returned, executed - 2);
  EXPECT_NE(m.result.digest_hex, p.result.digest_hex);
}

TEST(MompAgent, ResumedStudyEndsWithTheSameDigest) {
  const std::string text = agentScenario(3, 9);
  const AgentRun whole = runAgent(text, 4);
  StudyResult resumed;
  ASSERT_NO_FATAL_FAILURE(killAndResume(text, 4, "ttsim_momp_agent_resume", 7, resumed));
  EXPECT_TRUE(resumed.completed);
  EXPECT_EQ(resumed.digest_hex, whole.result.digest_hex);
}

// Thompson exploration of the gate draws from the agent's "gate" stream only in learning
// phases: the untrained phase chooses exactly as without it, the training phase's choices
// differ, the same seed gives the same digest, and a study killed mid-way resumes to it.
TEST(MompAgent, ExplorationDrawsOnlyWhileLearningAndIsReproducible) {
  const std::string opts = " mode: 'best' bias_feature: true";
  const std::string text =
      agentScenario(4, 10, opts + " exploration: GATING_EXPLORATION_THOMPSON exploration_scale: 5");
  const AgentRun greedy = runAgent(agentScenario(4, 10, opts), 6);
  const AgentRun a = runAgent(text, 6), b = runAgent(text, 6);
  EXPECT_EQ(a.result.digest_hex, b.result.digest_hex);
  ASSERT_EQ(a.records.size(), greedy.records.size());
  bool differs = false;
  for (std::size_t k = 0; k < a.records.size(); ++k) {
    const auto& x = a.records[k].agent();
    const auto& y = greedy.records[k].agent();
    if (k < 4) {
      EXPECT_EQ(a.records[k].digest(), greedy.records[k].digest()) << "untrained trial " << k;
    } else if (x.primitive_size() > 0 && y.primitive_size() > 0 && x.dominant() != y.dominant()) {
      differs = true;
    }
  }
  EXPECT_TRUE(differs) << "Thompson sampling chose as the greedy gate in every training trial";
  StudyResult resumed;
  ASSERT_NO_FATAL_FAILURE(killAndResume(text, 6, "ttsim_momp_agent_explore_resume", 9, resumed));
  EXPECT_EQ(resumed.digest_hex, a.result.digest_hex);
}

TEST(MompAgent, SingleEvaluationUsesOneStrokeAtATime) {
  const int L = library().size();
  const std::string text = std::string(R"(schema_version: 1
name: "momp-single"
world { ball_model { flight { drag_enabled: false magnus_enabled: false } } }
launcher { mode: PAPER_SIMULATION }
oracle {}
arm {}
study { phase { name: "single" trials: 6 } }
plugin { name: "momp" type: "momp_player" config: "library: ')") +
                           libraryPath() +
                           "' planner { drag_k_per_m: 0 } single { primitives: 3 trials_each: 2 }\" }\n";
  const AgentRun r = runAgent(text, 3);
  ASSERT_EQ(r.records.size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) {
    const auto& a = r.records[k].agent();
    EXPECT_EQ(a.mode(), "single");
    if (a.coefficient_size() == 0) continue;
    const int j = static_cast<int>(k / 2);
    EXPECT_EQ(static_cast<int>(a.dominant()), (2 * j + 1) * L / 6);
    EXPECT_EQ(a.coefficient(0), 1.0);
    EXPECT_EQ(a.mixed(), 1u);
  }
  // The running min/max single success is reported once a stroke has been tried.
  EXPECT_FALSE(std::isnan(metric(r.records.back(), "momp.single_success_max")));
}

// Issue 6: every library stroke, replayed alone on the very ball it was demonstrated on (the
// teacher run's seed, launcher and world; trial k replays the stroke of trial k), returns it.
TEST(MompAgent, EveryStrokeReplayedInItsOwnSituationReturnsTheBall) {
  const ma::StrokeLibrary lib = library();
  std::string text = kTeacher;
  text.replace(text.find("name: \"teach\""), 14, "name: \"single\"");
  text = text.substr(0, text.find("plugin {"));
  text += "plugin { name: \"momp\" type: \"momp_player\" config: \"library: '" + libraryPath() +
          "' planner { drag_k_per_m: 0 } single { replay_own: true }\" }\n";
  const AgentRun r = runAgent(text, 5);
  int replayed = 0, executed = 0;
  for (const auto& t : r.records) {
    const auto& a = t.agent();
    if (a.coefficient_size() == 0) continue;
    ++replayed;
    EXPECT_EQ(lib.source[a.dominant()], "momp-teacher seed=5 trial=" + std::to_string(t.index()));
    // A replay the safety checks refuse is one whose imitation crosses a limit the teacher's
    // quintic stayed inside (by < 1 mrad or < 1 mm here); every replay they pass returns the ball.
    if (!a.executed()) continue;
    ++executed;
    EXPECT_EQ(t.outcome(), proto::RETURNED_ON) << "trial " << t.index();
  }
  EXPECT_EQ(replayed, lib.size());
  // Measured: every stroke passes the checks in its own situation here (seed 5; before the
  // planner's fallback flight times, 8 of 10). Over the 300-stroke library
  // (scenarios/paper/replay_sim300.pbtxt) all 300 pass and all 300 return; before MoMP fell
  // back on a refused stroke, 290 passed (the other 10 balls the teacher had played with a
  // fallback flight time because its first stroke came too near the table).
  EXPECT_EQ(executed, lib.size());
}

// Fallback flight times only add strokes: every trial the untrained mixture plays with none
// (planner.flight_time_fallbacks: 0) is the same record, bit for bit, with them; some balls
// whose first stroke the safety checks refused (not an unreachable posture) are now played.
TEST(MompAgent, FlightTimeFallbacksOnlyAddStrokes) {
  const auto scenario = [](int fallbacks) {
    return oracleHead("momp-fallbacks") + "study { phase { name: \"untrained\" trials: 40 } }\n" +
           "plugin { name: \"momp\" type: \"momp_player\" config: \"library: '" + libraryPath() +
           "' planner { drag_k_per_m: 0 flight_time_fallbacks: " + std::to_string(fallbacks) +
           " }\" }\n";
  };
  const AgentRun none = runAgent(scenario(0), 11), some = runAgent(scenario(11), 11);
  ASSERT_EQ(none.records.size(), some.records.size());
  int rescued_refusals = 0, rescued_on = 0;
  for (std::size_t i = 0; i < none.records.size(); ++i) {
    const proto::TrialRecord& a = none.records[i];
    const proto::TrialRecord& b = some.records[i];
    if (a.agent().executed()) {
      EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString()) << "trial " << i;
    } else if (b.agent().executed()) {
      if (a.agent().refused().rfind("unreachable", 0) != 0) ++rescued_refusals;
      rescued_on += b.outcome() == proto::RETURNED_ON;
    }
  }
  EXPECT_GT(rescued_refusals, 0);
  EXPECT_GT(rescued_on, 0);
  EXPECT_GT(some.result.summary.success_rate(), none.result.summary.success_rate());
}

TEST(MompAgent, BadConfigIsNamed) {
  const auto bad = [](const std::string& extra) {
    try {
      runAgent(agentScenario(1, 0, extra), 1);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(bad(" mode: 'sometimes'").find("mode"), std::string::npos) << bad(" mode: 'sometimes'");
  EXPECT_NE(bad(" single { primitives: 100000 }").find("single.primitives = 100000"),
            std::string::npos);
  EXPECT_NE(bad(" finish_deceleration: 1.5").find("finish_deceleration = 1.5"), std::string::npos);
  EXPECT_NE(bad(" finish_delay_s: -1").find("finish_delay_s = -1"), std::string::npos);
  EXPECT_NE(bad(" exploration_scale: -2").find("exploration_scale = -2"), std::string::npos);
  EXPECT_NE(bad(" length_scale_fit: -1").find("length_scale_fit = -1"), std::string::npos);
  const std::string missing = [] {
    try {
      runAgent(std::string(R"(schema_version: 1
name: "x"
launcher { mode: PAPER_SIMULATION }
oracle {}
arm {}
plugin { name: "momp" type: "momp_player" config: "library: '/nonexistent/lib.pb'" })"), 1);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  }();
  EXPECT_NE(missing.find("/nonexistent/lib.pb"), std::string::npos) << missing;
}

// P5's "success of the pruned primitives alone" (momp.pruned_single_success): every stroke of
// the library is evaluated alone, then a gate that prunes eagerly (ε = 0.5, no memory, from the
// first movement) trains; in the test phase the metric is the mean single success of exactly
// the strokes the training pruned, as the records show them (pruned_now).
TEST(MompAgent, PrunedSingleSuccessIsTheMeanOverThePrunedStrokes) {
  const int L = library().size();
  const std::string text =
      std::string(R"(schema_version: 1
name: "momp-pruned-single"
world { ball_model { flight { drag_enabled: false magnus_enabled: false } } }
launcher { mode: PAPER_SIMULATION }
oracle {}
arm {}
study { phase { name: "single" trials: )") +
      std::to_string(2 * L) + R"( } phase { name: "train" trials: 8 learning: true }
        phase { name: "test" trials: 2 } }
plugin { name: "momp" type: "momp_player" config: "library: ')" + libraryPath() +
      "' planner { drag_k_per_m: 0 } single { primitives: " + std::to_string(L) +
      " trials_each: 2 } prune_ratio: 0.5 prune_decay: 0 prune_min_observations: 1\" }\n";
  const AgentRun r = runAgent(text, 7);
  ASSERT_EQ(r.records.size(), static_cast<std::size_t>(2 * L + 10));
  // With primitives = L, evaluation slot j is stroke j: its success over its two balls.
  std::vector<double> rate(static_cast<std::size_t>(L), 0.0);
  for (int k = 0; k < 2 * L; ++k) {
    const auto& t = r.records[static_cast<std::size_t>(k)];
    if (t.agent().coefficient_size() > 0) {
      EXPECT_EQ(static_cast<int>(t.agent().dominant()), k / 2);
    }
    rate[static_cast<std::size_t>(k / 2)] += t.success() ? 0.5 : 0.0;
    EXPECT_TRUE(std::isnan(metric(t, "momp.pruned_single_success"))) << "nothing pruned yet";
  }
  std::vector<bool> pruned(static_cast<std::size_t>(L), false);
  for (const auto& t : r.records) {
    for (unsigned i : t.agent().pruned_now()) pruned[i] = true;
  }
  double sum = 0.0;
  int n = 0;
  for (int i = 0; i < L; ++i) {
    if (!pruned[static_cast<std::size_t>(i)]) continue;
    sum += rate[static_cast<std::size_t>(i)];
    ++n;
  }
  ASSERT_GE(n, 1) << "the eager gate pruned nothing";
  ASSERT_LT(n, L) << "the last active stroke is never pruned";
  const auto& last = r.records.back();
  EXPECT_EQ(last.phase(), "test");
  EXPECT_EQ(metric(last, "momp.pruned"), static_cast<double>(n));
  EXPECT_DOUBLE_EQ(metric(last, "momp.pruned_single_success"), sum / n);
}

// --- CrKR as the supervisory level (MompAgentConfig.crkr, Algorithm 1) ---------------------

// Phases: "demonstrate" (the planner's δ), "untrained" (no learning), "train" (learning),
// "test" (no learning).
// `crkr`: the contents of the crkr block (empty: no CrKR).
std::string crkrScenario(int demos, int before, int train, int test, const std::string& extra = "",
                         const std::string& crkr = "demonstration_phase: 'demonstrate'") {
  std::string s = oracleHead("momp-crkr-test");
  s += "study { phase { name: \"demonstrate\" trials: " + std::to_string(demos) + " }";
  s += " phase { name: \"untrained\" trials: " + std::to_string(before) + " }";
  s += " phase { name: \"train\" trials: " + std::to_string(train) + " learning: true }";
  s += " phase { name: \"test\" trials: " + std::to_string(test) + " } }\n";
  s += "plugin { name: \"momp\" type: \"momp_player\" config: \"library: '" + libraryPath() +
       "' planner { drag_k_per_m: 0 }" +
       (crkr.empty() ? "" : " crkr { " + crkr + " }") + extra + "\" }\n";
  return s;
}

Eigen::VectorXd vec(const google::protobuf::RepeatedField<double>& f) {
  Eigen::VectorXd v(f.size());
  for (int i = 0; i < f.size(); ++i) v[i] = f.Get(i);
  return v;
}

// The demonstrations are the planner's own plays (the same strokes as without CrKR), each
// executed one a sample; CrKR is rebuilt from them with their mean as δ₀; phases without
// learning take the greedy δ̄(s) and add nothing; every learning trial adds its (s, δ, cost).
// Cross-check: a CrKR built here from the records' samples, in the same order, predicts every
// δ the agent used in the phases without learning, and their σ².
TEST(MompAgentCrkr, DemonstrationsSeedCrkrAndEveryLearningTrialAddsASample) {
  const int kDemos = 6, kBefore = 3, kTrain = 8, kTest = 3;
  const AgentRun r = runAgent(crkrScenario(kDemos, kBefore, kTrain, kTest), 3);
  const AgentRun off = runAgent(crkrScenario(kDemos, kBefore, kTrain, kTest, "", ""), 3);
  ASSERT_EQ(r.records.size(), static_cast<std::size_t>(kDemos + kBefore + kTrain + kTest));

  proto::CrkrAgentConfig cc;
  cc.set_demonstration_phase("demonstrate");
  cc = crkr_agent::validatedConfig(cc);
  const kinematics::WamKinematics kin(kinematics::kinematicParamsFromProto(arm::wam7wParams()));
  learning::Crkr demos(crkr_agent::crkrModelConfig(
      cc, Eigen::VectorXd::Zero(crkr_agent::kDeltaDim), Eigen::MatrixXd()));
  std::unique_ptr<learning::Crkr> model;
  int executed_demos = 0, learned = 0;
  for (std::size_t k = 0; k < r.records.size(); ++k) {
    const auto& t = r.records[k];
    const auto& a = t.agent();
    const double samples = metric(t, "momp.crkr_samples");
    if (t.phase() == "demonstrate") {
      // As without CrKR: the planner's δ, the same mixture, the same ball.
      const auto& b = off.records[k].agent();
      EXPECT_EQ(a.executed(), b.executed()) << "trial " << k;
      EXPECT_EQ(a.dominant(), b.dominant()) << "trial " << k;
      EXPECT_EQ(a.hit_t_s(), b.hit_t_s()) << "trial " << k;
      EXPECT_EQ(t.outcome(), off.records[k].outcome()) << "trial " << k;
      if (a.executed()) {
        ASSERT_EQ(a.crkr_state_size(), crkr_agent::kStateDim);
        ASSERT_EQ(a.crkr_delta_size(), crkr_agent::kDeltaDim);
        // The cost of the recorded distance; the executed stroke meets its own plan's ball.
        EXPECT_DOUBLE_EQ(a.crkr_cost(), crkr_agent::trialCost(cc, a.ball_racket_distance_m()));
        EXPECT_LT(a.ball_racket_distance_m(), 0.1) << "trial " << k;
        demos.add(vec(a.crkr_state()), vec(a.crkr_delta()), a.crkr_cost());
        ++executed_demos;
      }
      EXPECT_EQ(samples, executed_demos);
      continue;
    }
    if (!model) {
      ASSERT_GE(executed_demos, 1);
      model = crkr_agent::withDemonstrationPrior(cc, demos, kin);
    }
    ASSERT_EQ(a.crkr_state_size(), crkr_agent::kStateDim) << "trial " << k << ": no s";
    ASSERT_EQ(a.crkr_delta_size(), crkr_agent::kDeltaDim);
    const Eigen::VectorXd s = vec(a.crkr_state()), delta = vec(a.crkr_delta());
    Eigen::VectorXd mean(crkr_agent::kDeltaDim);
    const double var = model->predict(s, mean);
    EXPECT_NEAR(a.crkr_variance(), var, 1e-12) << "trial " << k;
    if (t.phase() == "train") {
      EXPECT_GT((delta - mean).norm(), 1e-9) << "trial " << k << ": a learning trial draws";
      model->add(s, delta, a.crkr_cost());
      ++learned;
    } else {
      EXPECT_LT((delta - mean).cwiseAbs().maxCoeff(), 1e-12) << "trial " << k << ": greedy";
    }
    EXPECT_EQ(samples, executed_demos + learned) << "trial " << k;
  }
  EXPECT_GE(executed_demos, kDemos - 2) << "the planner plays most of these balls";
  EXPECT_EQ(learned, kTrain);
  EXPECT_EQ(metric(r.records.back(), "momp.crkr_samples"), executed_demos + kTrain);
}

TEST(MompAgentCrkr, SameSeedSameDigestAndAResumedStudyEndsWithIt) {
  const std::string text = crkrScenario(4, 2, 5, 2);
  const AgentRun whole = runAgent(text, 4), again = runAgent(text, 4);
  EXPECT_EQ(whole.result.digest_hex, again.result.digest_hex);
  EXPECT_NE(whole.result.digest_hex, runAgent(crkrScenario(4, 2, 5, 2, "", ""), 4).result.digest_hex);
  // Killed inside the demonstrations (before the rebuild) and in training (after it).
  for (std::uint32_t stop : {2u, 8u}) {
    StudyResult resumed;
    ASSERT_NO_FATAL_FAILURE(
        killAndResume(text, 4, "ttsim_momp_crkr_resume_" + std::to_string(stop), stop, resumed));
    EXPECT_TRUE(resumed.completed);
    EXPECT_EQ(resumed.digest_hex, whole.result.digest_hex) << "stopped after " << stop;
  }
}

// crkr_draw_without_learning: the phases without learning draw δ as well (from the trial's own
// "crkr" stream), and still add nothing; the demonstrations are untouched by it.
TEST(MompAgentCrkr, DrawingWithoutLearningExploresButLearnsNothing) {
  const AgentRun greedy = runAgent(crkrScenario(4, 3, 1, 1), 8);
  const AgentRun drawn = runAgent(crkrScenario(4, 3, 1, 1, " crkr_draw_without_learning: true"), 8);
  ASSERT_EQ(greedy.records.size(), drawn.records.size());
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(greedy.records[k].digest(), drawn.records[k].digest()) << "demonstration " << k;
  }
  const double demos = metric(drawn.records[3], "momp.crkr_samples");
  for (std::size_t k = 4; k < 7; ++k) {
    const auto& g = greedy.records[k].agent();
    const auto& d = drawn.records[k].agent();
    ASSERT_EQ(d.crkr_delta_size(), crkr_agent::kDeltaDim);
    ASSERT_EQ(g.crkr_delta_size(), crkr_agent::kDeltaDim);
    EXPECT_GT((vec(d.crkr_delta()) - vec(g.crkr_delta())).norm(), 1e-9) << "trial " << k;
    EXPECT_EQ(metric(drawn.records[k], "momp.crkr_samples"), demos) << "trial " << k;
  }
}

// A bad CrKR setting is a scenario error (the CLI's exit code 2) naming the field.
TEST(MompAgentCrkr, BadConfigIsNamed) {
  const auto bad = [](const std::string& crkr) {
    try {
      runAgent(crkrScenario(1, 1, 1, 1, "", crkr), 1);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    } catch (const std::exception& e) {
      return std::string("not a scenario error: ") + e.what();
    }
    return std::string("no error");
  };
  const std::string ridge = bad("ridge: -1");
  EXPECT_NE(ridge.find("momp: config: crkr.ridge = -1: expected"), std::string::npos) << ridge;
  const std::string phase = bad("demonstration_phase: 'teach'");
  EXPECT_NE(phase.find("crkr.demonstration_phase = 'teach': expected the name of a study phase"),
            std::string::npos)
      << phase;
  const std::string late = bad("demonstration_phase: 'train'");
  EXPECT_NE(late.find("crkr.demonstration_phase = 'train': expected a phase before every other "
                      "one (CrKR's initial policy), but phase 'demonstrate' comes first"),
            std::string::npos)
      << late;
  const std::string scales = bad("kernel_length_scale: [0.3]");
  EXPECT_NE(scales.find("crkr.kernel_length_scale (count) = 1"), std::string::npos) << scales;
  const std::string prior = bad("prior_teacher_plan: true");
  EXPECT_NE(prior.find("crkr.prior_teacher_plan = true: expected false"), std::string::npos)
      << prior;
}

// The rally observer: a rally goes on while the robot returns onto the court within
// good_shot_m of the target; its length counts the robot's returns in a row.
TEST(RallyPlugin, LengthFollowsTheRefereesOutcomes) {
  const AgentRun r = runAgent(agentScenario(20, 0), 6);
  std::uint64_t length = 0;
  for (const auto& t : r.records) {
    const bool on = t.outcome() == proto::RETURNED_ON;
    length = on ? length + 1 : 0;
    EXPECT_EQ(metric(t, "rally.length"), static_cast<double>(length));
    const bool good = on && t.landing_error_m() <= 0.5;
    EXPECT_EQ(metric(t, "rally.opponent_returned"), good ? 1.0 : 0.0);
    if (!good) length = 0;
  }
}

}  // namespace
}  // namespace ttsim
