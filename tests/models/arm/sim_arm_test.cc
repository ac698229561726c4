// The simulated arm: stroke tracking at hitting speed, rest skipping, the paper's safety
// stops (§3.1), the racket over a step, the engine integration, and the 500 Hz path's
// allocations.
#include "models/arm/sim_arm.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>

#include "models/arm/arm_params.h"
#include "models/arm/trajectory.h"
#include "plugins/kinematics/wam_kinematics.h"
#include "plugins/kinematics/wam_kinematics_proto.h"

// Count every heap allocation of this test binary (for the 500 Hz path test).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace ttsim::arm {
namespace {

// The defaults with the Simbody dynamics backend (for Simbody's integrators and for traces
// recorded before the Eigen backend existed).
SimArmConfig simbodyDefaults() {
  SimArmConfig c = SimArmConfig::defaults();
  c.plant.backend = DynamicsBackend::kSimbody;
  return c;
}

Vector7d restQ() {
  Vector7d q;
  for (int i = 0; i < kDof; ++i) q[i] = wam7wParams().rest_q_rad(i);
  return q;
}

// A forehand-like swing from the rest posture: rest-to-rest quintic over 0.4 s starting at
// t = 0.1 s; the hitting point is its middle, where the racket is fastest.
struct Stroke {
  static constexpr double kStart_s = 0.1, kDuration_s = 0.4;
  static Vector7d end() {
    Vector7d q;
    q << 0.9, -0.3, -0.2, 2.2, 0.6, 0.0, 0.0;
    return q;
  }
  static std::shared_ptr<QuinticTrajectory> make() {
    return std::make_shared<QuinticTrajectory>(kStart_s, kDuration_s, restQ(), end());
  }
  static double hit_s() { return kStart_s + 0.5 * kDuration_s; }
};

struct Tracking {
  double max_joint_error_rad = 0.0;
  double rms_joint_error_rad = 0.0;
  double racket_error_at_hit_m = 0.0;
  double racket_speed_at_hit_mps = 0.0;
};

// Runs `arm` (already reset) through `ticks` control periods, measuring the error between
// the trajectory's desired q at each tick and the arm's q there.
Tracking track(SimulatedArm& arm, const JointTrajectory& traj, int ticks, double t_hit) {
  const kinematics::WamKinematics kin(kinematics::kinematicParamsFromProto(arm.config().params));
  Tracking r;
  double sum = 0.0;
  Vector7d q_d, qd_d, qdd_d;
  for (int k = 0; k < ticks; ++k) {
    arm.advancePeriod();
    arm.controlTick();
    const ArmState s = arm.state();
    traj.evaluate(s.t_s, q_d, qd_d, qdd_d);
    const Vector7d e = q_d - s.q_rad;
    r.max_joint_error_rad = std::max(r.max_joint_error_rad, e.cwiseAbs().maxCoeff());
    sum += e.squaredNorm() / kDof;
    if (std::abs(s.t_s - t_hit) < 1e-9) {
      const RacketState rs = arm.plant().racketState(s.q_rad, s.qd_radps);
      r.racket_error_at_hit_m = (kin.racketPose(q_d).translation() - rs.p_W_m).norm();
      r.racket_speed_at_hit_mps = rs.v_W_mps.norm();
    }
  }
  r.rms_joint_error_rad = std::sqrt(sum / ticks);
  return r;
}

// Stated bounds for a 3 m/s stroke with computed torque on the exact model, zero-order-hold
// torques at 500 Hz and SemiExplicitEuler at 2 ms (measured: max 0.75 mrad, RMS 0.14 mrad,
// 0.08 mm at the hit).
constexpr double kMaxJointError_rad = 2e-3;
constexpr double kRacketErrorAtHit_m = 1e-3;

TEST(SimulatedArm, TracksAQuinticStrokeAtHittingSpeed) {
  SimulatedArm arm("arm", SimArmConfig::defaults());
  arm.resetTrial(restQ());
  arm.controlTick();
  const auto stroke = Stroke::make();
  ASSERT_TRUE(arm.commandTrajectory(stroke, Stroke::hit_s()));
  const Tracking t = track(arm, *stroke, 400, Stroke::hit_s());
  EXPECT_GE(t.racket_speed_at_hit_mps, 3.0);  // the paper's stroke speeds
  EXPECT_LT(t.max_joint_error_rad, kMaxJointError_rad);
  EXPECT_LT(t.racket_error_at_hit_m, kRacketErrorAtHit_m);
  EXPECT_TRUE(arm.stops().empty()) << arm.stops().front().text;
  EXPECT_EQ(arm.loopStats().saturated_ticks, 0);
  EXPECT_EQ(arm.loopStats().missed_ticks, 0);
  EXPECT_EQ(arm.state().mode, ArmMode::kTrack);
}

TEST(SimulatedArm, EveryIntegratorTracksTheStrokeWithinTheSameBound) {
  for (IntegratorKind kind : {IntegratorKind::kSemiExplicitEuler, IntegratorKind::kSemiExplicitEuler2,
                              IntegratorKind::kRungeKutta3, IntegratorKind::kRungeKuttaMerson}) {
    SimArmConfig c = simbodyDefaults();
    c.plant.integrator = kind;
    SimulatedArm arm("arm", c);
    arm.resetTrial(restQ());
    arm.controlTick();
    const auto stroke = Stroke::make();
    ASSERT_TRUE(arm.commandTrajectory(stroke, Stroke::hit_s()));
    const Tracking t = track(arm, *stroke, 300, Stroke::hit_s());
    EXPECT_LT(t.max_joint_error_rad, kMaxJointError_rad) << integratorName(kind);
    EXPECT_LT(t.racket_error_at_hit_m, kRacketErrorAtHit_m) << integratorName(kind);
  }
}

// Joint friction in the plant (viscous, fancy_gym's damping; RK-Merson, as friction needs):
// uncompensated, the PD alone fights up to ~1.98 N·m s/rad · q̇ and the error grows (measured
// 17 mrad on the base joint); compensated in the feed-forward, the stroke is tracked within
// the frictionless bound.
TEST(SimulatedArm, FrictionOptionIsFeltAndCanBeCompensated) {
  SimArmConfig raw = simbodyDefaults(), comp = simbodyDefaults();
  raw.plant.friction = comp.plant.friction = true;
  raw.plant.integrator = comp.plant.integrator = IntegratorKind::kRungeKuttaMerson;
  comp.compensate_friction = true;
  SimulatedArm a("raw", raw), b("comp", comp);
  const auto stroke = Stroke::make();
  Tracking t[2];
  int i = 0;
  for (SimulatedArm* arm : {&a, &b}) {
    arm->resetTrial(restQ());
    arm->controlTick();
    ASSERT_TRUE(arm->commandTrajectory(stroke, Stroke::hit_s()));
    t[i++] = track(*arm, *stroke, 300, Stroke::hit_s());
  }
  EXPECT_GT(t[0].max_joint_error_rad, 2.0 * kMaxJointError_rad);
  EXPECT_LT(t[1].max_joint_error_rad, kMaxJointError_rad);
  EXPECT_LT(t[1].racket_error_at_hit_m, kRacketErrorAtHit_m);
}

// The direct stepper's implicit viscous friction follows RK-Merson's (which resolves the
// explicit friction force) along the uncompensated stroke, where explicit Euler diverged.
TEST(SimulatedArm, DirectStepperHandlesFrictionStably) {
  SimArmConfig direct = SimArmConfig::defaults(), rkm = simbodyDefaults();
  direct.plant.friction = rkm.plant.friction = true;
  rkm.plant.integrator = IntegratorKind::kRungeKuttaMerson;
  direct.table_guard = rkm.table_guard = false;
  SimulatedArm a("direct", direct), b("rkm", rkm);
  const auto stroke = Stroke::make();
  double worst = 0.0, max_speed = 0.0;
  for (SimulatedArm* arm : {&a, &b}) {
    arm->resetTrial(restQ());
    arm->controlTick();
    ASSERT_TRUE(arm->commandTrajectory(stroke, Stroke::hit_s()));
  }
  for (int k = 0; k < 500; ++k) {
    for (SimulatedArm* arm : {&a, &b}) {
      arm->advancePeriod();
      arm->controlTick();
    }
    worst = std::max(worst, (a.state().q_rad - b.state().q_rad).cwiseAbs().maxCoeff());
    max_speed = std::max(max_speed, a.state().qd_radps.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 2e-3);
  EXPECT_LT(max_speed, 10.0);  // explicit Euler reached > 100 rad/s in the wrist here
}

// The direct semi-explicit Euler stepper is Simbody's SemiExplicitEulerIntegrator at a fixed
// 2 ms step, written without the Integrator object: same trajectory to roundoff. The default
// arm (the Eigen backend, the same step on RigidBodyChain) follows both in closed loop, with
// its own feed-forward, to 1e-9 rad.
TEST(SimulatedArm, DirectSemiExplicitEulerEqualsSimbodysIntegrator) {
  SimArmConfig direct = simbodyDefaults(), simbody = simbodyDefaults();
  direct.plant.integrator = IntegratorKind::kSemiExplicitEulerDirect;
  simbody.plant.integrator = IntegratorKind::kSemiExplicitEuler;
  ASSERT_EQ(SimArmConfig::defaults().plant.backend, DynamicsBackend::kEigen);
  SimulatedArm a("a", direct), b("b", simbody), e("e", SimArmConfig::defaults());
  const auto stroke = Stroke::make();
  double worst = 0.0, worst_eigen = 0.0;
  for (SimulatedArm* arm : {&a, &b, &e}) {
    arm->resetTrial(restQ());
    arm->controlTick();
    ASSERT_TRUE(arm->commandTrajectory(stroke, Stroke::hit_s()));
  }
  for (int k = 0; k < 300; ++k) {
    for (SimulatedArm* arm : {&a, &b, &e}) {
      arm->advancePeriod();
      arm->controlTick();
    }
    worst = std::max(worst, (a.state().q_rad - b.state().q_rad).cwiseAbs().maxCoeff());
    worst_eigen = std::max(worst_eigen, (e.state().q_rad - a.state().q_rad).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(worst_eigen, 1e-9);
  // One forward dynamics per integrated period (the first was skipped at rest).
  for (const SimulatedArm* arm : {&a, &e}) {
    EXPECT_EQ(arm->plant().stats().realizations, 300 - arm->plant().stats().skipped);
    EXPECT_EQ(arm->plant().stats().skipped, 1);
  }
}

TEST(SimulatedArm, SkipsIntegrationOnlyWhileProvablyAtRest) {
  SimArmConfig with = SimArmConfig::defaults(), without = SimArmConfig::defaults();
  without.skip_at_rest = false;
  SimulatedArm a("a", with), b("b", without);
  for (SimulatedArm* arm : {&a, &b}) {
    arm->resetTrial(restQ());
    arm->controlTick();
  }
  // 0.5 s waiting at rest, then the stroke: the skipped periods change nothing that
  // matters (integrating them only moves q by roundoff).
  for (int k = 0; k < 250; ++k) {
    for (SimulatedArm* arm : {&a, &b}) {
      arm->advancePeriod();
      arm->controlTick();
    }
  }
  EXPECT_EQ(a.plant().stats().skipped, 250);
  EXPECT_EQ(b.plant().stats().skipped, 0);
  EXPECT_EQ(a.state().q_rad, restQ());
  EXPECT_LT((b.state().q_rad - restQ()).cwiseAbs().maxCoeff(), 1e-9);
  const auto stroke = std::make_shared<QuinticTrajectory>(0.6, 0.4, restQ(), Stroke::end());
  ASSERT_TRUE(a.commandTrajectory(stroke));
  ASSERT_TRUE(b.commandTrajectory(stroke));
  for (int k = 0; k < 250; ++k) {
    for (SimulatedArm* arm : {&a, &b}) {
      arm->advancePeriod();
      arm->controlTick();
    }
  }
  EXPECT_EQ(a.plant().stats().skipped, 251);  // the tick that latched the command still rested
  EXPECT_LT((a.state().q_rad - b.state().q_rad).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(SimulatedArm, RejectsAPlannedHittingConfigurationOutsideTheLimits) {
  SimulatedArm arm("arm", SimArmConfig::defaults());
  Vector7d q_bad = Stroke::end();
  q_bad[3] = 3.3;  // elbow limit 3.1
  const auto traj = std::make_shared<QuinticTrajectory>(0.0, 0.4, restQ(), q_bad);
  EXPECT_FALSE(arm.commandTrajectory(traj));
  ASSERT_EQ(arm.stops().size(), 1u);
  EXPECT_EQ(arm.stops()[0].reason, StopReason::kPlannedJointLimit);
  EXPECT_NE(arm.stops()[0].text.find("joint 4 (elbow) q = 3.3 rad outside [-0.9, 3.1]"),
            std::string::npos)
      << arm.stops()[0].text;
  arm.controlTick();
  EXPECT_EQ(arm.state().mode, ArmMode::kHold);
}

TEST(SimulatedArm, StopsWhenTheNextDesiredStateViolatesALimit) {
  SimulatedArm arm("arm", SimArmConfig::defaults());
  arm.resetTrial(restQ());
  arm.controlTick();
  // A 2 rad base swing in 0.25 s peaks at 1.875·2/0.25 = 15 rad/s > 10 rad/s; its end
  // configuration is fine, so the plan is accepted and the stop happens on the way.
  Vector7d q_end = restQ();
  q_end[0] += 2.0;
  const auto traj = std::make_shared<QuinticTrajectory>(0.0, 0.25, restQ(), q_end);
  ASSERT_TRUE(arm.commandTrajectory(traj));
  double t_stop = -1.0;
  for (int k = 0; k < 200; ++k) {
    arm.advancePeriod();
    arm.controlTick();
    if (t_stop < 0 && !arm.stops().empty()) t_stop = arm.state().t_s;
    EXPECT_LE(std::abs(arm.state().qd_radps[0]), 10.0 + 0.5);
  }
  ASSERT_EQ(arm.stops().size(), 1u);
  EXPECT_EQ(arm.stops()[0].reason, StopReason::kNextJointLimit);
  EXPECT_NE(arm.stops()[0].text.find("joint 1 (base_yaw)"), std::string::npos);
  EXPECT_NE(arm.stops()[0].text.find("above 10"), std::string::npos) << arm.stops()[0].text;
  // The desired velocity crosses 10 rad/s before the middle (0.125 s).
  EXPECT_GT(t_stop, 0.0);
  EXPECT_LT(t_stop, 0.125);
  EXPECT_EQ(arm.state().mode, ArmMode::kStopped);
  EXPECT_NE(arm.state().faults & kFaultStopped, 0u);
  EXPECT_LT(std::abs(arm.state().qd_radps[0]), 0.05);  // it has come to a halt
}

// A scripted stroke whose end configuration puts the racket into the table top.
TEST(SimulatedArm, AStrokeIntoTheTableIsStoppedBeforeContactAndReturnsToRest) {
  SimulatedArm arm("arm", SimArmConfig::defaults());
  Vector7d q_into;
  q_into << 0.0, 0.9, 0.0, 0.4, 0.0, 0.0, 0.0;
  std::array<Eigen::Isometry3d, 8> X;
  arm.plant().linkFrames(q_into, X);
  const auto ds = arm.tableGuard().allDistances(X);
  ASSERT_EQ(*std::min_element(ds.begin(), ds.end()), 0.0);  // the plan does hit the table

  arm.resetTrial(restQ());
  arm.controlTick();
  ASSERT_TRUE(arm.commandTrajectory(std::make_shared<QuinticTrajectory>(0.0, 0.4, restQ(), q_into)));
  double min_d = 1e9;
  for (int k = 0; k < 1500; ++k) {  // 3 s: stop, brake, 1.5 s back to rest, hold
    arm.advancePeriod();
    arm.controlTick();
    arm.plant().linkFrames(arm.state().q_rad, X);
    const auto d = arm.tableGuard().allDistances(X);
    min_d = std::min(min_d, *std::min_element(d.begin(), d.end()));
  }
  ASSERT_GE(arm.stops().size(), 1u);
  EXPECT_EQ(arm.stops()[0].reason, StopReason::kTableProximity);
  EXPECT_NE(arm.stops()[0].text.find("table proximity"), std::string::npos);
  EXPECT_GT(min_d, 0.0) << "the arm touched the table";
  EXPECT_EQ(arm.stops().size(), 1u);
  EXPECT_EQ(arm.state().mode, ArmMode::kHold);
  EXPECT_LT((arm.state().q_rad - restQ()).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(SimulatedArm, RacketOverTheStepInterpolatesTheEndStates) {
  SimulatedArm arm("arm", SimArmConfig::defaults());
  arm.resetTrial(restQ());
  arm.controlTick();
  ASSERT_TRUE(arm.commandTrajectory(Stroke::make(), Stroke::hit_s()));
  for (int k = 0; k < 100; ++k) {  // to t = 0.2 s, mid-stroke
    arm.advancePeriod();
    arm.controlTick();
  }
  arm.advancePeriod();
  const double t0 = arm.stepStart_s(), t1 = arm.stepEnd_s();
  EXPECT_DOUBLE_EQ(t1 - t0, 0.002);
  const ArmState s = arm.state();
  const RacketState end = arm.plant().racketState(s.q_rad, s.qd_radps);
  const RacketState at1 = arm.racketAt(t1);
  EXPECT_LT((at1.p_W_m - end.p_W_m).norm(), 1e-15);
  EXPECT_LT((at1.v_W_mps - end.v_W_mps).norm(), 1e-12);
  EXPECT_GT(at1.v_W_mps.norm(), 1.0);
  // The velocity it reports is the derivative of the position it reports.
  const double tm = 0.5 * (t0 + t1), h = 1e-7;
  const Eigen::Vector3d fd = (arm.racketAt(tm + h).p_W_m - arm.racketAt(tm - h).p_W_m) / (2 * h);
  EXPECT_LT((fd - arm.racketAt(tm).v_W_mps).norm(), 1e-6);
  EXPECT_NEAR(arm.racketAt(tm).n_W.norm(), 1.0, 1e-12);
  EXPECT_THROW(arm.racketAt(t1 + 1e-6), std::out_of_range);
  // The step before stays answerable, with the same bits as while it was the last step (a
  // ball whose own step began inside it evaluates the racket there).
  const RacketState mid_before = arm.racketAt(tm);
  arm.controlTick();
  arm.advancePeriod();
  EXPECT_EQ(arm.racketWindowStart_s(), t0);
  const RacketState mid_after = arm.racketAt(tm);
  EXPECT_EQ(mid_after.p_W_m, mid_before.p_W_m);
  EXPECT_EQ(mid_after.v_W_mps, mid_before.v_W_mps);
  EXPECT_EQ(arm.racketAt(t1).p_W_m, at1.p_W_m);  // the shared end point, continuous
  EXPECT_THROW(arm.racketAt(t0 - 1e-6), std::out_of_range);
}

// The 500 Hz path: our code (controller arithmetic, joint-limit checks, mode logic, the
// zero-order hold) allocates nothing. Simbody 3.7 itself allocates inside an integrator step
// and inside calcResidualForceIgnoringConstraints; those counts are measured on a separate
// plant in the same run and must account for every allocation of a tick. The table guard is
// off here: FCL's GJK (libccd) allocates whenever it runs (within 0.15 m of the table).
// With the Eigen backend (the default) a tick allocates nothing at all.
TEST(SimulatedArm, TrackingTicksAllocateNothingBeyondSimbodysInternals) {
 for (const DynamicsBackend backend : {DynamicsBackend::kEigen, DynamicsBackend::kSimbody}) {
 for (const bool cable : {false, true}) {
  SCOPED_TRACE(std::string(backendName(backend)) + (cable ? ", cable transmission" : ", no transmission"));
  SimArmConfig c = SimArmConfig::defaults();
  c.plant.backend = backend;
  c.table_guard = false;
  c.plant.cable_transmission = cable;
  SimulatedArm arm("arm", c);
  arm.resetTrial(restQ());
  arm.controlTick();
  ASSERT_TRUE(arm.commandTrajectory(Stroke::make(), Stroke::hit_s()));
  for (int k = 0; k < 5; ++k) {  // warm up Simbody's caches
    arm.advancePeriod();
    arm.controlTick();
  }
  // Eigen: no allocation at all in the controller's arithmetic.
  const ComputedTorqueController ctrl(c.params, FeedForwardAt::kMeasuredState, 0.0, cable);
  Vector7d tau, big = Vector7d::Constant(50.0);
  Eigen::internal::set_is_malloc_allowed(false);
  ctrl.feedback(Vector7d::Ones(), restQ(), Vector7d::Zero(), Stroke::end(), Vector7d::Ones(), tau);
  EXPECT_TRUE(ctrl.saturate(big));  // clips on the joint side, and with the cable on the motor side
  const kinematics::WamKinematics kin(kinematics::kinematicParamsFromProto(c.params));
  const Eigen::Isometry3d X = kin.racketPose(restQ());
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_GT(X.translation().norm(), 0.0);

  // Simbody's own allocations per integrator period (torque changed) and per inverse dynamics.
  WamPlant probe(c.params, c.plant);
  probe.reset(restQ(), Vector7d::Zero());
  Vector7d q_d, qd_d, qdd_d;
  for (int k = 0; k < 3; ++k) {
    probe.setTorque(Vector7d::Constant(0.1 * k));
    probe.stepPeriod();
    probe.inverseDynamics(restQ(), Vector7d::Ones(), Vector7d::Ones(), tau);
  }
  long b = g_allocations.load();
  probe.setTorque(Vector7d::Constant(1.0));
  probe.stepPeriod();
  const long per_step = g_allocations.load() - b;
  b = g_allocations.load();
  probe.inverseDynamicsAtState(Vector7d::Ones(), tau);
  const long per_id = g_allocations.load() - b;

  const long before = g_allocations.load();
  for (int k = 0; k < 40; ++k) {
    arm.advancePeriod();
    arm.controlTick();
  }
  EXPECT_EQ(g_allocations.load() - before, 40 * (per_step + per_id))
      << "Simbody: " << per_step << " per step, " << per_id << " per inverse dynamics";
  if (backend == DynamicsBackend::kEigen) {
    EXPECT_EQ(per_step, 0);
    EXPECT_EQ(per_id, 0);
  }
 }
 }
}

// ---------------------------------------------------------------- in the engine
// Commands the stroke at 0.1 s and samples the racket at 60 Hz, inside the arm's last step.
class StrokeDriver final : public Component {
 public:
  StrokeDriver(SimulatedArm& arm, bool observe) : Component("driver"), arm_(arm), observe_(observe) {}
  void onTrialStart(EngineContext& ctx) override {
    samples = 0;
    ctx.scheduleAt(secondsToNs(0.1) - 1, Phase::kDecide, [this](EngineContext&) {
      arm_.commandTrajectory(Stroke::make(), Stroke::hit_s());
    });
    if (observe_) {
      ctx.schedulePeriodic(60, 1, 0, Phase::kSense, [this](EngineContext& c) {
        const double t = c.nowSeconds();
        ASSERT_LE(arm_.stepStart_s(), t);
        ASSERT_GE(arm_.stepEnd_s(), t);
        max_speed = std::max(max_speed, arm_.racketAt(t).v_W_mps.norm());
        ++samples;
      });
    }
    ctx.scheduleAt(secondsToNs(0.8), Phase::kRecord, [](EngineContext& c) { c.endTrial(); });
  }
  int samples = 0;
  double max_speed = 0.0;

 private:
  SimulatedArm& arm_;
  bool observe_;
};

struct EngineRun {
  Vector7d q;
  std::string digest;
  std::int64_t ticks;
  int samples;
  double max_speed;
};

EngineRun runInEngine(bool observe) {
  Simulation sim(SimulationConfig{});
  auto& arm = sim.add(std::make_unique<SimulatedArm>("arm", SimArmConfig::defaults()));
  auto& driver = sim.add(std::make_unique<StrokeDriver>(arm, observe));
  sim.assemble();
  proto::TrialRecord record;
  sim.runTrial(0, record);
  return {arm.state().q_rad, record.digest(), arm.loopStats().ticks, driver.samples,
          driver.max_speed};
}

TEST(SimulatedArm, RunsInTheEngineOnTheControlGridAndObserversDoNotChangeIt) {
  const EngineRun a = runInEngine(true), b = runInEngine(true), c = runInEngine(false);
  EXPECT_EQ(a.ticks, 401);  // 0 .. 0.8 s at 500 Hz
  EXPECT_EQ(a.samples, 49);  // 60 Hz over [0, 0.8]: k/60 for k = 0..48
  EXPECT_GT(a.max_speed, 2.0);
  EXPECT_EQ(a.digest, b.digest);  // deterministic
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.q, c.q);            // a 60 Hz observer does not move one bit of the arm
  const kinematics::WamKinematics kin(
      kinematics::kinematicParamsFromProto(wam7wParams()));
  EXPECT_LT((kin.racketPose(a.q).translation() - kin.racketPose(Stroke::end()).translation()).norm(),
            1e-3);
}

// FNV-1a over the bytes of (q, q̇, τ) at every tick of the 3 m/s stroke: a bit-level trace.
std::uint64_t strokeTrace(const SimArmConfig& config) {
  SimulatedArm arm("arm", config);
  arm.resetTrial(restQ());
  arm.controlTick();
  const auto stroke = Stroke::make();
  if (!arm.commandTrajectory(stroke, Stroke::hit_s())) return 0;
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&h](const Vector7d& v) {
    const auto* b = reinterpret_cast<const unsigned char*>(v.data());
    for (std::size_t i = 0; i < sizeof(double) * kDof; ++i) {
      h ^= b[i];
      h *= 1099511628211ULL;
    }
  };
  for (int k = 0; k < 400; ++k) {
    arm.advancePeriod();
    arm.controlTick();
    const ArmState s = arm.state();
    mix(s.q_rad);
    mix(s.qd_radps);
    mix(s.torque_Nm);
  }
  return h;
}

// The cable-transmission option off leaves the arm bit-identical to the model before the
// option existed: these traces were recorded at commit e0e3669 (before the transmission) on
// this machine's toolchain (Debian bookworm GCC, x86-64), without and with joint friction.
TEST(SimulatedArm, TransmissionOffIsBitIdenticalToTheModelBeforeIt) {
  EXPECT_EQ(strokeTrace(simbodyDefaults()), 0x959364f76247d136ULL);
  SimArmConfig fc = simbodyDefaults();
  fc.plant.friction = true;
  fc.compensate_friction = true;
  EXPECT_EQ(strokeTrace(fc), 0xe1922eb46118e6c9ULL);
  // And the parameters the option reads do not enter the model while it is off.
  SimArmConfig odd = simbodyDefaults();
  for (int i = 0; i < kDof; ++i) {
    odd.params.set_motor_torque_max_nm(i, 1e-3);
    odd.params.set_motor_rotor_inertia_kgm2(i, 1.0);
  }
  EXPECT_EQ(strokeTrace(odd), 0x959364f76247d136ULL);
}

// The cable transmission on: the reflected rotor inertia is in the plant and in the model the
// feed-forward uses (the same WamPlant), the torques are realised through the motors. Same
// stated bounds as without (measured: max 0.83 mrad, RMS 0.15 mrad, 0.03 mm at the hit; no
// motor saturates on this stroke).
TEST(SimulatedArm, TransmissionOnTracksTheStrokeAtHittingSpeed) {
  SimArmConfig c = SimArmConfig::defaults();
  c.plant.cable_transmission = true;
  SimulatedArm arm("arm", c);
  arm.resetTrial(restQ());
  arm.controlTick();
  const auto stroke = Stroke::make();
  ASSERT_TRUE(arm.commandTrajectory(stroke, Stroke::hit_s()));
  const Tracking t = track(arm, *stroke, 400, Stroke::hit_s());
  std::printf("transmission on: max %.3g rad rms %.3g rad hit %.3g m speed %.3g m/s saturated %lld\n",
              t.max_joint_error_rad, t.rms_joint_error_rad, t.racket_error_at_hit_m,
              t.racket_speed_at_hit_mps, static_cast<long long>(arm.loopStats().saturated_ticks));
  EXPECT_GE(t.racket_speed_at_hit_mps, 3.0);
  EXPECT_LT(t.max_joint_error_rad, kMaxJointError_rad);
  EXPECT_LT(t.racket_error_at_hit_m, kRacketErrorAtHit_m);
  EXPECT_TRUE(arm.stops().empty());
  EXPECT_EQ(arm.loopStats().saturated_ticks, 0);
}

// In torque mode the applied torque is what the motors can deliver: 80 N·m on J2 with 10 N·m
// on J3 is inside both joints' limits (100, 35 N·m) but needs 1.71 N·m from motor M3 (rated
// 1.49): with the transmission both joints get less, and the arm reports the saturation.
TEST(SimulatedArm, TransmissionRealisesTorquesThroughTheMotors) {
  Vector7d tau = Vector7d::Zero();
  tau[1] = 80.0;
  tau[2] = 10.0;
  for (int on = 0; on < 2; ++on) {
    SimArmConfig c = SimArmConfig::defaults();
    c.plant.cable_transmission = on == 1;
    c.table_guard = false;
    SimulatedArm arm("arm", c);
    arm.resetTrial(restQ());
    arm.controlTick();
    arm.commandTorque(tau);
    arm.advancePeriod();
    arm.controlTick();
    const ArmState s = arm.state();
    if (on == 0) {
      EXPECT_EQ(s.torque_Nm, tau);
      EXPECT_EQ(s.faults & kFaultTorqueSaturated, 0u);
    } else {
      const CableTransmission tr(c.params);
      const Vector7d m = tr.motorTorque(s.torque_Nm);
      EXPECT_NEAR(m[2], -c.params.motor_torque_max_nm(2), 1e-14);
      EXPECT_LT(s.torque_Nm[1], 75.0);
      EXPECT_LT(s.torque_Nm[2], 10.0);
      EXPECT_NE(s.faults & kFaultTorqueSaturated, 0u);
    }
  }
}

// Per-tick setpoints through the engine's "arm/command" topic (what an agent publishes).
class SetpointPublisher final : public Component {
 public:
  SetpointPublisher() : Component("agent") {}
  void onTrialStart(EngineContext& ctx) override {
    ctx.schedulePeriodic(500, 1, 0, Phase::kDecide, [](EngineContext& c) {
      Vector7d q, qd, qdd;
      Stroke::make()->evaluate(c.nowSeconds() + 0.002, q, qd, qdd);
      proto::ArmCommand cmd;
      cmd.set_mode(proto::ArmCommand::TRACK);
      for (int i = 0; i < kDof; ++i) {
        cmd.add_q_rad(q[i]);
        cmd.add_qd_radps(qd[i]);
        cmd.add_qdd_radps2(qdd[i]);
      }
      c.publish("arm/command", cmd);
    });
    ctx.scheduleAt(secondsToNs(0.6), Phase::kRecord, [](EngineContext& c) { c.endTrial(); });
    // A malformed command is refused and recorded.
    ctx.scheduleAt(secondsToNs(0.3), Phase::kDecide, [](EngineContext& c) {
      proto::ArmCommand bad;
      bad.set_mode(proto::ArmCommand::TORQUE);
      bad.add_torque_nm(1.0);
      c.publish("arm/command", bad);
    });
  }
};

TEST(SimulatedArm, FollowsSetpointsFromTheCommandTopic) {
  Simulation sim(SimulationConfig{});
  auto& arm = sim.add(std::make_unique<SimulatedArm>("arm", SimArmConfig::defaults()));
  sim.add(std::make_unique<SetpointPublisher>());
  sim.assemble();
  proto::TrialRecord record;
  sim.runTrial(0, record);
  EXPECT_EQ(arm.state().mode, ArmMode::kTrack);
  EXPECT_LT((arm.state().q_rad - Stroke::end()).cwiseAbs().maxCoeff(), 5e-3);
  ASSERT_EQ(arm.stops().size(), 1u);
  EXPECT_EQ(arm.stops()[0].reason, StopReason::kBadCommand);
  const proto::ArmStop p = toProto(arm.stops()[0]);
  EXPECT_EQ(p.reason(), proto::ARM_STOP_BAD_COMMAND);
  EXPECT_NE(p.text().find("7 finite values"), std::string::npos);
  bool found = false;
  for (const auto& m : record.metric()) found |= m.name() == "arm.stops" && m.value() == 1.0;
  EXPECT_TRUE(found);
  // The stop reaches the trial record with its reason and text.
  ASSERT_EQ(record.arm_stop_size(), 1);
  EXPECT_EQ(record.arm_stop(0).reason(), proto::ARM_STOP_BAD_COMMAND);
  EXPECT_EQ(record.arm_stop(0).text(), p.text());
}

}  // namespace
}  // namespace ttsim::arm

namespace ttsim::arm {
namespace {

// The racket the ball sees (DH chain + geometric Jacobian) is the Simbody model's racket:
// position, normal, velocity and angular velocity at random joint states.
TEST(SimulatedArm, RacketFromTheDhChainEqualsSimbodysRacket) {
  SimulatedArm arm("arm", simbodyDefaults());
  std::uint64_t s = 12345;
  auto u = [&] {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * 0x1.0p-53 * 2.0 - 1.0;
  };
  for (int k = 0; k < 100; ++k) {
    Vector7d q, qd;
    for (int i = 0; i < 7; ++i) {
      q[i] = 1.5 * u();
      qd[i] = 3.0 * u();
    }
    const RacketState a = arm.racketFromJoints(q, qd), b = arm.plant().racketState(q, qd);
    EXPECT_LT((a.p_W_m - b.p_W_m).norm(), 1e-12);
    EXPECT_LT((a.n_W - b.n_W).norm(), 1e-12);
    EXPECT_LT((a.v_W_mps - b.v_W_mps).norm(), 1e-11);
    EXPECT_LT((a.w_W_radps - b.w_W_radps).norm(), 1e-11);
  }
}

}  // namespace
}  // namespace ttsim::arm
