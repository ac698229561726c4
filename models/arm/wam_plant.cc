#include "models/arm/wam_plant.h"

#include <Eigen/LU>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "models/arm/arm_params.h"
#include "models/arm/rigid_body.h"
#include "models/arm/simbody_include.h"
#include "models/arm/transmission.h"

namespace ttsim::arm {

using SimTK::Inertia;
using SimTK::MassProperties;
using SimTK::Mat33;
using SimTK::MobilizedBody;
using SimTK::Rotation;
using SimTK::Stage;
using SimTK::Transform;
using SimTK::Vec3;

const char* integratorName(IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::kSemiExplicitEuler: return "SemiExplicitEuler";
    case IntegratorKind::kSemiExplicitEuler2: return "SemiExplicitEuler2";
    case IntegratorKind::kRungeKutta3: return "RungeKutta3";
    case IntegratorKind::kRungeKuttaMerson: return "RungeKuttaMerson";
    case IntegratorKind::kRungeKuttaFeldberg: return "RungeKuttaFeldberg";
    case IntegratorKind::kVerlet: return "Verlet";
    case IntegratorKind::kSemiExplicitEulerDirect: return "SemiExplicitEulerDirect";
  }
  return "?";
}

const char* backendName(DynamicsBackend backend) {
  switch (backend) {
    case DynamicsBackend::kSimbody: return "Simbody";
    case DynamicsBackend::kEigen: return "Eigen";
  }
  return "?";
}

namespace {

Vec3 vec3(const proto::Vec3& v) { return Vec3(v.x(), v.y(), v.z()); }

Eigen::Isometry3d toEigen(const Transform& X) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = X.R()[r][c];
    out.translation()[r] = X.p()[r];
  }
  return out;
}

// Standard-DH child-frame placement Tz(d) Tx(a) Rx(alpha) (the joint rotation excluded).
Transform dhFixed(const proto::ArmJoint& j) {
  return Transform(Rotation(j.dh_alpha_rad(), SimTK::XAxis), Vec3(j.dh_a_m(), 0.0, j.dh_d_m()));
}

// Joint friction inside the integration step: τ = −b u − c tanh(u / ε) on every joint.
class FrictionForce : public SimTK::Force::Custom::Implementation {
 public:
  FrictionForce(std::vector<MobilizedBody::Pin> pins, Vector7d b, Vector7d c, double eps)
      : pins_(std::move(pins)), b_(b), c_(c), eps_(eps) {}
  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>&,
                 SimTK::Vector_<Vec3>&, SimTK::Vector& mobility) const override {
    for (int i = 0; i < kDof; ++i) {
      const double u = pins_[i].getRate(s);
      pins_[i].applyOneMobilityForce(s, SimTK::MobilizerUIndex(0),
                                     -b_[i] * u - c_[i] * std::tanh(u / eps_), mobility);
    }
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0.0; }
  bool dependsOnlyOnPositions() const override { return false; }

 private:
  std::vector<MobilizedBody::Pin> pins_;
  Vector7d b_, c_;
  double eps_;
};

// The options' consistency, for both backends.
void checkOptions(const PlantOptions& o, double period_s) {
  if (o.backend == DynamicsBackend::kEigen &&
      o.integrator != IntegratorKind::kSemiExplicitEulerDirect) {
    throw std::invalid_argument(
        std::string("WamPlant: the Eigen dynamics backend steps only SemiExplicitEulerDirect; the "
                    "integrator ") +
        integratorName(o.integrator) + " needs backend = kSimbody");
  }
  if (o.integrator == IntegratorKind::kSemiExplicitEuler ||
      o.integrator == IntegratorKind::kSemiExplicitEulerDirect) {
    const double n = period_s / o.fixed_step_s;
    if (!(o.fixed_step_s > 0.0) || std::abs(n - std::round(n)) > 1e-9) {
      throw std::invalid_argument("WamPlant: fixed_step_s = " + std::to_string(o.fixed_step_s) +
                                  " must divide the control period " + std::to_string(period_s));
    }
  }
  // Explicit friction is unstable at the 2 ms step: the wrist's effective inertia is so
  // small (the links' alone, without the cable transmission's rotors) that h·b/M > 2 for its
  // viscous friction (measured: the wrist diverges within 0.3 s of a stroke). Friction
  // therefore needs an error-controlled integrator.
  // kSemiExplicitEulerDirect treats the viscous part implicitly (see directPeriod).
  if (o.friction && o.integrator == IntegratorKind::kSemiExplicitEuler) {
    throw std::invalid_argument(
        std::string("WamPlant: the friction option needs an error-controlled integrator "
                    "(RungeKuttaMerson, RungeKutta3, ...) or SemiExplicitEulerDirect, got ") +
        integratorName(o.integrator));
  }
  if (o.cable_transmission && o.integrator != IntegratorKind::kSemiExplicitEulerDirect) {
    throw std::invalid_argument(
        std::string("WamPlant: the cable_transmission option (reflected rotor inertia) needs "
                    "SemiExplicitEulerDirect, got ") +
        integratorName(o.integrator));
  }
  if (o.friction && !(o.friction_smoothing_radps > 0.0)) {
    throw std::invalid_argument("WamPlant: friction_smoothing_radps must be > 0");
  }
}

