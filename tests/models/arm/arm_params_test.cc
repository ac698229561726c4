// The embedded parameter file and its validation.
#include "models/arm/arm_params.h"

#include <gtest/gtest.h>

#include <string>

namespace ttsim::arm {
namespace {

std::string errorOf(const std::string& text) {
  try {
    parseArmParams(text, "test.pbtxt");
  } catch (const ArmParamsError& e) {
    return e.what();
  }
  return "";
}

TEST(ArmParams, EmbeddedFileParsesAndValidates) {
  const proto::ArmParams& p = wam7wParams();
  ASSERT_EQ(p.joint_size(), kDof);
  EXPECT_EQ(p.joint(0).name(), "base_yaw");
  EXPECT_DOUBLE_EQ(p.joint(2).dh_d_m(), 0.55);
  EXPECT_DOUBLE_EQ(p.joint(0).mass_kg(), 10.7677);
  EXPECT_DOUBLE_EQ(p.racket().radius_m(), 0.08);  // 16 cm racket (paper §3.1)
  EXPECT_GE(p.source_size(), 5);
  EXPECT_EQ(&p, &wam7wParams());  // parsed once
}

TEST(ArmParams, UnknownFieldIsAnErrorWithLineAndColumn) {
  const std::string e = errorOf("schema_version: 1\nmass_kgg: 3\n");
  EXPECT_NE(e.find("test.pbtxt:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("mass_kgg"), std::string::npos) << e;
}

TEST(ArmParams, ValidationNamesTheFieldAndValue) {
  proto::ArmParams p = wam7wParams();
  p.mutable_joint(3)->set_q_max_rad(-1.0);
  try {
    validateArmParams(p);
    FAIL() << "expected ArmParamsError";
  } catch (const ArmParamsError& e) {
    EXPECT_NE(std::string(e.what()).find("joint[3].q_max_rad = -1"), std::string::npos) << e.what();
  }
  p = wam7wParams();
  p.mutable_joint()->RemoveLast();
  EXPECT_NE(errorOf(p.DebugString()).find("joint (count) = 6, expected 7"), std::string::npos);
  p = wam7wParams();
  p.mutable_racket()->clear_mass_kg();
  EXPECT_NE(errorOf(p.DebugString()).find("racket.mass_kg is not set"), std::string::npos);
  p = wam7wParams();
  p.set_rest_q_rad(3, 3.5);
  EXPECT_NE(errorOf(p.DebugString()).find("rest_q_rad[3]"), std::string::npos);
}

TEST(ArmParams, TransmissionFieldsAreChecked) {
  proto::ArmParams p = wam7wParams();
  p.mutable_motor_torque_max_nm()->RemoveLast();
  EXPECT_NE(errorOf(p.DebugString()).find("motor_torque_max_nm (count) = 6, expected 7"),
            std::string::npos) << errorOf(p.DebugString());
  p = wam7wParams();
  p.set_motor_torque_max_nm(4, 0.0);
  EXPECT_NE(errorOf(p.DebugString()).find("motor_torque_max_nm[4] = 0, expected > 0"),
            std::string::npos);
  p = wam7wParams();
  p.set_motor_rotor_inertia_kgm2(6, -1e-6);
  EXPECT_NE(errorOf(p.DebugString()).find("motor_rotor_inertia_kgm2[6]"), std::string::npos);
  // A singular j2mp (the shoulder differential's two rows made equal) cannot be inverted.
  p = wam7wParams();
  for (int c = 0; c < kDof; ++c) p.set_j2mp(2 * kDof + c, p.j2mp(1 * kDof + c));
  EXPECT_NE(errorOf(p.DebugString()).find("j2mp (smallest singular value)"), std::string::npos)
      << errorOf(p.DebugString());
}

}  // namespace
}  // namespace ttsim::arm
