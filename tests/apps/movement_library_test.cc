// Movement libraries from recorded demonstrations (apps/movement_library.h; issue 6 item 3):
// a short teacher run with the oracle → library, checked against the recordings themselves.
#include "apps/movement_library.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "apps/builder.h"
#include "engine/study.h"
#include "plugins/primitives/primitive.h"
#include "plugins/primitives/serialization.h"

namespace ttsim {
namespace {

const char* kTeacher = R"(schema_version: 1
name: "teacher-test"
world { ball_model { flight { drag_enabled: false magnus_enabled: false } } }
launcher { mode: PAPER_SIMULATION }
oracle {}
arm {}
study { phase { name: "teach" trials: 6 } }
plugin { name: "player" type: "analytic_player"
         config: "drag_k_per_m: 0 teacher {} record_demonstration: true" }
)";

std::vector<proto::TrialRecord> teacherRun(std::uint64_t seed) {
  std::vector<proto::TrialRecord> records;
  StudyOptions o;
  o.seed = seed;
  o.on_trial = [&](const proto::TrialRecord& t) { records.push_back(t); };
  runStudy(loadScenarioText(kTeacher, "teacher.pbtxt", app::validationEnv()),
           app::simulationBuilder(), o);
  return records;
}

const std::vector<proto::TrialRecord>& records() {
  static const std::vector<proto::TrialRecord> r = teacherRun(4);
  return r;
}

app::LibraryBuild successfulLibrary() {
  app::LibraryOptions o;
  o.successful_only = true;
  return app::buildMovementLibrary(records(), "teacher-test seed=4", "test", o);
}

const proto::TrialRecord& trialOf(std::uint32_t index) {
  for (const auto& t : records()) {
    if (t.index() == index) return t;
  }
  throw std::logic_error("no trial " + std::to_string(index));
}

TEST(MovementLibrary, FourPrimitivesPerSuccessfulStrokeWithProvenance) {
  const app::LibraryBuild b = successfulLibrary();
  int on = 0;
  for (const auto& t : records()) on += t.outcome() == proto::RETURNED_ON;
  ASSERT_GT(on, 0);
  EXPECT_EQ(b.strokes_used + static_cast<int>(b.skipped.size()), on);
  EXPECT_EQ(b.demonstrations, 6);
  ASSERT_EQ(b.library.primitive_size(), 4 * on);
  const char* segment[] = {"prepare", "hit", "follow_through", "return"};
  for (int i = 0; i < b.library.primitive_size(); ++i) {
    const auto& m = b.library.primitive(i);
    const std::uint32_t trial = b.trial[static_cast<size_t>(i / 4)];
    EXPECT_EQ(m.provenance().segment(), segment[i % 4]);
    EXPECT_EQ(m.provenance().source(), "teacher-test seed=4 trial=" + std::to_string(trial));
    EXPECT_EQ(m.provenance().sample_period_s(), 0.002);
    const auto& a = m.augmented_state();
    ASSERT_EQ(a.hit_position_m_size(), 3);
    ASSERT_EQ(a.racket_velocity_mps_size(), 3);
    ASSERT_EQ(a.racket_orientation_wxyz_size(), 4);
    ASSERT_EQ(a.joint_position_rad_size(), 7);
    ASSERT_EQ(a.joint_velocity_rad_s_size(), 7);
    EXPECT_GT(a.time_to_hit_s(), 0.0);
    const auto& d = trialOf(trial).demonstration();
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(a.hit_position_m(k), d.ball_at_hit(k));
      EXPECT_EQ(a.racket_velocity_mps(k), d.racket_velocity_mps(k));
    }
    // The quaternion turns the racket's +z into the recorded normal.
    const Eigen::Quaterniond q(a.racket_orientation_wxyz(0), a.racket_orientation_wxyz(1),
                               a.racket_orientation_wxyz(2), a.racket_orientation_wxyz(3));
    const Eigen::Vector3d n(d.racket_normal(0), d.racket_normal(1), d.racket_normal(2));
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    EXPECT_LT((q * Eigen::Vector3d::UnitZ() - n.normalized()).norm(), 1e-12);
  }
}

// Every primitive, rolled out from its own start at the recording's sample period, follows its
// segment of the recorded joint positions; the hit primitive ends at the augmented state's
// q and q̇ at the hit. Bounds: measured on this run (printed: 2.8e-4 rad, 1.3e-5 rad,
// 7.8e-4 rad/s over its strokes) with a factor of about 3–4 margin; what remains is the
// 30-basis LWR fit (Eq. 12) of 500 Hz arm recordings, not an error of the pipeline.
TEST(MovementLibrary, PrimitivesReproduceTheirSegments) {
  const app::LibraryBuild b = successfulLibrary();
  double worst_pos = 0.0, worst_hit_q = 0.0, worst_hit_qd = 0.0;
  for (int i = 0; i < b.library.primitive_size(); ++i) {
    const primitives::PrimitiveParameters p = primitives::fromProto(b.library.primitive(i));
    const auto& d = trialOf(b.trial[static_cast<size_t>(i / 4)]).demonstration();
    const int first = static_cast<int>(p.provenance.first_sample());
    const int count = static_cast<int>(p.provenance.sample_count());
    ASSERT_LE((first + count) * 7, d.q_rad_size());
    primitives::Primitive prim(p);
    prim.startAsDemonstrated();
    Eigen::MatrixXd y(7, count), yd(7, count), ydd(7, count);
    prim.rollout(p.provenance.sample_period_s(), count - 1, y, yd, ydd);
    double err = 0.0;
    for (int k = 0; k < count; ++k) {
      for (int j = 0; j < 7; ++j)
        err = std::max(err, std::abs(y(j, k) - d.q_rad((first + k) * 7 + j)));
    }
    worst_pos = std::max(worst_pos, err);
    // The primitive starts exactly on the recording.
    for (int j = 0; j < 7; ++j) EXPECT_EQ(p.start_position(j), d.q_rad(first * 7 + j));
    if (p.provenance.segment() == "hit") {
      const auto& a = p.augmented_state;
      for (int j = 0; j < 7; ++j) {
        worst_hit_q = std::max(worst_hit_q, std::abs(y(j, count - 1) - a.joint_position_rad(j)));
        worst_hit_qd =
            std::max(worst_hit_qd, std::abs(yd(j, count - 1) - a.joint_velocity_rad_s(j)));
      }
    }
  }
  std::printf(
      "max |y - q_demo| %.3g rad; hit end: |q - q_hit| %.3g rad, |qd - qd_hit| %.3g rad/s\n",
      worst_pos, worst_hit_q, worst_hit_qd);
  EXPECT_LT(worst_pos, 1e-3);
  EXPECT_LT(worst_hit_q, 5e-5);
  EXPECT_LT(worst_hit_qd, 3e-3);
}