struct SimbodyPlant {
  SimbodyPlant(const proto::ArmParams& p, const PlantOptions& o)
      : opt(o),
        period(1.0 / p.control_rate_hz()),
        matter(sys),
        forces(sys),
        gravity(forces, matter, -SimTK::ZAxis, p.gravity_mps2()),
        discrete(forces, matter) {
    if (o.cable_transmission) {
      const CableTransmission tr(p);
      Mr = tr.reflectedInertia();
    }
    // Ground → DH frame 0: the base rotation, then base_to_shoulder_m along the rotated z.
    const Rotation R_G0(SimTK::Quaternion(p.base_qw(), p.base_qx(), p.base_qy(), p.base_qz()));
    X_G0 = Transform(R_G0, R_G0 * Vec3(0.0, 0.0, p.base_to_shoulder_m()));

    // Racket frame in the flange (link 7) frame, as in plugins/kinematics.
    const Vec3 n = vec3(p.racket().normal_in_flange());
    Vec3 x = Vec3(0, 0, 1) - SimTK::dot(n, Vec3(0, 0, 1)) * n;
    x = x / x.norm();
    const Vec3 y = SimTK::cross(n, x);
    Mat33 R;
    for (int r = 0; r < 3; ++r) {
      R[r][0] = x[r];
      R[r][1] = y[r];
      R[r][2] = n[r];
    }
    p_7R = vec3(p.racket().center_in_flange_m());
    X_7R = Transform(Rotation(R, true), p_7R);

    SimTK::MobilizedBody* parent = &matter.updGround();
    pins.reserve(kDof);  // `parent` points into it
    total_mass = 0.0;
    for (int i = 0; i < kDof; ++i) {
      const auto& j = p.joint(i);
      const auto& c = j.inertia_kgm2();
      // libbarrett gives the inertia matrix about the COM; Simbody wants it about the origin.
      const Vec3 com = vec3(j.com_m());
      Inertia I_o = Inertia(Vec3(c.ixx(), c.iyy(), c.izz()), Vec3(c.ixy(), c.ixz(), c.iyz()))
                        .shiftFromMassCenter(com, j.mass_kg());
      double m = j.mass_kg();
      Vec3 mc = m * com;
      if (i == kDof - 1) {
        // The racket: a uniform disc (axis = normal) lumped into link 7.
        const auto& rk = p.racket();
        const double mr = rk.mass_kg(), r = rk.radius_m(), h = rk.thickness_m();
        const double Ia = 0.5 * mr * r * r, Id = 0.25 * mr * r * r + mr * h * h / 12.0;
        const Mat33 I_R = R * Mat33(Id, 0, 0, 0, Id, 0, 0, 0, Ia) * ~R;
        I_o += Inertia(I_R).shiftFromMassCenter(p_7R, mr);
        m += mr;
        mc += mr * p_7R;
      }
      total_mass += m;
      // X_{i-1,i}(q) = X_PF · Rz(q) · X_BM⁻¹ with X_PF = [X_G0 ·] Rz(offset) and
      // X_BM⁻¹ = Tz(d) Tx(a) Rx(alpha): libbarrett's standard DH.
      const Transform X_PF = (i == 0 ? X_G0 : Transform()) *
                             Transform(Rotation(j.dh_theta_offset_rad(), SimTK::ZAxis));
      const Transform X_BM = ~dhFixed(j);
      MobilizedBody::Pin pin(*parent, X_PF,
                             SimTK::Body::Rigid(MassProperties(m, mc / m, I_o)), X_BM);
      pins.push_back(pin);
      parent = &pins.back();
    }
    for (int i = 0; i < kDof; ++i) {
      fric_b[i] = p.joint(i).viscous_friction_nms_per_rad();
      fric_c[i] = p.joint(i).coulomb_friction_nm();
    }
    if (o.friction && o.integrator != IntegratorKind::kSemiExplicitEulerDirect) {
      SimTK::Force::Custom(forces, new FrictionForce(pins, fric_b, fric_c, o.friction_smoothing_radps));
    }
    sys.realizeTopology();
    scratch = sys.getDefaultState();
    tau_vec.resize(kDof);
    tau_vec = 0.0;
    udot.resize(kDof);
    residual.resize(kDof);
    mob.resize(kDof);
    minv_col.resize(kDof);
    A_GB.resize(matter.getNumBodies());
    makeIntegrator();
  }

