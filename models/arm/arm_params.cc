#include "models/arm/arm_params.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <Eigen/Core>
#include <Eigen/SVD>

#include <cmath>
#include <sstream>

extern const char kTtsimWam7wParams[];

namespace ttsim::arm {
namespace {

// Collects the first parse error as "label:line:col: message" (1-based).
class FirstError : public google::protobuf::io::ErrorCollector {
 public:
  explicit FirstError(std::string label) : label_(std::move(label)) {}
  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    if (!text_.empty()) return;
    std::ostringstream os;
    os << label_ << ":" << line + 1 << ":" << column + 1 << ": " << message;
    text_ = os.str();
  }
  const std::string& text() const { return text_; }

 private:
  std::string label_;
  std::string text_;
};

[[noreturn]] void fail(const std::string& field, double value, const std::string& expected) {
  std::ostringstream os;
  os.precision(17);
  os << "arm parameters: " << field << " = " << value << ", expected " << expected;
  throw ArmParamsError(os.str());
}
[[noreturn]] void missing(const std::string& field) {
  throw ArmParamsError("arm parameters: " + field + " is not set");
}

void finite(const std::string& field, double v) {
  if (!std::isfinite(v)) fail(field, v, "a finite number");
}
void positive(const std::string& field, double v) {
  finite(field, v);
  if (!(v > 0.0)) fail(field, v, "> 0");
}
void nonNegative(const std::string& field, double v) {
  finite(field, v);
  if (!(v >= 0.0)) fail(field, v, ">= 0");
}
void checkVec3(const std::string& field, bool has, const proto::Vec3& v) {
  if (!has) missing(field);
  if (!v.has_x() || !v.has_y() || !v.has_z()) missing(field + ".{x,y,z}");
  finite(field + ".x", v.x());
  finite(field + ".y", v.y());
  finite(field + ".z", v.z());
}

}  // namespace

