// Engine overhead. Figures are read as ratios against baselines measured in the same run:
//  - BM_Engine_PeriodicEvents: cost per handled event (queue, ordering, digest, dispatch)
//    against BM_Baseline_HeapEvents, a bare std::priority_queue push/pop of the same keys.
//  - BM_Engine_DefaultTrial: one trial of the default scenario (serve, flight, bounces,
//    referee) in memory.
//  - BM_Rng_Philox vs BM_Baseline_Mt19937: one 64-bit draw.
#include <benchmark/benchmark.h>

#include <queue>
#include <random>

#include "apps/builder.h"
#include "engine/rng.h"
#include "engine/simulation.h"
#include "engine/study.h"

namespace ttsim {
namespace {

class Ticker : public Component {
 public:
  Ticker(std::string n, std::uint64_t hz) : Component(std::move(n)), hz_(hz) {}
  void onTrialStart(EngineContext& ctx) override {
    ctx.schedulePeriodic(hz_, 1, 0, Phase::kDecide, [this](EngineContext&) { ++count; });
  }
  std::uint64_t count = 0;

 private:
  std::uint64_t hz_;
};

// 8 periodic sources at 500 Hz..4 kHz for 1 s of simulated time.
void BM_Engine_PeriodicEvents(benchmark::State& state) {
  SimulationConfig cfg;
  cfg.trial_timeout_ns = kNsPerSecond;
  Simulation sim(cfg);
  for (int i = 0; i < 8; ++i) sim.add(std::make_unique<Ticker>("t" + std::to_string(i), 500 * (i + 1)));
  std::uint64_t events = 0;
  std::uint32_t trial = 0;
  for (auto _ : state) {
    proto::TrialRecord rec;
    events += sim.runTrial(trial++, rec).events;
  }
  state.counters["events"] = benchmark::Counter(static_cast<double>(events), benchmark::Counter::kIsRate);
  state.counters["ns_per_event"] = benchmark::Counter(
      static_cast<double>(events), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Engine_PeriodicEvents)->Unit(benchmark::kMillisecond);

// The same event count through a bare binary heap of (time, source) keys.
void BM_Baseline_HeapEvents(benchmark::State& state) {
  std::uint64_t events = 0;
  for (auto _ : state) {
    using Item = std::pair<std::int64_t, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
    std::vector<PeriodicGrid> grids;
    std::vector<std::int64_t> k(8, 0);
    for (int i = 0; i < 8; ++i) {
      grids.emplace_back(500 * (i + 1));
      q.push({0, i});
    }
    std::uint64_t sink = 0;
    while (!q.empty()) {
      const auto [t, i] = q.top();
      q.pop();
      if (t >= kNsPerSecond) continue;
      sink += static_cast<std::uint64_t>(t);
      ++events;
      q.push({grids[i].time(++k[i]), i});
    }
    benchmark::DoNotOptimize(sink);
  }
  state.counters["ns_per_event"] = benchmark::Counter(
      static_cast<double>(events), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Baseline_HeapEvents)->Unit(benchmark::kMillisecond);

void BM_Engine_DefaultTrial(benchmark::State& state) {
  const auto sc = loadDefaultScenario(app::validationEnv());
  Simulation sim(simulationConfig(sc.scenario, 1));
  app::simulationBuilder()(sim, sc);
  std::uint32_t trial = 0;
  double sim_s = 0;
  for (auto _ : state) {
    proto::TrialRecord rec;
    sim.runTrial(trial++, rec);
    sim_s += rec.sim_time_s();
  }
  state.counters["x_real_time"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Engine_DefaultTrial)->Unit(benchmark::kMicrosecond);

void BM_Rng_Philox(benchmark::State& state) {
  RngStream r(1, "bench", "u64", 0);
  for (auto _ : state) benchmark::DoNotOptimize(r.nextU64());
}
BENCHMARK(BM_Rng_Philox);

void BM_Baseline_Mt19937(benchmark::State& state) {
  std::mt19937_64 r(1);
  for (auto _ : state) benchmark::DoNotOptimize(r());
}
BENCHMARK(BM_Baseline_Mt19937);

void BM_Rng_Normal(benchmark::State& state) {
  RngStream r(1, "bench", "normal", 0);
  for (auto _ : state) benchmark::DoNotOptimize(r.normal());
}
BENCHMARK(BM_Rng_Normal);

}  // namespace
}  // namespace ttsim

BENCHMARK_MAIN();