  void makeIntegrator() {
    switch (opt.integrator) {
      case IntegratorKind::kSemiExplicitEulerDirect:
        return;  // no Integrator object
      case IntegratorKind::kSemiExplicitEuler:
        integ = std::make_unique<SimTK::SemiExplicitEulerIntegrator>(sys, opt.fixed_step_s);
        break;
      case IntegratorKind::kSemiExplicitEuler2:
        integ = std::make_unique<SimTK::SemiExplicitEuler2Integrator>(sys);
        break;
      case IntegratorKind::kRungeKutta3:
        integ = std::make_unique<SimTK::RungeKutta3Integrator>(sys);
        break;
      case IntegratorKind::kRungeKuttaMerson:
        integ = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(sys);
        break;
      case IntegratorKind::kRungeKuttaFeldberg:
        integ = std::make_unique<SimTK::RungeKuttaFeldbergIntegrator>(sys);
        break;
      case IntegratorKind::kVerlet:
        integ = std::make_unique<SimTK::VerletIntegrator>(sys);
        break;
    }
    if (opt.integrator != IntegratorKind::kSemiExplicitEuler) {
      integ->setAccuracy(opt.accuracy);
      integ->setMaximumStepSize(period);
    }
    integ->setAllowInterpolation(false);
  }

  void setScratch(const Vector7d& q, const Vector7d& u) const {
    for (int i = 0; i < kDof; ++i) {
      pins[i].setOneQ(scratch, 0, q[i]);
      pins[i].setOneU(scratch, 0, u[i]);
    }
  }

  bool direct() const { return opt.integrator == IntegratorKind::kSemiExplicitEulerDirect; }
  const SimTK::State& current() const { return direct() ? dstate : integ->getState(); }

  // One period of semi-explicit Euler on dstate, in substeps of fixed_step_s. Only
  // MobilizedBody's out-of-line accessors touch the State: Simbody's inline State internals,
  // instantiated in our objects, interpose over the library's own and are not ABI-compatible
  // with the Debian build (a segfault in realizeTopology). The State's time is not advanced:
  // nothing in this system depends on time (the plant keeps its own clock, n).
  //
  // With friction, the viscous part is implicit (the Force subsystem then carries none):
  //   (I + h M⁻¹ B) u₁ = u₀ + h M⁻¹ (F(q₀, u₀) − c tanh(u₀/ε)),   q₁ = q₀ + h u₁,
  // B = diag(b), so the step is stable for any h·b/M; the Coulomb part stays explicit.
  void directPeriod() {
    const int nsub = static_cast<int>(std::lround(period / opt.fixed_step_s));
    const double h = period / nsub;
    for (int j = 0; j < nsub; ++j) {
      if (opt.friction) {
        for (int i = 0; i < kDof; ++i) {
          const double u0 = pins[i].getOneU(dstate, SimTK::MobilizerUIndex(0));
          mob[i] = tau_vec[i] - fric_c[i] * std::tanh(u0 / opt.friction_smoothing_radps);
        }
        discrete.setAllMobilityForces(dstate, mob);
      }
      sys.realize(dstate, Stage::Acceleration);
      ++direct_realizations;
      for (int i = 0; i < kDof; ++i) {
        udot[i] = pins[i].getOneUDot(dstate, SimTK::MobilizerUIndex(0));
        residual[i] = pins[i].getOneU(dstate, SimTK::MobilizerUIndex(0)) + h * udot[i];
      }
      if (opt.cable_transmission) {
        // (M + M_r + hB) u₁ = (M + M_r) u₀ + h M u̇₀ with u̇₀ = M⁻¹ F (B = 0 without friction),
        // i.e. with G = M⁻¹ M_r:  (I + G + h M⁻¹ B) u₁ = u₀ + h u̇₀ + G u₀.
        Eigen::Matrix<double, kDof, kDof> A, G;
        for (int c = 0; c < kDof; ++c) {
          for (int r = 0; r < kDof; ++r) mob[r] = Mr(r, c);
          matter.multiplyByMInv(dstate, mob, minv_col);
          for (int r = 0; r < kDof; ++r) G(r, c) = minv_col[r];
        }
        A = G;
        A.diagonal().array() += 1.0;
        if (opt.friction) {
          for (int c = 0; c < kDof; ++c) {
            mob = 0.0;
            mob[c] = h * fric_b[c];
            matter.multiplyByMInv(dstate, mob, minv_col);
            for (int r = 0; r < kDof; ++r) A(r, c) += minv_col[r];
          }
        }
        Vector7d u0, rhs;
        for (int i = 0; i < kDof; ++i) {
          u0[i] = pins[i].getOneU(dstate, SimTK::MobilizerUIndex(0));
          rhs[i] = residual[i];  // u₀ + h u̇₀
        }
        rhs.noalias() += G * u0;
        const Vector7d u1 = A.partialPivLu().solve(rhs);
        for (int i = 0; i < kDof; ++i) residual[i] = u1[i];
      } else if (opt.friction) {
        Eigen::Matrix<double, kDof, kDof> A;
        for (int c = 0; c < kDof; ++c) {
          mob = 0.0;
          mob[c] = h * fric_b[c];
          matter.multiplyByMInv(dstate, mob, minv_col);
          for (int r = 0; r < kDof; ++r) A(r, c) = (r == c ? 1.0 : 0.0) + minv_col[r];
        }
        Vector7d rhs;
        for (int i = 0; i < kDof; ++i) rhs[i] = residual[i];
        const Vector7d u1 = A.partialPivLu().solve(rhs);
        for (int i = 0; i < kDof; ++i) residual[i] = u1[i];
      }
      for (int i = 0; i < kDof; ++i) {
        // Pin joints: q̇ = u, with the new u (semi-explicit).
        pins[i].setOneU(dstate, 0, residual[i]);
        pins[i].setOneQ(dstate, 0, pins[i].getOneQ(dstate, SimTK::MobilizerQIndex(0)) + h * residual[i]);
      }
      ++direct_steps;
    }
  }

