// Cost of 1 s of arm motion at 500 Hz control, per dynamics backend (Eigen, the default, and
// Simbody), per Simbody integrator and accuracy.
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
//   cost_vs_default wall time / that of the default model (Eigen backend,
//                   SemiExplicitEulerDirect 2 ms, no friction, no transmission), timed at
//                   start-up: the price of an option
//   vs_simbody      the same Simbody-backend case (timed at start-up) / this one: the Eigen
//                   backend's speed-up (Eigen cases only)
// BM_PlantTick_* time the plant's own work in one control tick (setTorque, stepPeriod,
// inverseDynamicsAtState, currentLinkFrames: what SimulatedArm asks of WamPlant per tick)
// with counter eigen_vs_simbody = Eigen's cost / Simbody's, both timed in the same run.
// and the tracking it achieves: max and RMS joint error [rad], racket error at the hit [m].
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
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

// 1 s of stroke with the default model and these plant options, best of `reps`.
double strokeSecond_s(const PlantOptions& plant, int reps) {
  SimArmConfig c = SimArmConfig::defaults();
  c.plant = plant;
  c.compensate_friction = plant.friction;
  SimulatedArm arm("arm", c);
  const auto traj = stroke();
  double best = 1e9;
  for (int rep = 0; rep < reps; ++rep) {
    best = std::min(best, secondsOf([&] { oneSecond(arm, *traj, nullptr, true); }, 2));
  }
  return best;
}

// Baselines, timed once in this run (best of 5 to resist the shared machine's noise).
struct Baselines {
  double fd_s = 0.0;        // one forward-dynamics evaluation (Simbody)
  double rk_merson_s = 0.0; // one simulated second with RungeKuttaMerson 1e-3
  double default_s = 0.0;   // one simulated second with the default model
  // One simulated second with the Simbody backend's direct stepper: [friction][transmission].
  double simbody_s[2][2] = {{0.0, 0.0}, {0.0, 0.0}};
};
const Baselines& baselines() {
  static const Baselines b = [] {
    Baselines out;
    PlantOptions simbody;
    simbody.backend = DynamicsBackend::kSimbody;
    const WamPlant plant(wam7wParams(), simbody);
    Vector7d qdd;
    const Vector7d q = restQ(), qd = Vector7d::Constant(0.5), tau = Vector7d::Constant(1.0);
    out.fd_s = 1e9;
    for (int rep = 0; rep < 5; ++rep) {
      out.fd_s = std::min(out.fd_s, secondsOf([&] { plant.forwardDynamics(q, qd, tau, qdd); }, 2000));
    }
    SimArmConfig c = SimArmConfig::defaults();
    c.plant.backend = DynamicsBackend::kSimbody;
    c.plant.integrator = IntegratorKind::kRungeKuttaMerson;
    c.plant.accuracy = 1e-3;
    SimulatedArm arm("arm", c);
    const auto traj = stroke();
    out.rk_merson_s = 1e9;
    for (int rep = 0; rep < 3; ++rep) {
      out.rk_merson_s = std::min(out.rk_merson_s, secondsOf([&] { oneSecond(arm, *traj, nullptr, true); }, 1));
    }
    out.default_s = strokeSecond_s(PlantOptions{}, 5);
    for (int f = 0; f < 2; ++f) {
      for (int t = 0; t < 2; ++t) {
        PlantOptions o = simbody;
        o.friction = f == 1;
        o.cable_transmission = t == 1;
        out.simbody_s[f][t] = strokeSecond_s(o, 5);
      }
    }
    return out;
  }();
  return b;
}

void run(benchmark::State& state, DynamicsBackend backend, IntegratorKind kind, double accuracy,
         double fixed_step, bool command, bool skip, bool friction = false,
         bool transmission = false) {
  const Baselines& base = baselines();
  SimArmConfig c = SimArmConfig::defaults();
  c.plant.backend = backend;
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
  if (backend == DynamicsBackend::kEigen && command && fixed_step == 0.002) {
    state.counters["vs_simbody"] = base.simbody_s[friction][transmission] / mean;
  }
  state.counters["saturated_ticks"] = static_cast<double>(r.saturated_ticks);
  if (command) {
    state.counters["max_err_rad"] = r.max_e;
    state.counters["rms_err_rad"] = r.rms_e;
    state.counters["hit_err_m"] = r.hit_e;
  }
  state.counters["realiz_per_tick"] = r.realizations_per_tick;
  state.counters["steps_per_tick"] = r.steps_per_tick;
}

#define TTSIM_ARM_BENCH_B(name, backend, kind, acc, step, command, skip)                      \
  void name(benchmark::State& s) {                                                           \
    run(s, DynamicsBackend::backend, IntegratorKind::kind, acc, step, command, skip);        \
  }                                                                                          \
  BENCHMARK(name)->Unit(benchmark::kMillisecond)->MinTime(0.5)
#define TTSIM_ARM_BENCH(name, kind, acc, step, command, skip) \
  TTSIM_ARM_BENCH_B(name, kSimbody, kind, acc, step, command, skip)

