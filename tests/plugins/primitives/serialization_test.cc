// learning.md §6 check 12: serialisation round trips (binary and text) are bit-identical.
#include <cstdio>
#include <stdexcept>
#include <string>

#include <google/protobuf/text_format.h>
#include <gtest/gtest.h>

#include "plugins/primitives/serialization.h"
#include "test_util.h"

namespace ttsim::primitives {
namespace {

void expectSameRollout(const PrimitiveParameters& a, const PrimitiveParameters& b) {
  Primitive pa(a), pb(b);
  pa.startAsDemonstrated();
  pb.startAsDemonstrated();
  const Eigen::VectorXd goal = a.goal_position.array() + 0.1;
  pa.start(a.start_position, a.start_velocity, a.start_acceleration, goal, a.goal_velocity, a.duration_s);
  pb.start(b.start_position, b.start_velocity, b.start_acceleration, goal, b.goal_velocity, b.duration_s);
  for (int k = 0; k < 200; ++k) {
    pa.step(0.002);
    pb.step(0.002);
    ASSERT_EQ(pa.position(), pb.position()) << "tick " << k;
    ASSERT_EQ(pa.acceleration(), pb.acceleration()) << "tick " << k;
  }
}

void expectSameParameters(const PrimitiveParameters& a, const PrimitiveParameters& b) {
  EXPECT_EQ(a.formulation, b.formulation);
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.basis.centres(), b.basis.centres());
  EXPECT_EQ(a.basis.widths(), b.basis.widths());
  EXPECT_EQ(a.alpha_y, b.alpha_y);
  EXPECT_EQ(a.alpha_z, b.alpha_z);
  EXPECT_EQ(a.duration_s, b.duration_s);
  EXPECT_EQ(a.start_position, b.start_position);
  EXPECT_EQ(a.start_acceleration, b.start_acceleration);
  EXPECT_EQ(a.goal_position, b.goal_position);
  EXPECT_EQ(a.goal_velocity, b.goal_velocity);
  EXPECT_EQ(a.amplitude, b.amplitude);
  EXPECT_EQ(a.dof_names, b.dof_names);
  EXPECT_EQ(a.provenance.SerializeAsString(), b.provenance.SerializeAsString());
  EXPECT_EQ(a.augmented_state.SerializeAsString(), b.augmented_state.SerializeAsString());
}

TEST(Serialization, BinaryAndTextRoundTripsAreBitIdentical) {
  PrimitiveParameters p = imitate(testing::hitSegment(), ImitationOptions{});
  p.name = "hit-0";
  p.augmented_state.set_time_to_hit_s(p.duration_s);
  for (double v : {0.4, -0.9, 0.2}) p.augmented_state.add_hit_position_m(v);
  const proto::DmpModel m = toProto(p);
  proto::DmpModel from_wire;
  ASSERT_TRUE(from_wire.ParseFromString(m.SerializeAsString()));
  const PrimitiveParameters b = fromProto(from_wire);
  expectSameParameters(p, b);
  expectSameRollout(p, b);
  std::string text;
  ASSERT_TRUE(google::protobuf::TextFormat::PrintToString(m, &text));
  proto::DmpModel from_text;
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(text, &from_text));
  const PrimitiveParameters t = fromProto(from_text);
  expectSameParameters(p, t);
  expectSameRollout(p, t);
}

TEST(Serialization, LibraryFilesRoundTrip) {
  std::vector<PrimitiveParameters> lib;
  for (Formulation f : {Formulation::kIjspeert2002, Formulation::kKober2010, Formulation::kMuelling2013}) {
    lib.push_back(testing::randomPrimitive(f, 7, 20, 0.3, 3));
  }
  const proto::DmpLibrary l = toProto(lib, "three");
  for (const char* ext : {".pb", ".pbtxt"}) {
    const std::string path = ::testing::TempDir() + "/primitives_library" + ext;
    writeLibrary(l, path);
    const std::vector<PrimitiveParameters> back = fromProto(readLibrary(path));
    ASSERT_EQ(back.size(), 3u);
    for (size_t i = 0; i < 3; ++i) {
      expectSameParameters(lib[i], back[i]);
      expectSameRollout(lib[i], back[i]);
    }
    std::remove(path.c_str());
  }
  EXPECT_THROW(readLibrary(::testing::TempDir() + "/does_not_exist.pb"), std::runtime_error);
}

TEST(Serialization, IncompleteMessagesAreRejectedByField) {
  proto::DmpModel m = toProto(testing::randomPrimitive(Formulation::kMuelling2013, 2, 10, 0.3, 3));
  m.mutable_dof(1)->mutable_weight()->RemoveLast();
  try {
    fromProto(m);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "DmpModel.dof[1].weight: expected 10, got 9");
  }
  m = toProto(testing::randomPrimitive(Formulation::kMuelling2013, 2, 10, 0.3, 3));
  m.clear_duration_s();
  EXPECT_THROW(fromProto(m), std::invalid_argument);
  m = toProto(testing::randomPrimitive(Formulation::kMuelling2013, 2, 10, 0.3, 3));
  m.set_formulation(proto::PRIMITIVE_FORMULATION_UNSPECIFIED);
  EXPECT_THROW(fromProto(m), std::invalid_argument);
}

}  // namespace
}  // namespace ttsim::primitives
