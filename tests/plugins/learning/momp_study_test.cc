// The P6 study (Fig. 8) on a tiny configuration: its outputs are consistent with each other
// and a bad configuration names the field.
#include "plugins/learning/momp_study.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

namespace ttsim::learning {
namespace {

proto::PrimitiveStudy tinyStudy() {
  proto::PrimitiveStudy s;
  s.set_name("tiny");
  s.set_kind(proto::PRIMITIVE_STUDY_FIG8_MOMP);
  s.set_seed(3);
  s.mutable_demonstration()->set_count(4);
  s.mutable_primitive()->set_basis_count(15);
  s.mutable_momp()->set_train_trials(6);
  s.mutable_momp()->set_eval_trials(4);
  s.mutable_momp()->add_library_size(1);
  s.mutable_momp()->add_library_size(4);
  return s;
}

TEST(MompStudy, TinyStudyIsConsistentAndDeterministic) {
  const std::string dir = ::testing::TempDir() + "/momp_study_tiny";
  const proto::PrimitiveStudyResult a = runMompVelocityStudy(tinyStudy(), dir);
  const proto::MompStudyResult& m = a.momp();
  EXPECT_EQ(m.library_size(), 4u);
  EXPECT_LE(m.single_error_min_rad_s(), m.single_error_max_rad_s());
  EXPECT_GE(m.mix_effective_primitives(), 1.0);
  EXPECT_LE(m.mix_effective_primitives(), 4.0 + 1e-12);
  EXPECT_EQ(m.train_error_rad_s_size(), 6);
  ASSERT_EQ(m.sweep_library_size_size(), 2);
  // A library of one primitive: every mode is that primitive, so MoMP equals the single one.
  EXPECT_NEAR(m.sweep_mix_error_rad_s(0), m.sweep_untrained_error_rad_s(0), 1e-15);
  // The full-size sweep point is the main run.
  EXPECT_EQ(m.sweep_mix_error_rad_s(1), m.mix_error_rad_s());
  EXPECT_EQ(m.sweep_untrained_error_rad_s(1), m.untrained_error_rad_s());
  for (const char* f : {"fig8a.csv", "fig8b.csv", "train_curve.csv", "result.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  }
  EXPECT_EQ(runMompVelocityStudy(tinyStudy(), dir).SerializeAsString(), a.SerializeAsString());
}

TEST(MompStudy, BadConfigurationNamesTheField) {
  proto::PrimitiveStudy s = tinyStudy();
  s.mutable_momp()->add_library_size(9);
  EXPECT_THAT([&] { runMompVelocityStudy(s, ::testing::TempDir() + "/momp_bad"); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr(
                  "momp.library_size = 9: expected 1 ... demonstration.count = 4")));
}

}  // namespace
}  // namespace ttsim::learning