// The Eigen backend (the default).
TTSIM_ARM_BENCH_B(BM_Stroke1s_Eigen_SemiExplicitEulerDirect_2ms, kEigen, kSemiExplicitEulerDirect, 0, 0.002, true, true);
void BM_Stroke1s_Eigen_Friction_SemiExplicitEulerDirect_2ms(benchmark::State& s) {
  run(s, DynamicsBackend::kEigen, IntegratorKind::kSemiExplicitEulerDirect, 0, 0.002, true, true, true);
}
BENCHMARK(BM_Stroke1s_Eigen_Friction_SemiExplicitEulerDirect_2ms)->Unit(benchmark::kMillisecond)->MinTime(0.5);
void BM_Stroke1s_Eigen_TransmissionFriction_SemiExplicitEulerDirect_2ms(benchmark::State& s) {
  run(s, DynamicsBackend::kEigen, IntegratorKind::kSemiExplicitEulerDirect, 0, 0.002, true, true, true, true);
}
BENCHMARK(BM_Stroke1s_Eigen_TransmissionFriction_SemiExplicitEulerDirect_2ms)->Unit(benchmark::kMillisecond)->MinTime(0.5);
TTSIM_ARM_BENCH_B(BM_Rest1s_Eigen_SemiExplicitEulerDirect_2ms_noskip, kEigen, kSemiExplicitEulerDirect, 0, 0.002, false, false);
// The Simbody backend.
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
  run(s, DynamicsBackend::kSimbody, IntegratorKind::kSemiExplicitEulerDirect, 0, 0.002, true, true, true);
}
BENCHMARK(BM_Stroke1s_Friction_SemiExplicitEulerDirect_2ms)->Unit(benchmark::kMillisecond)->MinTime(0.5);
void BM_Stroke1s_Friction_RungeKuttaMerson_acc1e3(benchmark::State& s) {
  run(s, DynamicsBackend::kSimbody, IntegratorKind::kRungeKuttaMerson, 1e-3, 0.002, true, true, true);
}
BENCHMARK(BM_Stroke1s_Friction_RungeKuttaMerson_acc1e3)->Unit(benchmark::kMillisecond)->MinTime(0.5);
// With the cable transmission (reflected rotor inertia in the step, motor-side saturation),
// alone and with friction.
void BM_Stroke1s_Transmission_SemiExplicitEulerDirect_2ms(benchmark::State& s) {
  run(s, DynamicsBackend::kSimbody, IntegratorKind::kSemiExplicitEulerDirect, 0, 0.002, true, true, false, true);
}
BENCHMARK(BM_Stroke1s_Transmission_SemiExplicitEulerDirect_2ms)->Unit(benchmark::kMillisecond)->MinTime(0.5);
void BM_Stroke1s_TransmissionFriction_SemiExplicitEulerDirect_2ms(benchmark::State& s) {
  run(s, DynamicsBackend::kSimbody, IntegratorKind::kSemiExplicitEulerDirect, 0, 0.002, true, true, true, true);
}
BENCHMARK(BM_Stroke1s_TransmissionFriction_SemiExplicitEulerDirect_2ms)->Unit(benchmark::kMillisecond)->MinTime(0.5);
// 1 s holding the rest posture: skipped while provably at rest, and integrated.
TTSIM_ARM_BENCH(BM_Rest1s_SemiExplicitEulerDirect_2ms_skip, kSemiExplicitEulerDirect, 0, 0.002, false, true);
TTSIM_ARM_BENCH(BM_Rest1s_SemiExplicitEulerDirect_2ms_noskip, kSemiExplicitEulerDirect, 0, 0.002, false, false);

// The plant's work per control tick, as SimulatedArm asks for it.
double plantTicks(WamPlant& plant, int n) {
  Vector7d tau, qdd;
  std::array<Eigen::Isometry3d, 8> X;
  double sink = 0.0;
  plant.reset(restQ(), Vector7d::Constant(0.5));
  for (int k = 0; k < n; ++k) {
    plant.currentLinkFrames(X);
    qdd = Vector7d::Constant(std::sin(0.01 * k));
    plant.inverseDynamicsAtState(qdd, tau);
    plant.setTorque(tau);
    plant.stepPeriod();
    sink += X[7].translation().x();
  }
  return sink;
}

double plantTick_s(DynamicsBackend backend, int reps) {
  PlantOptions o;
  o.backend = backend;
  WamPlant plant(wam7wParams(), o);
  double best = 1e9;
  for (int rep = 0; rep < reps; ++rep) {
    best = std::min(best, secondsOf([&] { benchmark::DoNotOptimize(plantTicks(plant, 500)); }, 1) / 500);
  }
  return best;
}

void BM_PlantTick(benchmark::State& state, DynamicsBackend backend) {
  static const double simbody = plantTick_s(DynamicsBackend::kSimbody, 5);
  PlantOptions o;
  o.backend = backend;
  WamPlant plant(wam7wParams(), o);
  double sum = 0.0;
  int n = 0;
  for (auto _ : state) {
    const double t0 = threadCpu_s();
    benchmark::DoNotOptimize(plantTicks(plant, 500));
    sum += threadCpu_s() - t0;
    ++n;
  }
  const double per_tick = sum / n / 500;
  state.counters["us_per_tick"] = 1e6 * per_tick;
  state.counters["eigen_vs_simbody"] = per_tick / simbody;
}
void BM_PlantTick_Eigen(benchmark::State& s) { BM_PlantTick(s, DynamicsBackend::kEigen); }
void BM_PlantTick_Simbody(benchmark::State& s) { BM_PlantTick(s, DynamicsBackend::kSimbody); }
BENCHMARK(BM_PlantTick_Eigen)->Unit(benchmark::kMicrosecond)->MinTime(0.5);
BENCHMARK(BM_PlantTick_Simbody)->Unit(benchmark::kMicrosecond)->MinTime(0.5);

}  // namespace
}  // namespace ttsim::arm

BENCHMARK_MAIN();