TEST(MovementLibrary, FileRoundTripIsBitIdentical) {
  const app::LibraryBuild b = successfulLibrary();
  const std::string bytes = b.library.SerializeAsString();
  for (const char* ext : {".pb", ".pbtxt"}) {
    const std::string path = ::testing::TempDir() + "/movement_library_test" + ext;
    primitives::writeLibrary(b.library, path);
    const proto::DmpLibrary back = primitives::readLibrary(path);
    EXPECT_EQ(back.SerializeAsString(), bytes) << ext;
    // Through the in-memory parameters too.
    const proto::DmpLibrary again = primitives::toProto(primitives::fromProto(back), back.name());
    ASSERT_EQ(again.primitive_size(), back.primitive_size());
    for (int i = 0; i < back.primitive_size(); ++i) {
      EXPECT_EQ(again.primitive(i).SerializeAsString(), back.primitive(i).SerializeAsString());
    }
    std::remove(path.c_str());
  }
}

TEST(MovementLibrary, SameRunSameLibraryBytes) {
  app::LibraryOptions o;
  o.successful_only = true;
  const std::string a =
      app::buildMovementLibrary(teacherRun(4), "s", "n", o).library.SerializeAsString();
  const std::string b =
      app::buildMovementLibrary(records(), "s", "n", o).library.SerializeAsString();
  EXPECT_EQ(a, b);
}

TEST(MovementLibrary, MaxTakesTheFirstStrokesInTrialOrder) {
  app::LibraryOptions o;
  o.successful_only = true;
  o.max_strokes = 1;
  const app::LibraryBuild one = app::buildMovementLibrary(records(), "s", "n", o);
  const app::LibraryBuild all = successfulLibrary();
  ASSERT_EQ(one.library.primitive_size(), 4);
  EXPECT_EQ(one.trial.front(), all.trial.front());
}

TEST(MovementLibrary, BadInputIsNamed) {
  app::LibraryOptions o;
  EXPECT_THROW(app::buildMovementLibrary({}, "s", "n", o), app::LibraryInputError);
  EXPECT_THROW(app::buildMovementLibraryFromRun("/nonexistent/run", o), app::LibraryInputError);
  proto::TrialRecord t = records().front();
  t.mutable_demonstration()->set_contact(false);
  try {
    app::buildMovementLibrary({t}, "s", "n", o);
    ADD_FAILURE() << "no error for a stroke without contact";
  } catch (const app::LibraryInputError& e) {
    EXPECT_NE(std::string(e.what()).find("trial " + std::to_string(t.index())), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("contact = false"), std::string::npos);
  }
  t.mutable_demonstration()->set_contact(true);
  t.mutable_demonstration()->set_contact_t_s(t.demonstration().t0_s() - 1.0);
  EXPECT_THROW(app::buildMovementLibrary({t}, "s", "n", o), app::LibraryInputError);
}

// A stroke segmentStroke rejects (here: the arm standing still, no velocity at contact) is
// skipped and named; the next stroke takes its place; with nothing usable it is an error.
TEST(MovementLibrary, UnsegmentableStrokesAreSkippedAndNamed) {
  app::LibraryOptions o;
  o.successful_only = true;
  o.max_strokes = 1;
  const app::LibraryBuild good = app::buildMovementLibrary(records(), "s", "n", o);
  proto::TrialRecord still = trialOf(good.trial.front());
  auto* d = still.mutable_demonstration();
  for (int i = 7; i < d->q_rad_size(); ++i) d->set_q_rad(i, d->q_rad(i % 7));
  still.set_index(99);
  std::vector<proto::TrialRecord> with_still = {still};
  for (const auto& t : records()) with_still.push_back(t);
  const app::LibraryBuild b = app::buildMovementLibrary(with_still, "s", "n", o);
  ASSERT_EQ(b.skipped.size(), 1u);
  EXPECT_EQ(b.skipped.front().rfind("trial 99: cannot segment", 0), 0u) << b.skipped.front();
  EXPECT_EQ(b.trial, good.trial);
  EXPECT_EQ(b.library.SerializeAsString(), good.library.SerializeAsString());
  EXPECT_THROW(app::buildMovementLibrary({still}, "s", "n", o), app::LibraryInputError);
}

}  // namespace
}  // namespace ttsim
