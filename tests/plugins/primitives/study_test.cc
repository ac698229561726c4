// The paper's primitive studies (P1 Fig. 4, P2 Fig. 5, P3 Table 2) run from configurations.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <google/protobuf/text_format.h>
#include <gtest/gtest.h>

#include "engine/scenario.h"

#include "plugins/primitives/study.h"

namespace ttsim::primitives {
namespace {

proto::PrimitiveStudy parse(const std::string& text) {
  proto::PrimitiveStudy s;
  if (!google::protobuf::TextFormat::ParseFromString(text, &s)) throw std::runtime_error("bad text proto");
  return s;
}

std::string slurp(const std::string& path) {
  std::ifstream is(path);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

const proto::DmpGoalChangeResult& byFormulation(const proto::PrimitiveStudyResult& r,
                                                proto::PrimitiveFormulation f) {
  for (const auto& g : r.goal_change()) {
    if (g.formulation() == f) return g;
  }
  throw std::runtime_error("formulation missing");
}

// P1 / Fig. 4, goal known at the start: Ijspeert cannot reach the new final velocity; the
// modified primitive is an order of magnitude more accurate than Ijspeert. Against Kober 2010
// the at-start errors genuinely tie (README "Fig. 4"): both end at η × the imitation's own
// residual at T_f — exactly for the modified primitive (its error state starts at 0 and obeys a
// linear ODE driven by η f), up to the decayed start transient for Kober — and both
// imitations leave the same residual.
TEST(PrimitiveStudy, Fig4GoalShiftAtStart) {
  const std::string dir = ::testing::TempDir() + "/prim_fig4";
  const auto r = runPrimitiveStudy(parse("name: 'fig4' kind: PRIMITIVE_STUDY_FIG4_GOAL_CHANGE write_library: false"), dir);
  ASSERT_EQ(r.goal_change_size(), 3);
  const auto& ij = byFormulation(r, proto::PRIMITIVE_FORMULATION_IJSPEERT_2002);
  const auto& kb = byFormulation(r, proto::PRIMITIVE_FORMULATION_KOBER_2010);
  const auto& mu = byFormulation(r, proto::PRIMITIVE_FORMULATION_MUELLING_2013);
  EXPECT_LT(mu.mean_position_error_rad() * 10.0, ij.mean_position_error_rad());
  EXPECT_LT(mu.mean_velocity_error_rad_s() * 10.0, ij.mean_velocity_error_rad_s());
  // With the change known at t = 0, Kober's linear target is tracked for ~12 time constants
  // 2τ/α_y; both hitting formulations then end within the imitation residual (same order).
  EXPECT_LT(mu.mean_velocity_error_rad_s(), 0.05);
  EXPECT_LT(kb.mean_velocity_error_rad_s(), 0.05);
  ASSERT_EQ(mu.forcing_scale_size(), 7);
  for (int d = 0; d < 7; ++d) {
    // e(T_f) = η e_demo(T_f), the modified primitive's η = exp(0.15) on every DoF.
    EXPECT_NEAR(mu.forcing_scale(d), std::exp(0.15), 1e-12);
    EXPECT_NEAR(mu.position_error_rad(d), mu.forcing_scale(d) * mu.reproduction_position_error_rad(d),
                1e-9 * mu.position_error_rad(d) + 1e-14);
    EXPECT_NEAR(mu.velocity_error_rad_s(d), mu.forcing_scale(d) * mu.reproduction_velocity_error_rad_s(d),
                1e-9 * mu.velocity_error_rad_s(d) + 1e-12);
    // Kober: the same law, up to its start transient (decayed by T_f to ~1e-4 of the change).
    EXPECT_NEAR(kb.position_error_rad(d),
                std::abs(kb.forcing_scale(d)) * kb.reproduction_position_error_rad(d), 2e-5);
  }
  // The two imitations' residuals agree, so the at-start final errors tie (within 20 %).
  EXPECT_NEAR(kb.mean_reproduction_position_error_rad(), mu.mean_reproduction_position_error_rad(),
              0.2 * mu.mean_reproduction_position_error_rad());
  EXPECT_NEAR(kb.mean_position_error_rad(), mu.mean_position_error_rad(), 0.2 * mu.mean_position_error_rad());
  EXPECT_NEAR(kb.mean_velocity_error_rad_s(), mu.mean_velocity_error_rad_s(), 0.2 * mu.mean_velocity_error_rad_s());
  for (const char* f : {"fig4_errors.csv", "fig4_trajectories.csv", "fig4_position.svg", "fig4_velocity.svg",
                        "result.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  }
  EXPECT_NE(slurp(dir + "/fig4_position.svg").find("<polyline"), std::string::npos);
}

// P1 / Fig. 4 with the change commanded during the movement (the table-tennis case: the hitting
// point is refined as the ball approaches; §2.3.2's "fast movement changes"): the modified
// primitive beats both by a wide margin. Its re-planned target absorbs the change and its error
// state is untouched (η kept from the start), so it ends with exactly the imitation's residual;
// Kober's linear target jumps with half the movement left.
TEST(PrimitiveStudy, Fig4GoalShiftDuringTheMovement) {
  const auto r = runPrimitiveStudy(
      parse("kind: PRIMITIVE_STUDY_FIG4_GOAL_CHANGE change_time_fraction: 0.5 write_library: false"),
      ::testing::TempDir() + "/prim_fig4_online");
  const auto& ij = byFormulation(r, proto::PRIMITIVE_FORMULATION_IJSPEERT_2002);
  const auto& kb = byFormulation(r, proto::PRIMITIVE_FORMULATION_KOBER_2010);
  const auto& mu = byFormulation(r, proto::PRIMITIVE_FORMULATION_MUELLING_2013);
  for (const auto* other : {&ij, &kb}) {
    EXPECT_LT(mu.mean_position_error_rad() * 5.0, other->mean_position_error_rad());
    EXPECT_LT(mu.mean_velocity_error_rad_s() * 5.0, other->mean_velocity_error_rad_s());
  }
  for (int d = 0; d < 7; ++d) {
    EXPECT_NEAR(mu.position_error_rad(d), mu.reproduction_position_error_rad(d), 1e-12);
    EXPECT_NEAR(mu.velocity_error_rad_s(d), mu.reproduction_velocity_error_rad_s(d), 1e-10);
  }
}

// P2 / Fig. 5: the modified primitive has the smallest peak acceleration after the change.
TEST(PrimitiveStudy, Fig5ModifiedPrimitiveHasTheSmallestPeakAcceleration) {
  const std::string dir = ::testing::TempDir() + "/prim_fig5";
  const auto r = runPrimitiveStudy(parse("kind: PRIMITIVE_STUDY_FIG5_ACCELERATION write_library: false"), dir);
  const auto& ij = byFormulation(r, proto::PRIMITIVE_FORMULATION_IJSPEERT_2002);
  const auto& kb = byFormulation(r, proto::PRIMITIVE_FORMULATION_KOBER_2010);
  const auto& mu = byFormulation(r, proto::PRIMITIVE_FORMULATION_MUELLING_2013);
  EXPECT_LT(mu.max_peak_acceleration_rad_s2(), kb.max_peak_acceleration_rad_s2());
  EXPECT_LT(mu.max_peak_acceleration_rad_s2(), ij.max_peak_acceleration_rad_s2());
  EXPECT_LT(mu.plot_dof_peak_acceleration_rad_s2(), kb.plot_dof_peak_acceleration_rad_s2());
  EXPECT_LT(mu.plot_dof_peak_acceleration_rad_s2(), ij.plot_dof_peak_acceleration_rad_s2());
  EXPECT_TRUE(std::filesystem::exists(dir + "/fig5_acceleration.svg"));
}

// P3 / Table 2 (reduced sample count for speed): position shifts dominate the error; a pure
// final-velocity shift does not change the modified primitive's error at all (e = η e_demo and η
// does not depend on ġ_f). Byte-identical output on a re-run.
TEST(PrimitiveStudy, Table2PerturbationsAndDeterminism) {
  const std::string text =
      "kind: PRIMITIVE_STUDY_TABLE2_PERTURBATION seed: 4 samples_per_configuration: 24 "
      "demonstration { count: 3 } write_library: true";
  const std::string d1 = ::testing::TempDir() + "/prim_t2a", d2 = ::testing::TempDir() + "/prim_t2b";
  const auto r = runPrimitiveStudy(parse(text), d1);
  runPrimitiveStudy(parse(text), d2);
  ASSERT_EQ(r.perturbation_size(), 5);
  const auto& pos2 = r.perturbation(0);
  const auto& pos1 = r.perturbation(1);
  const auto& vel2 = r.perturbation(2);
  const auto& vel1 = r.perturbation(3);
  EXPECT_EQ(pos2.configuration().name(), "pos2");
  EXPECT_GT(pos2.position_error_mean_rad(), pos1.position_error_mean_rad());
  EXPECT_GT(pos1.position_error_mean_rad(), vel1.position_error_mean_rad());
  EXPECT_NEAR(vel2.position_error_mean_rad(), vel1.position_error_mean_rad(), 1e-12);
  EXPECT_NEAR(vel2.velocity_error_mean_rad_s(), vel1.velocity_error_mean_rad_s(), 1e-10);
  for (const auto& p : r.perturbation()) {
    EXPECT_LT(p.position_error_mean_rad(), 0.01);
    EXPECT_LT(p.velocity_error_mean_rad_s(), 0.2);
    EXPECT_GT(p.position_error_std_rad(), 0.0);
  }
  for (const char* f : {"result.json", "table2.csv", "table2_samples.csv", "table2_position_cdf.svg",
                        "library.pb", "library.pbtxt"}) {
    EXPECT_EQ(slurp(d1 + "/" + f), slurp(d2 + "/" + f)) << f;
  }
}

// The shipped configuration files are scenarios with a primitive_study block (kind set, values sane).
TEST(PrimitiveStudy, PaperConfigurationFilesParse) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(TTSIM_SOURCE_DIR) + "/scenarios/paper")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("primitives_", 0) != 0 || entry.path().extension() != ".pbtxt") continue;
    // Each is a scenario file whose primitive_study block `ttsim run` dispatches.
    const LoadedScenario sc = loadScenarioFile(entry.path().string());
    ASSERT_TRUE(sc.scenario.has_primitive_study()) << name;
    const proto::PrimitiveStudy& s = sc.scenario.primitive_study();
    EXPECT_NE(s.kind(), proto::PRIMITIVE_STUDY_KIND_UNSPECIFIED) << name;
    EXPECT_EQ(s.name() + ".pbtxt", name);
    if (s.kind() == proto::PRIMITIVE_STUDY_TABLE2_PERTURBATION) {
      EXPECT_EQ(s.perturbation_size(), 5) << name;
    }
    ++files;
  }
  EXPECT_EQ(files, 4);
}

TEST(PrimitiveStudy, RejectsBadConfiguration) {
  const std::string dir = ::testing::TempDir() + "/prim_bad";
  EXPECT_THROW(runPrimitiveStudy(parse("name: 'x'"), dir), std::invalid_argument);
  EXPECT_THROW(runPrimitiveStudy(parse("kind: PRIMITIVE_STUDY_FIG4_GOAL_CHANGE plot_dof: 7"), dir),
               std::invalid_argument);
  EXPECT_THROW(runPrimitiveStudy(parse("kind: PRIMITIVE_STUDY_FIG4_GOAL_CHANGE change_time_fraction: 1.0"), dir),
               std::invalid_argument);
}

}  // namespace
}  // namespace ttsim::primitives