  void readState() {
    const SimTK::State& s = current();
    for (int i = 0; i < kDof; ++i) {
      q[i] = pins[i].getAngle(s);
      qd[i] = pins[i].getRate(s);
    }
  }

  PlantOptions opt;
  double period;
  SimTK::MultibodySystem sys;
  SimTK::SimbodyMatterSubsystem matter;
  SimTK::GeneralForceSubsystem forces;
  SimTK::Force::Gravity gravity;
  SimTK::Force::DiscreteForces discrete;
  std::vector<MobilizedBody::Pin> pins;
  Transform X_G0, X_7R;
  Vec3 p_7R;
  Vector7d fric_b = Vector7d::Zero(), fric_c = Vector7d::Zero();
  Eigen::Matrix<double, kDof, kDof> Mr = Eigen::Matrix<double, kDof, kDof>::Zero();  // reflected rotor inertia
  double total_mass = 0.0;
  std::unique_ptr<SimTK::Integrator> integ;
  mutable SimTK::State scratch;
  mutable SimTK::Vector udot, residual, mob, minv_col;
  mutable SimTK::Vector_<SimTK::SpatialVec> A_GB;
  SimTK::Vector tau_vec;
  Vector7d q = Vector7d::Zero(), qd = Vector7d::Zero(), tau = Vector7d::Zero();
  PlantStats stats;
  std::int64_t n = 0;         // control periods since reset (the plant's own clock)
  bool time_dirty = false;    // periods were skipped: the integrator's time must be reset
  bool torque_dirty = true;   // the held torque changed since the last step
  SimTK::State dstate;        // the integrated state of kSemiExplicitEulerDirect
  std::int64_t direct_steps = 0, direct_realizations = 0;
  void reset(const Vector7d& q, const Vector7d& qd);
  void setTorque(const Vector7d& torque);
  void stepPeriod();
  void skipPeriod();
  void inverseDynamics(const Vector7d& q, const Vector7d& qd, const Vector7d& qdd, Vector7d& tau) const;
  void inverseDynamicsAtState(const Vector7d& qdd, Vector7d& tau) const;
  void currentLinkFrames(std::array<Eigen::Isometry3d, 8>& X_W) const;
  void forwardDynamics(const Vector7d& q, const Vector7d& qd, const Vector7d& torque, Vector7d& qdd) const;
  Eigen::Isometry3d racketPose(const Vector7d& q) const;
  RacketState racketState(const Vector7d& q, const Vector7d& qd) const;
  void linkFrames(const Vector7d& q, std::array<Eigen::Isometry3d, 8>& X_W) const;
};



