// Cost of one full trial (serve to landing) — issue 6's benchmark.
//
// Each iteration runs the first kTrials trials of a study in memory (no output files) with
// the app's own SimulationBuilder, so it measures exactly what `ttsim run` runs:
//   BM_Baseline_OracleNoPlayer  launcher, ball, referee, the oracle's prediction, the arm
//                               at rest (skipped) and no player: the world's own cost
//   BM_OraclePlayer             + the analytic player striking with the simulated arm
//                               (predictions from the oracle: no cameras, no EKF)
//   BM_FullDefault              the embedded default scenario, as `ttsim run`: cameras
//                               60 Hz, ball_ekf, analytic_player, arm, landing_map, tracer
//   BM_FullDefault_SimbodyArm   the same with `arm { dynamics: SIMBODY }` (the arm's dynamics
//                               from Simbody instead of the default Eigen chain)
//   BM_FullDefault_AllTrials    the whole default run, all 100 trials (`ttsim run`'s study,
//                               without its output files): issue 6's figure is this one's
//                               x_realtime, the average trial of the default run
//   BM_Drag_AllTrials           the same 100 serves with air drag and Magnus in the world and
//                               drag in the robot's EKF and return planner (the setting of
//                               the real-robot studies P7-P9)
// Figures, on this thread's CPU time (the cost on one core, whatever else runs):
//   x_realtime         simulated seconds per CPU second
//   ms_per_trial       CPU milliseconds per trial
//   vs_baseline        CPU time per trial / that of BM_Baseline_OracleNoPlayer, timed in
//                      the same run (best of 3): what the robot's side costs on top of the
//                      world's
//   sim_s_per_trial    simulated seconds per trial (trials with a return last longer)
//   vs_simbody_arm     CPU time per trial / that of BM_FullDefault_SimbodyArm's scenario,
//                      timed in the same run (best of 3): the Eigen arm's saving
// The first kTrials trials are cheaper than the study's average (later trials bring more balls
// the player works hard on and cannot play), so the 10-trial figures flatter the default run;
// BM_FullDefault_AllTrials runs all of it. Where the default run's time goes (callgrind, Eigen
// arm, after the IK run memo, the box-bounded stroke checks and the written-out DhChain
// products: 12.5 G instructions, from 18.4 G): the player's IK ~38 % (mostly DLS runs from
// seeds that do not converge, 300 iterations each), the ball (CVODE and its racket queries)
// ~17 %, the stroke checks ~9 % (the link frames, then FCL), the arm's control ticks ~10 %
// (its own table guard ~8 %), the EKF and the rest below that.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <string>

#include "apps/builder.h"
#include "engine/scenario.h"
#include "engine/study.h"

namespace ttsim {
namespace {

constexpr std::uint32_t kTrials = 10;

double threadCpu_s() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

const char* kBaseline = R"(schema_version: 1
name: "bench-baseline"
world { ball_model { flight { drag_enabled: false magnus_enabled: false } } }
launcher { mode: PAPER_SIMULATION }
oracle {}
arm {}
study { phase { name: "main" trials: 100 } }
)";

const char* kOraclePlayer = R"(schema_version: 1
name: "bench-oracle-player"
world { ball_model { flight { drag_enabled: false magnus_enabled: false } } }
launcher { mode: PAPER_SIMULATION }
oracle {}
arm {}
study { phase { name: "main" trials: 100 } }
plugin { name: "player" type: "analytic_player" config: "drag_k_per_m: 0" }
)";

const char* kDrag = R"(schema_version: 1
name: "bench-drag"
launcher { mode: PAPER_SIMULATION }
cameras { rate_hz: 60 }
arm {}
study { phase { name: "main" trials: 100 } }
plugin { name: "ball_ekf" type: "ball_ekf" config: "hit_plane_y_m: 0.0" }
plugin { name: "player" type: "analytic_player" }
)";

struct Run {
  double cpu_s = 0.0, sim_s = 0.0;
  double success = 0.0;
};

// `trials` = 0: the whole study.
Run runOnce(const LoadedScenario& sc, std::uint32_t trials = kTrials) {
  StudyOptions o;
  o.seed = 1;
  o.max_trials = trials;
  const double t0 = threadCpu_s();
  const StudyResult r = runStudy(sc, app::simulationBuilder(), o);
  Run out;
  out.cpu_s = threadCpu_s() - t0;
  out.sim_s = r.summary.sim_time_s();
  out.success = r.summary.success_rate();
  return out;
}

