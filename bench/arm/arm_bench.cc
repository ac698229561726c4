// Cost of 1 s of arm motion at 500 Hz control, per Simbody integrator and accuracy.
//
// The motion: the rest posture, a 0.4 s quintic stroke from t = 0.1 s (racket 3.1 m/s at
// its middle), then holding its end: 500 control ticks, computed torque, zero-order hold,
// the table guard on. The Rest1s cases hold the rest posture for 1 s, with and without
// skipping provably-at-rest periods. Figures are ratios against baselines measured in the
// same run, on thread CPU time (the cost on one core, whatever else the machine runs):
//   x_realtime      simulated seconds per wall second (1 s per iteration)
//   fd_evals_per_tick  wall time per tick / wall time of one forward-dynamics evaluation
//                   (realize(Acceleration) of this model, timed at start-up)
//   vs_rk_merson    speed-up over RungeKuttaMerson at 1e-3 (the naive loop), timed at start-up
//   cost_vs_default wall time / that of the default model (SemiExplicitEulerDirect 2 ms, no
//                   friction, no transmission), timed at start-up: the price of an option
// and the tracking it achieves: max and RMS joint error [rad], racket error at the hit [m].
#include <benchmark/benchmark.h>

#include <cstdint>
#include <ctime>
#include <cmath>
#include <functional>
#include <memory>

#include "models/arm/arm_params.h"
#include "models/arm/sim_arm.h"
#include "models/arm/trajectory.h"
#include "plugins/kinematics/wam_kinematics.h"
#include "plugins/kinematics/wam_kinematics_proto.h"