void SimbodyPlant::reset(const Vector7d& q, const Vector7d& qd) {
  if (!q.allFinite() || !qd.allFinite()) {
    throw std::invalid_argument("WamPlant::reset: q and qd must be finite");
  }
  SimbodyPlant& m = *this;
  SimTK::State s = m.sys.getDefaultState();
  for (int i = 0; i < kDof; ++i) {
    m.pins[i].setAngle(s, q[i]);
    m.pins[i].setRate(s, qd[i]);
  }
  m.tau.setZero();
  m.tau_vec = 0.0;
  m.discrete.setAllMobilityForces(s, m.tau_vec);
  s.setTime(0.0);
  if (m.direct()) {
    m.dstate = s;
    m.direct_steps = m.direct_realizations = 0;
  } else {
    m.integ->initialize(s);
  }
  m.n = 0;
  m.time_dirty = false;
  m.torque_dirty = false;
  m.stats = PlantStats{};
  m.readState();
}

void SimbodyPlant::setTorque(const Vector7d& torque) {
  SimbodyPlant& m = *this;
  if (torque == m.tau) return;
  m.tau = torque;
  for (int i = 0; i < kDof; ++i) m.tau_vec[i] = torque[i];
  m.torque_dirty = true;
}

void SimbodyPlant::stepPeriod() {
  SimbodyPlant& m = *this;
  if (m.direct()) {
    if (m.torque_dirty) m.discrete.setAllMobilityForces(m.dstate, m.tau_vec);
    m.torque_dirty = false;
    m.time_dirty = false;
    m.directPeriod();
    ++m.n;
    ++m.stats.periods;
    m.stats.steps = m.direct_steps;
    m.stats.realizations = m.direct_realizations;
    m.readState();
    return;
  }
  const double t_target = static_cast<double>(m.n + 1) * m.period;
  if (m.torque_dirty || m.time_dirty) {
    SimTK::State& as = m.integ->updAdvancedState();
    m.discrete.setAllMobilityForces(as, m.tau_vec);
    Stage lowest = Stage::Dynamics;
    if (m.time_dirty) {
      as.setTime(static_cast<double>(m.n) * m.period);
      lowest = Stage::Time;
    }
    m.integ->reinitialize(lowest, /*shouldTerminate=*/false);
    m.torque_dirty = false;
    m.time_dirty = false;
  }
  // The first stepTo after reinitialize may return StartOfContinuousInterval without
  // moving time; loop until the period's end is reached exactly.
  while (m.integ->getTime() < t_target) m.integ->stepTo(t_target, t_target);
  ++m.n;
  ++m.stats.periods;
  m.stats.steps = m.integ->getNumStepsTaken();
  m.stats.realizations = m.integ->getNumRealizations();
  m.readState();
}

void SimbodyPlant::skipPeriod() {
  SimbodyPlant& m = *this;
  ++m.n;
  ++m.stats.periods;
  ++m.stats.skipped;
  m.time_dirty = true;
}


void SimbodyPlant::inverseDynamics(const Vector7d& q,
                               const Vector7d& qd,
                               const Vector7d& qdd, Vector7d& tau) const {
  const SimbodyPlant& m = *this;
  m.setScratch(q, qd);
  m.sys.realize(m.scratch, Stage::Velocity);
  for (int i = 0; i < kDof; ++i) m.udot[i] = qdd[i];
  // residual = M q̈ + C q̇ − (gravity as applied body forces) = the torque needed.
  m.matter.calcResidualForceIgnoringConstraints(m.scratch, SimTK::Vector(),
                                                m.gravity.getBodyForces(m.scratch), m.udot,
                                                m.residual);
  for (int i = 0; i < kDof; ++i) tau[i] = m.residual[i];
  if (m.opt.cable_transmission) tau.noalias() += m.Mr * qdd;
}

void SimbodyPlant::inverseDynamicsAtState(const Vector7d& qdd,
                                      Vector7d& tau) const {
  const SimbodyPlant& m = *this;
  const SimTK::State& s = m.current();
  m.sys.realize(s, Stage::Velocity);
  for (int i = 0; i < kDof; ++i) m.udot[i] = qdd[i];
  m.matter.calcResidualForceIgnoringConstraints(s, SimTK::Vector(), m.gravity.getBodyForces(s),
                                                m.udot, m.residual);
  for (int i = 0; i < kDof; ++i) tau[i] = m.residual[i];
  if (m.opt.cable_transmission) tau.noalias() += m.Mr * qdd;
}