const char* const kSimbodyArm = "simbody-arm";

const LoadedScenario& scenario(const char* text) {
  static const LoadedScenario simbody = [] {
    LoadedScenario sc = loadDefaultScenario(app::validationEnv());
    sc.scenario.mutable_arm()->set_dynamics(proto::ArmSection::SIMBODY);
    return sc;
  }();
  if (text == kSimbodyArm) return simbody;
  static const LoadedScenario base = loadScenarioText(kBaseline, "baseline.pbtxt", app::validationEnv());
  static const LoadedScenario player =
      loadScenarioText(kOraclePlayer, "oracle-player.pbtxt", app::validationEnv());
  static const LoadedScenario full = loadDefaultScenario(app::validationEnv());
  static const LoadedScenario drag = loadScenarioText(kDrag, "drag.pbtxt", app::validationEnv());
  if (text == kDrag) return drag;
  if (text == kBaseline) return base;
  if (text == kOraclePlayer) return player;
  return full;
}

// CPU seconds per trial of the baseline, best of 3, timed once in this run.
double baselinePerTrial_s() {
  static const double b = [] {
    double best = 1e9;
    for (int rep = 0; rep < 3; ++rep) best = std::min(best, runOnce(scenario(kBaseline)).cpu_s);
    return best / kTrials;
  }();
  return b;
}

// The same for the default scenario with the Simbody arm.
double simbodyArmPerTrial_s() {
  static const double b = [] {
    double best = 1e9;
    for (int rep = 0; rep < 3; ++rep) best = std::min(best, runOnce(scenario(kSimbodyArm)).cpu_s);
    return best / kTrials;
  }();
  return b;
}

// Runs `sc` once per benchmark iteration (`trials` per run, 0 = the whole study) and sets the
// counters every benchmark reports; returns the CPU seconds per trial.
double timeRuns(benchmark::State& state, const LoadedScenario& sc, std::uint32_t trials) {
  const double base = baselinePerTrial_s();
  const std::uint32_t per_run = trials > 0 ? trials : planTrials(sc.scenario, 0).size();
  double cpu = 0.0, sim = 0.0, success = 0.0;
  int n = 0;
  for (auto _ : state) {
    const Run r = runOnce(sc, trials);
    cpu += r.cpu_s;
    sim += r.sim_s;
    success = r.success;
    ++n;
  }
  const double per_trial = cpu / (n * per_run);
  state.counters["x_realtime"] = sim / cpu;
  state.counters["ms_per_trial"] = 1e3 * per_trial;
  state.counters["vs_baseline"] = per_trial / base;
  state.counters["sim_s_per_trial"] = sim / (n * per_run);
  state.counters["success_rate"] = success;
  return per_trial;
}

void bench(benchmark::State& state, const char* text) {
  const double simbody_arm = simbodyArmPerTrial_s();
  state.counters["vs_simbody_arm"] = timeRuns(state, scenario(text), kTrials) / simbody_arm;
}

// A whole study, all its trials per iteration (the default: as `ttsim run` with no arguments).
void allTrials(benchmark::State& state, const char* text) {
  const LoadedScenario& sc = scenario(text);
  timeRuns(state, sc, 0);
  state.counters["trials"] = planTrials(sc.scenario, 0).size();
}

void BM_FullDefault_AllTrials(benchmark::State& s) { allTrials(s, nullptr); }
void BM_Drag_AllTrials(benchmark::State& s) { allTrials(s, kDrag); }
void BM_Baseline_OracleNoPlayer(benchmark::State& s) { bench(s, kBaseline); }
void BM_OraclePlayer(benchmark::State& s) { bench(s, kOraclePlayer); }
void BM_FullDefault(benchmark::State& s) { bench(s, nullptr); }
void BM_FullDefault_SimbodyArm(benchmark::State& s) { bench(s, kSimbodyArm); }
BENCHMARK(BM_Baseline_OracleNoPlayer)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_OraclePlayer)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_FullDefault)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FullDefault_SimbodyArm)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FullDefault_AllTrials)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Drag_AllTrials)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace ttsim

BENCHMARK_MAIN();