namespace ttsim::arm {
namespace {

Vector7d restQ() {
  Vector7d q;
  for (int i = 0; i < kDof; ++i) q[i] = wam7wParams().rest_q_rad(i);
  return q;
}

std::shared_ptr<QuinticTrajectory> stroke() {
  Vector7d q_end;
  q_end << 0.9, -0.3, -0.2, 2.2, 0.6, 0.0, 0.0;
  return std::make_shared<QuinticTrajectory>(0.1, 0.4, restQ(), q_end);
}

struct Result {
  double max_e = 0, rms_e = 0, hit_e = 0, realizations_per_tick = 0, steps_per_tick = 0;
  std::int64_t saturated_ticks = 0;
};

// One simulated second; returns the tracking figures.
Result oneSecond(SimulatedArm& arm, const JointTrajectory& traj,
                 const kinematics::WamKinematics* kin, bool command) {
  arm.resetTrial(restQ());
  arm.controlTick();
  if (command) arm.commandTrajectory(
      std::shared_ptr<const JointTrajectory>(&traj, [](const JointTrajectory*) {}), 0.3);
  Result r;
  double sum = 0;
  Vector7d q_d, qd_d, qdd_d;
  for (int k = 0; k < 500; ++k) {
    arm.advancePeriod();
    arm.controlTick();
    if (kin) {
      const Vector7d& q = arm.plant().q();
      const double t = 0.002 * (k + 1);
      traj.evaluate(t, q_d, qd_d, qdd_d);
      const Vector7d e = q_d - q;
      r.max_e = std::max(r.max_e, e.cwiseAbs().maxCoeff());
      sum += e.squaredNorm() / kDof;
      if (k + 1 == 150) r.hit_e = (kin->racketPose(q_d).translation() - kin->racketPose(q).translation()).norm();
    }
  }
  r.rms_e = std::sqrt(sum / 500);
  const PlantStats& s = arm.plant().stats();
  r.realizations_per_tick = static_cast<double>(s.realizations) / 500.0;
  r.steps_per_tick = static_cast<double>(s.steps) / 500.0;
  r.saturated_ticks = arm.loopStats().saturated_ticks;
  return r;
}

// CPU time of this thread [s]: the cost on one core, robust to other processes sharing it.
double threadCpu_s() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double secondsOf(const std::function<void()>& f, int n) {
  const double t0 = threadCpu_s();
  for (int i = 0; i < n; ++i) f();
  return (threadCpu_s() - t0) / n;
}

// Baselines, timed once in this run (best of 5 to resist the shared machine's noise).
struct Baselines {
  double fd_s = 0.0;        // one forward-dynamics evaluation
  double rk_merson_s = 0.0; // one simulated second with RungeKuttaMerson 1e-3
  double default_s = 0.0;   // one simulated second with the default model
};
const Baselines& baselines() {
  static const Baselines b = [] {
    Baselines out;
    const WamPlant plant(wam7wParams());
    Vector7d qdd;
    const Vector7d q = restQ(), qd = Vector7d::Constant(0.5), tau = Vector7d::Constant(1.0);
    out.fd_s = 1e9;
    for (int rep = 0; rep < 5; ++rep) {
      out.fd_s = std::min(out.fd_s, secondsOf([&] { plant.forwardDynamics(q, qd, tau, qdd); }, 2000));
    }
    SimArmConfig c = SimArmConfig::defaults();
    c.plant.integrator = IntegratorKind::kRungeKuttaMerson;
    c.plant.accuracy = 1e-3;
    SimulatedArm arm("arm", c);
    const auto traj = stroke();
    out.rk_merson_s = 1e9;
    for (int rep = 0; rep < 3; ++rep) {
      out.rk_merson_s = std::min(out.rk_merson_s, secondsOf([&] { oneSecond(arm, *traj, nullptr, true); }, 1));
    }
    SimulatedArm plain("arm", SimArmConfig::defaults());
    out.default_s = 1e9;
    for (int rep = 0; rep < 5; ++rep) {
      out.default_s = std::min(out.default_s, secondsOf([&] { oneSecond(plain, *traj, nullptr, true); }, 2));
    }
    return out;
  }();
  return b;
}

void run(benchmark::State& state, IntegratorKind kind, double accuracy, double fixed_step,
         bool command, bool skip, bool friction = false, bool transmission = false) {
  const Baselines& base = baselines();
  SimArmConfig c = SimArmConfig::defaults();
  c.plant.integrator = kind;
  c.plant.accuracy = accuracy;
  c.plant.fixed_step_s = fixed_step;
  c.skip_at_rest = skip;
  c.plant.friction = friction;
  c.compensate_friction = friction;
  c.plant.cable_transmission = transmission;
  SimulatedArm arm("arm", c);
  const kinematics::WamKinematics kin(kinematics::kinematicParamsFromProto(c.params));
  const auto traj = stroke();
  const Result r = oneSecond(arm, *traj, &kin, command);
  double best = 1e9, sum = 0.0;
  int n = 0;
  for (auto _ : state) {
    const double t0 = threadCpu_s();
    oneSecond(arm, *traj, nullptr, command);
    const double dt = threadCpu_s() - t0;
    best = std::min(best, dt);
    sum += dt;
    ++n;
  }
  const double mean = sum / n;
  // Ratios against the same run's baselines, on thread CPU time.
  state.counters["x_realtime"] = 1.0 / mean;
  state.counters["x_realtime_best"] = 1.0 / best;
  state.counters["fd_evals_per_tick"] = mean / 500.0 / base.fd_s;
  state.counters["vs_rk_merson"] = base.rk_merson_s / mean;
  state.counters["cost_vs_default"] = mean / base.default_s;
  state.counters["saturated_ticks"] = static_cast<double>(r.saturated_ticks);
  if (command) {
    state.counters["max_err_rad"] = r.max_e;
    state.counters["rms_err_rad"] = r.rms_e;
    state.counters["hit_err_m"] = r.hit_e;
  }
  state.counters["realiz_per_tick"] = r.realizations_per_tick;
  state.counters["steps_per_tick"] = r.steps_per_tick;
}

#define TTSIM_ARM_BENCH(name, kind, acc, step, command, skip)                             \
  void name(benchmark::State& s) { run(s, IntegratorKind::kind, acc, step, command, skip); } \
  BENCHMARK(name)->Unit(benchmark::kMillisecond)->MinTime(0.5)

TTSIM_ARM_BENCH(BM_Stroke1s_SemiExplicitEulerDirect_2ms, kSemiExplicitEulerDirect, 0, 0.002, true, true);
TTSIM_ARM_BENCH(BM_Stroke1s_SemiExplicitEulerDirect_1ms, kSemiExplicitEulerDirect, 0, 0.001, true, true);
TTSIM_ARM_BENCH(BM_Stroke1s_SemiExplicitEuler_2ms, kSemiExplicitEuler, 0, 0.002, true, true);
TTSIM_ARM_BENCH(BM_Stroke1s_SemiExplicitEuler_1ms, kSemiExplicitEuler, 0, 0.001, true, true);
TTSIM_ARM_BENCH(BM_Stroke1s_SemiExplicitEuler2_acc1e3, kSemiExplicitEuler2, 1e-3, 0.002, true, true);
TTSIM_ARM_BENCH(BM_Stroke1s_RungeKutta3_acc1e3, kRungeKutta3, 1e-3, 0.002, true, true);
TTSIM_ARM_BENCH(BM_Stroke1s_RungeKuttaMerson_acc1e3, kRungeKuttaMerson, 1e-3, 0.002, true, true);
TTSIM_ARM_BENCH(BM_Stroke1s_RungeKuttaMerson_acc1e5, kRungeKuttaMerson, 1e-5, 0.002, true, true);
TTSIM_ARM_BENCH(BM_Stroke1s_RungeKuttaFeldberg_acc1e3, kRungeKuttaFeldberg, 1e-3, 0.002, true, true);
TTSIM_ARM_BENCH(BM_Stroke1s_Verlet_acc1e3, kVerlet, 1e-3, 0.002, true, true);
// With joint friction (compensated in the feed-forward).
void BM_Stroke1s_Friction_SemiExplicitEulerDirect_2ms(benchmark::State& s) {
  run(s, IntegratorKind::kSemiExplicitEulerDirect, 0, 0.002, true, true, true);
}
BENCHMARK(BM_Stroke1s_Friction_SemiExplicitEulerDirect_2ms)->Unit(benchmark::kMillisecond)->MinTime(0.5);
void BM_Stroke1s_Friction_RungeKuttaMerson_acc1e3(benchmark::State& s) {
  run(s, IntegratorKind::kRungeKuttaMerson, 1e-3, 0.002, true, true, true);
}
BENCHMARK(BM_Stroke1s_Friction_RungeKuttaMerson_acc1e3)->Unit(benchmark::kMillisecond)->MinTime(0.5);
// With the cable transmission (reflected rotor inertia in the step, motor-side saturation),
// alone and with friction.
void BM_Stroke1s_Transmission_SemiExplicitEulerDirect_2ms(benchmark::State& s) {
  run(s, IntegratorKind::kSemiExplicitEulerDirect, 0, 0.002, true, true, false, true);
}
BENCHMARK(BM_Stroke1s_Transmission_SemiExplicitEulerDirect_2ms)->Unit(benchmark::kMillisecond)->MinTime(0.5);
void BM_Stroke1s_TransmissionFriction_SemiExplicitEulerDirect_2ms(benchmark::State& s) {
  run(s, IntegratorKind::kSemiExplicitEulerDirect, 0, 0.002, true, true, true, true);
}
BENCHMARK(BM_Stroke1s_TransmissionFriction_SemiExplicitEulerDirect_2ms)->Unit(benchmark::kMillisecond)->MinTime(0.5);
// 1 s holding the rest posture: skipped while provably at rest, and integrated.
TTSIM_ARM_BENCH(BM_Rest1s_SemiExplicitEulerDirect_2ms_skip, kSemiExplicitEulerDirect, 0, 0.002, false, true);
TTSIM_ARM_BENCH(BM_Rest1s_SemiExplicitEulerDirect_2ms_noskip, kSemiExplicitEulerDirect, 0, 0.002, false, false);

}  // namespace
}  // namespace ttsim::arm

BENCHMARK_MAIN();