void SimbodyPlant::currentLinkFrames(std::array<Eigen::Isometry3d, 8>& X_W) const {
  const SimbodyPlant& m = *this;
  const SimTK::State& s = m.current();
  m.sys.realize(s, Stage::Position);
  X_W[0] = toEigen(m.X_G0);
  for (int i = 0; i < kDof; ++i) X_W[i + 1] = toEigen(m.pins[i].getBodyTransform(s));
}

void SimbodyPlant::forwardDynamics(const Vector7d& q,
                               const Vector7d& qd,
                               const Vector7d& torque, Vector7d& qdd) const {
  const SimbodyPlant& m = *this;
  m.setScratch(q, qd);
  m.sys.realize(m.scratch, Stage::Dynamics);  // calcAcceleration's precondition
  for (int i = 0; i < kDof; ++i) {
    // The same friction law as FrictionForce applies inside the integration.
    m.mob[i] = torque[i] + (m.opt.friction ? -m.fric_b[i] * qd[i] -
                                                 m.fric_c[i] * std::tanh(qd[i] / m.opt.friction_smoothing_radps)
                                           : 0.0);
  }
  m.matter.calcAcceleration(m.scratch, m.mob, m.gravity.getBodyForces(m.scratch), m.udot, m.A_GB);
  for (int i = 0; i < kDof; ++i) qdd[i] = m.udot[i];
  if (m.opt.cable_transmission) {
    // (M + M_r) q̈ = F  ⇔  (I + M⁻¹ M_r) q̈ = M⁻¹ F = q̈ without the rotors.
    Eigen::Matrix<double, kDof, kDof> A;
    for (int c = 0; c < kDof; ++c) {
      for (int r = 0; r < kDof; ++r) m.mob[r] = m.Mr(r, c);
      m.matter.multiplyByMInv(m.scratch, m.mob, m.minv_col);
      for (int r = 0; r < kDof; ++r) A(r, c) = (r == c ? 1.0 : 0.0) + m.minv_col[r];
    }
    qdd = A.partialPivLu().solve(qdd).eval();
  }
}

Eigen::Isometry3d SimbodyPlant::racketPose(const Vector7d& q) const {
  const SimbodyPlant& m = *this;
  m.setScratch(q, Vector7d::Zero());
  m.sys.realize(m.scratch, Stage::Position);
  return toEigen(m.pins[kDof - 1].getBodyTransform(m.scratch) * m.X_7R);
}

RacketState SimbodyPlant::racketState(const Vector7d& q,
                                  const Vector7d& qd) const {
  const SimbodyPlant& m = *this;
  m.setScratch(q, qd);
  m.sys.realize(m.scratch, Stage::Velocity);
  const MobilizedBody& b = m.pins[kDof - 1];
  const Transform X_GR = b.getBodyTransform(m.scratch) * m.X_7R;
  const Vec3 v = b.findStationVelocityInGround(m.scratch, m.p_7R);
  const Vec3 w = b.getBodyAngularVelocity(m.scratch);
  RacketState r;
  for (int k = 0; k < 3; ++k) {
    r.p_W_m[k] = X_GR.p()[k];
    r.n_W[k] = X_GR.R()[k][2];
    r.v_W_mps[k] = v[k];
    r.w_W_radps[k] = w[k];
  }
  return r;
}

void SimbodyPlant::linkFrames(const Vector7d& q,
                          std::array<Eigen::Isometry3d, 8>& X_W) const {
  const SimbodyPlant& m = *this;
  m.setScratch(q, Vector7d::Zero());
  m.sys.realize(m.scratch, Stage::Position);
  X_W[0] = toEigen(m.X_G0);
  for (int i = 0; i < kDof; ++i) X_W[i + 1] = toEigen(m.pins[i].getBodyTransform(m.scratch));
}

// ------------------------------------------------------------------ the Eigen backend
// The same semi-explicit Euler step as SimbodyPlant::directPeriod, on RigidBodyChain: with
// F = τ − c tanh(u₀/ε) − C(q₀, u₀) u₀ − g(q₀) and A = M(q₀) [+ M_r] [+ h B],
//   (M + M_r + h B) u₁ = (M + M_r) u₀ + h F   ⇔   u₁ = u₀ + h A⁻¹ (F − B u₀),   q₁ = q₀ + h u₁,
// which is SimbodyPlant's (I + G + h M⁻¹ B) u₁ = u₀ + h M⁻¹ F + G u₀ (G = M⁻¹ M_r) multiplied
// by M, and without friction and transmission u₁ = u₀ + h M⁻¹ F. One kinematics, one RNEA,
// one CRBA and one 7×7 Cholesky per step; the kinematics at the integrated state is kept for
// the controller's inverse dynamics and the guard's link frames of the next tick.
struct EigenPlant {
  EigenPlant(const proto::ArmParams& p, const PlantOptions& o)
      : opt(o), period(1.0 / p.control_rate_hz()), chain(p) {
    if (o.cable_transmission) Mr = CableTransmission(p).reflectedInertia();
    for (int i = 0; i < kDof; ++i) {
      fric_b[i] = o.friction ? p.joint(i).viscous_friction_nms_per_rad() : 0.0;
      fric_c[i] = o.friction ? p.joint(i).coulomb_friction_nm() : 0.0;
    }
    nsub = static_cast<int>(std::lround(period / o.fixed_step_s));
  }