void validateArmParams(const proto::ArmParams& p) {
  if (!p.has_schema_version()) missing("schema_version");
  if (p.schema_version() != kArmSchemaVersion) {
    fail("schema_version", p.schema_version(), std::to_string(kArmSchemaVersion));
  }
  if (p.joint_size() != kDof) fail("joint (count)", p.joint_size(), "7");
  for (int i = 0; i < kDof; ++i) {
    const auto& j = p.joint(i);
    const std::string f = "joint[" + std::to_string(i) + "].";
#define TTSIM_REQUIRE(name) \
  if (!j.has_##name()) missing(f + #name)
    TTSIM_REQUIRE(dh_a_m);
    TTSIM_REQUIRE(dh_alpha_rad);
    TTSIM_REQUIRE(dh_d_m);
    TTSIM_REQUIRE(dh_theta_offset_rad);
    TTSIM_REQUIRE(mass_kg);
    TTSIM_REQUIRE(inertia_kgm2);
    TTSIM_REQUIRE(q_min_rad);
    TTSIM_REQUIRE(q_max_rad);
    TTSIM_REQUIRE(velocity_max_radps);
    TTSIM_REQUIRE(acceleration_max_radps2);
    TTSIM_REQUIRE(torque_max_nm);
    TTSIM_REQUIRE(kp_nm_per_rad);
    TTSIM_REQUIRE(kd_nms_per_rad);
    TTSIM_REQUIRE(viscous_friction_nms_per_rad);
    TTSIM_REQUIRE(coulomb_friction_nm);
#undef TTSIM_REQUIRE
    finite(f + "dh_a_m", j.dh_a_m());
    finite(f + "dh_alpha_rad", j.dh_alpha_rad());
    finite(f + "dh_d_m", j.dh_d_m());
    finite(f + "dh_theta_offset_rad", j.dh_theta_offset_rad());
    positive(f + "mass_kg", j.mass_kg());
    checkVec3(f + "com_m", j.has_com_m(), j.com_m());
    const auto& I = j.inertia_kgm2();
    if (!I.has_ixx() || !I.has_iyy() || !I.has_izz() || !I.has_ixy() || !I.has_ixz() ||
        !I.has_iyz()) {
      missing(f + "inertia_kgm2.{ixx,iyy,izz,ixy,ixz,iyz}");
    }
    positive(f + "inertia_kgm2.ixx", I.ixx());
    positive(f + "inertia_kgm2.iyy", I.iyy());
    positive(f + "inertia_kgm2.izz", I.izz());
    finite(f + "inertia_kgm2.ixy", I.ixy());
    finite(f + "inertia_kgm2.ixz", I.ixz());
    finite(f + "inertia_kgm2.iyz", I.iyz());
    // Triangle inequality of principal moments, checked on the diagonal (necessary).
    if (I.ixx() + I.iyy() < I.izz() || I.iyy() + I.izz() < I.ixx() ||
        I.izz() + I.ixx() < I.iyy()) {
      fail(f + "inertia_kgm2 (diagonal)", I.ixx(), "moments satisfying the triangle inequality");
    }
    finite(f + "q_min_rad", j.q_min_rad());
    finite(f + "q_max_rad", j.q_max_rad());
    if (!(j.q_min_rad() < j.q_max_rad())) fail(f + "q_max_rad", j.q_max_rad(), "> q_min_rad");
    positive(f + "velocity_max_radps", j.velocity_max_radps());
    positive(f + "acceleration_max_radps2", j.acceleration_max_radps2());
    positive(f + "torque_max_nm", j.torque_max_nm());
    nonNegative(f + "kp_nm_per_rad", j.kp_nm_per_rad());
    nonNegative(f + "kd_nms_per_rad", j.kd_nms_per_rad());
    nonNegative(f + "viscous_friction_nms_per_rad", j.viscous_friction_nms_per_rad());
    nonNegative(f + "coulomb_friction_nm", j.coulomb_friction_nm());
    for (int c = 0; c < j.collision_size(); ++c) {
      const auto& cap = j.collision(c);
      const std::string fc = f + "collision[" + std::to_string(c) + "].";
      checkVec3(fc + "a_m", cap.has_a_m(), cap.a_m());
      checkVec3(fc + "b_m", cap.has_b_m(), cap.b_m());
      if (!cap.has_radius_m()) missing(fc + "radius_m");
      positive(fc + "radius_m", cap.radius_m());
    }
  }
  if (!p.has_racket()) missing("racket");
  const auto& r = p.racket();
  if (!r.has_radius_m()) missing("racket.radius_m");
  if (!r.has_thickness_m()) missing("racket.thickness_m");
  if (!r.has_mass_kg()) missing("racket.mass_kg");
  positive("racket.radius_m", r.radius_m());
  positive("racket.thickness_m", r.thickness_m());
  nonNegative("racket.mass_kg", r.mass_kg());
  checkVec3("racket.center_in_flange_m", r.has_center_in_flange_m(), r.center_in_flange_m());
  checkVec3("racket.normal_in_flange", r.has_normal_in_flange(), r.normal_in_flange());
  const auto& n = r.normal_in_flange();
  const double nn = std::sqrt(n.x() * n.x() + n.y() * n.y() + n.z() * n.z());
  if (std::abs(nn - 1.0) > 1e-12) fail("racket.normal_in_flange (norm)", nn, "1 (a unit vector)");
  // The racket frame is built from the flange z axis and the normal, so they must differ.
  const double cz = n.z();
  if (std::abs(cz) > 1.0 - 1e-9) fail("racket.normal_in_flange.z", cz, "a normal not along flange z");

  if (!p.has_base_to_shoulder_m()) missing("base_to_shoulder_m");
  finite("base_to_shoulder_m", p.base_to_shoulder_m());
  if (!p.has_base_qw() || !p.has_base_qx() || !p.has_base_qy() || !p.has_base_qz()) {
    missing("base_q{w,x,y,z}");
  }
  const double qn = std::sqrt(p.base_qw() * p.base_qw() + p.base_qx() * p.base_qx() +
                              p.base_qy() * p.base_qy() + p.base_qz() * p.base_qz());
  if (std::abs(qn - 1.0) > 1e-12) fail("base_q (norm)", qn, "1 (a unit quaternion)");
  if (!p.has_gravity_mps2()) missing("gravity_mps2");
  nonNegative("gravity_mps2", p.gravity_mps2());
  if (!p.has_control_rate_hz()) missing("control_rate_hz");
  positive("control_rate_hz", p.control_rate_hz());
  if (p.control_rate_hz() != 500.0) fail("control_rate_hz", p.control_rate_hz(), "500 (the WAM bus)");
  if (p.rest_q_rad_size() != kDof) fail("rest_q_rad (count)", p.rest_q_rad_size(), "7");
  for (int i = 0; i < kDof; ++i) {
    const double q = p.rest_q_rad(i);
    if (!(q >= p.joint(i).q_min_rad() && q <= p.joint(i).q_max_rad())) {
      fail("rest_q_rad[" + std::to_string(i) + "]", q, "inside the joint's limits");
    }
  }
  if (p.j2mp_size() != kDof * kDof) fail("j2mp (count)", p.j2mp_size(), "49");
  for (int i = 0; i < kDof * kDof; ++i) finite("j2mp[" + std::to_string(i) + "]", p.j2mp(i));
  {
    // The transmission inverts j2mp (m2jp = j2mp⁻¹, as libbarrett's LowLevelWam does).
    Eigen::Matrix<double, kDof, kDof> J;
    for (int r = 0; r < kDof; ++r) {
      for (int c = 0; c < kDof; ++c) J(r, c) = p.j2mp(r * kDof + c);
    }
    const Eigen::JacobiSVD<Eigen::Matrix<double, kDof, kDof>> svd(J);
    const double smin = svd.singularValues()(kDof - 1), smax = svd.singularValues()(0);
    if (!(smin > 1e-9 * smax)) fail("j2mp (smallest singular value)", smin, "an invertible matrix");
  }
  if (p.motor_torque_max_nm_size() != kDof) {
    fail("motor_torque_max_nm (count)", p.motor_torque_max_nm_size(), "7 (one per motor)");
  }
  if (p.motor_rotor_inertia_kgm2_size() != kDof) {
    fail("motor_rotor_inertia_kgm2 (count)", p.motor_rotor_inertia_kgm2_size(), "7 (one per motor)");
  }
  for (int i = 0; i < kDof; ++i) {
    positive("motor_torque_max_nm[" + std::to_string(i) + "]", p.motor_torque_max_nm(i));
    nonNegative("motor_rotor_inertia_kgm2[" + std::to_string(i) + "]", p.motor_rotor_inertia_kgm2(i));
  }
  if (!p.has_table_stop_distance_m()) missing("table_stop_distance_m");
  nonNegative("table_stop_distance_m", p.table_stop_distance_m());
  if (!p.has_return_to_rest_s()) missing("return_to_rest_s");
  positive("return_to_rest_s", p.return_to_rest_s());
}

proto::ArmParams parseArmParams(const std::string& text, const std::string& label) {
  proto::ArmParams p;
  google::protobuf::TextFormat::Parser parser;
  FirstError errors(label);
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(text, &p)) {
    throw ArmParamsError(errors.text().empty() ? label + ": parse error" : errors.text());
  }
  validateArmParams(p);
  return p;
}

const char* wam7wParamsText() { return kTtsimWam7wParams; }

const proto::ArmParams& wam7wParams() {
  static const proto::ArmParams params = parseArmParams(kTtsimWam7wParams, "wam7w.pbtxt");
  return params;
}

}  // namespace ttsim::arm