  const RigidBodyChain::Kinematics& atState() const {
    if (!kin_valid) {
      chain.kinematics(q, kin);
      kin_valid = true;
    }
    return kin;
  }

  void reset(const Vector7d& q0, const Vector7d& qd0) {
    q = q0;
    qd = qd0;
    tau.setZero();
    kin_valid = false;
    stats = PlantStats{};
  }

  void stepPeriod() {
    const double h = period / nsub;
    Vector7d F;
    for (int j = 0; j < nsub; ++j) {
      const RigidBodyChain::Kinematics& k = atState();
      chain.inverseDynamics(k, qd, Vector7d::Zero(), true, F);  // C u₀ + g
      F = tau - F;
      chain.massMatrix(k, A);
      if (opt.cable_transmission) A += Mr;
      if (opt.friction) {
        for (int i = 0; i < kDof; ++i) {
          F[i] -= fric_c[i] * std::tanh(qd[i] / opt.friction_smoothing_radps) + fric_b[i] * qd[i];
          A(i, i) += h * fric_b[i];
        }
      }
      llt.compute(A);
      qd += h * llt.solve(F);
      q += h * qd;
      kin_valid = false;
      ++stats.steps;
      ++stats.realizations;
    }
    ++stats.periods;
  }

  void inverseDynamics(const RigidBodyChain::Kinematics& k, const Vector7d& u, const Vector7d& qdd,
                       Vector7d& out) const {
    chain.inverseDynamics(k, u, qdd, true, out);
    if (opt.cable_transmission) out.noalias() += Mr * qdd;
  }

  void forwardDynamics(const Vector7d& q0, const Vector7d& u, const Vector7d& torque,
                       Vector7d& qdd) const {
    chain.kinematics(q0, scratch);
    Vector7d F;
    chain.inverseDynamics(scratch, u, Vector7d::Zero(), true, F);
    F = torque - F;
    if (opt.friction) {
      for (int i = 0; i < kDof; ++i) {
        F[i] -= fric_b[i] * u[i] + fric_c[i] * std::tanh(u[i] / opt.friction_smoothing_radps);
      }
    }
    Matrix7d M;
    chain.massMatrix(scratch, M);
    if (opt.cable_transmission) M += Mr;
    qdd = Eigen::LLT<Matrix7d>(M).solve(F);
  }

  PlantOptions opt;
  double period;
  int nsub = 1;
  RigidBodyChain chain;
  Matrix7d Mr = Matrix7d::Zero();
  Vector7d fric_b = Vector7d::Zero(), fric_c = Vector7d::Zero();
  Vector7d q = Vector7d::Zero(), qd = Vector7d::Zero(), tau = Vector7d::Zero();
  PlantStats stats;
  Matrix7d A;
  Eigen::LLT<Matrix7d> llt{kDof};
  mutable RigidBodyChain::Kinematics kin, scratch;
  mutable bool kin_valid = false;
};

}  // namespace

// ------------------------------------------------------------------ WamPlant
struct WamPlant::Impl {
  std::unique_ptr<SimbodyPlant> sb;
  std::unique_ptr<EigenPlant> eg;
};

WamPlant::WamPlant(const proto::ArmParams& params, const PlantOptions& options)
    : impl_(std::make_unique<Impl>()) {
  checkOptions(options, 1.0 / params.control_rate_hz());
  if (options.backend == DynamicsBackend::kEigen) {
    impl_->eg = std::make_unique<EigenPlant>(params, options);
  } else {
    impl_->sb = std::make_unique<SimbodyPlant>(params, options);
  }
  reset(Vector7d::Zero(), Vector7d::Zero());
}

WamPlant::~WamPlant() = default;

const PlantOptions& WamPlant::options() const { return impl_->eg ? impl_->eg->opt : impl_->sb->opt; }
double WamPlant::period_s() const { return impl_->eg ? impl_->eg->period : impl_->sb->period; }

void WamPlant::reset(const Eigen::Ref<const Vector7d>& q, const Eigen::Ref<const Vector7d>& qd) {
  if (!q.allFinite() || !qd.allFinite()) {
    throw std::invalid_argument("WamPlant::reset: q and qd must be finite");
  }
  if (impl_->eg) {
    impl_->eg->reset(q, qd);
  } else {
    impl_->sb->reset(q, qd);
  }
}

void WamPlant::setTorque(const Eigen::Ref<const Vector7d>& torque) {
  if (impl_->eg) {
    impl_->eg->tau = torque;
  } else {
    impl_->sb->setTorque(torque);
  }
}

void WamPlant::stepPeriod() {
  if (impl_->eg) {
    impl_->eg->stepPeriod();
  } else {
    impl_->sb->stepPeriod();
  }
}

void WamPlant::skipPeriod() {
  if (impl_->eg) {
    ++impl_->eg->stats.periods;
    ++impl_->eg->stats.skipped;
  } else {
    impl_->sb->skipPeriod();
  }
}

const Vector7d& WamPlant::q() const { return impl_->eg ? impl_->eg->q : impl_->sb->q; }
const Vector7d& WamPlant::qd() const { return impl_->eg ? impl_->eg->qd : impl_->sb->qd; }
const Vector7d& WamPlant::torque() const { return impl_->eg ? impl_->eg->tau : impl_->sb->tau; }
const PlantStats& WamPlant::stats() const { return impl_->eg ? impl_->eg->stats : impl_->sb->stats; }
double WamPlant::totalMass_kg() const {
  return impl_->eg ? impl_->eg->chain.totalMass_kg() : impl_->sb->total_mass;
}

void WamPlant::inverseDynamicsAtState(const Eigen::Ref<const Vector7d>& qdd, Vector7d& tau) const {
  if (impl_->eg) {
    const EigenPlant& e = *impl_->eg;
    e.inverseDynamics(e.atState(), e.qd, qdd, tau);
  } else {
    impl_->sb->inverseDynamicsAtState(qdd, tau);
  }
}

void WamPlant::currentLinkFrames(std::array<Eigen::Isometry3d, 8>& X_W) const {
  if (impl_->eg) {
    impl_->eg->chain.linkFrames(impl_->eg->atState(), X_W);
  } else {
    impl_->sb->currentLinkFrames(X_W);
  }
}

void WamPlant::inverseDynamics(const Eigen::Ref<const Vector7d>& q,
                               const Eigen::Ref<const Vector7d>& qd,
                               const Eigen::Ref<const Vector7d>& qdd, Vector7d& tau) const {
  if (impl_->eg) {
    const EigenPlant& e = *impl_->eg;
    e.chain.kinematics(q, e.scratch);
    e.inverseDynamics(e.scratch, qd, qdd, tau);
  } else {
    impl_->sb->inverseDynamics(q, qd, qdd, tau);
  }
}

void WamPlant::forwardDynamics(const Eigen::Ref<const Vector7d>& q,
                               const Eigen::Ref<const Vector7d>& qd,
                               const Eigen::Ref<const Vector7d>& torque, Vector7d& qdd) const {
  if (impl_->eg) {
    impl_->eg->forwardDynamics(q, qd, torque, qdd);
  } else {
    impl_->sb->forwardDynamics(q, qd, torque, qdd);
  }
}

Eigen::Isometry3d WamPlant::racketPose(const Eigen::Ref<const Vector7d>& q) const {
  if (impl_->eg) {
    const EigenPlant& e = *impl_->eg;
    e.chain.kinematics(q, e.scratch);
    return e.chain.racketPose(e.scratch);
  }
  return impl_->sb->racketPose(q);
}

RacketState WamPlant::racketState(const Eigen::Ref<const Vector7d>& q,
                                  const Eigen::Ref<const Vector7d>& qd) const {
  if (impl_->eg) {
    const EigenPlant& e = *impl_->eg;
    e.chain.kinematics(q, e.scratch);
    return e.chain.racketState(e.scratch, qd);
  }
  return impl_->sb->racketState(q, qd);
}

void WamPlant::linkFrames(const Eigen::Ref<const Vector7d>& q,
                          std::array<Eigen::Isometry3d, 8>& X_W) const {
  if (impl_->eg) {
    const EigenPlant& e = *impl_->eg;
    e.chain.kinematics(q, e.scratch);
    e.chain.linkFrames(e.scratch, X_W);
  } else {
    impl_->sb->linkFrames(q, X_W);
  }
}

}  // namespace ttsim::arm
