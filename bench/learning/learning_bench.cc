// Learning-agent benchmarks (issue 7). Figures are CPU-time ratios against BM_Baseline_Tick7
// (one control tick of ONE 7-DoF hitting primitive, 30 basis functions), measured in the same
// run; never absolute timings.
//   BM_MompTick/L         one tick of the collapsed MoMP mixture: should be flat in L (≈ 1 x)
//   BM_NaiveMixtureTick/L the same mixture integrated L-fold (what the collapse avoids)
//   BM_MompSetup/L        per movement: gate, collapse the library, start the mixed primitive
//   BM_CrkrAdd/n          append the n-th sample (incremental Cholesky row, O(n²))
//   BM_CrkrPredict/n      δ̄(s), σ²(s) at n samples (O(n²))
//   BM_CrkrBatchRefit/n   dense K + λC Cholesky refit (O(n³)), what the incremental update avoids
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "engine/rng.h"
#include "plugins/learning/crkr.h"
#include "plugins/learning/momp.h"
#include "plugins/primitives/stroke_library.h"
#include "plugins/primitives/stroke_synthesis.h"

namespace tp = ttsim::primitives;
namespace tl = ttsim::learning;

namespace {

constexpr double kDt = 0.002;

// Hit primitives imitated from synthetic strokes (different seeds: different demos).
const std::vector<tp::PrimitiveParameters>& library300() {
  static const std::vector<tp::PrimitiveParameters> lib = [] {
    std::vector<tp::PrimitiveParameters> out;
    tp::ImitationOptions o;
    o.basis_count = 30;
    for (int i = 0; i < 300; ++i) {
      const tp::SyntheticStroke s = tp::synthesizeStroke(1, i, tp::StrokeOptions{});
      out.push_back(tp::imitateStroke(s.recording, s.contact_index, o)
                        .primitive[static_cast<int>(tp::Submovement::kHit)]);
    }
    return out;
  }();
  return lib;
}

std::vector<tp::PrimitiveParameters> library(int L) {
  const auto& all = library300();
  return {all.begin(), all.begin() + L};
}

tl::MompConfig mompConfig() {
  tl::MompConfig c;
  c.fields = {ttsim::proto::AUGMENTED_FIELD_TIME_TO_HIT,
              ttsim::proto::AUGMENTED_FIELD_JOINT_POSITION,
              ttsim::proto::AUGMENTED_FIELD_JOINT_VELOCITY};
  c.gating.length_scale = Eigen::VectorXd::Constant(15, 0.3);
  c.min_coefficient = 0.0;  // worst case for set-up: every primitive blended
  return c;
}

void start(tl::MompPolicy& momp) {
  const tp::PrimitiveParameters& p = momp.library().front();
  momp.startMovement(momp.centre(0), p.start_position, p.start_velocity, p.start_acceleration,
                     p.goal_position, p.goal_velocity, p.duration_s);
}

void BM_Baseline_Tick7(benchmark::State& state) {
  tp::Primitive prim(library300().front());
  prim.startAsDemonstrated();
  const int ticks = static_cast<int>(prim.parameters().duration_s / kDt) - 1;
  int k = 0;
  for (auto _ : state) {
    if (k++ == ticks) {
      state.PauseTiming();
      prim.startAsDemonstrated();
      k = 1;
      state.ResumeTiming();
    }
    prim.step(kDt);
    benchmark::DoNotOptimize(prim.position().data());
  }
}
BENCHMARK(BM_Baseline_Tick7);

void BM_MompTick(benchmark::State& state) {
  tl::MompPolicy momp(library(static_cast<int>(state.range(0))), mompConfig());
  start(momp);
  const int ticks = static_cast<int>(momp.library().front().duration_s / kDt) - 1;
  int k = 0;
  for (auto _ : state) {
    if (k++ == ticks) {
      state.PauseTiming();
      start(momp);
      k = 1;
      state.ResumeTiming();
    }
    momp.step(kDt);
    benchmark::DoNotOptimize(momp.movement().position().data());
  }
  state.counters["mixed"] = momp.mixedCount();
}
BENCHMARK(BM_MompTick)->ArgName("L")->Arg(25)->Arg(300);

void BM_NaiveMixtureTick(benchmark::State& state) {
  const auto lib = library(static_cast<int>(state.range(0)));
  std::vector<tp::Primitive> prims;
  for (const auto& p : lib) prims.emplace_back(p);
  const tp::PrimitiveParameters& p0 = lib.front();
  auto restart = [&] {
    for (auto& p : prims)
      p.start(p0.start_position, p0.start_velocity, p0.start_acceleration, p0.goal_position,
              p0.goal_velocity, p0.duration_s);
  };
  restart();
  const double c = 1.0 / static_cast<double>(lib.size());
  Eigen::VectorXd mix(7);
  const int ticks = static_cast<int>(p0.duration_s / kDt) - 1;
  int k = 0;
  for (auto _ : state) {
    if (k++ == ticks) {
      state.PauseTiming();
      restart();
      k = 1;
      state.ResumeTiming();
    }
    mix.setZero();
    for (auto& p : prims) {
      p.step(kDt);
      mix += c * p.position();
    }
    benchmark::DoNotOptimize(mix.data());
  }
}
BENCHMARK(BM_NaiveMixtureTick)->ArgName("L")->Arg(25)->Arg(300);

void BM_MompSetup(benchmark::State& state) {
  tl::MompPolicy momp(library(static_cast<int>(state.range(0))), mompConfig());
  for (auto _ : state) {
    start(momp);
    benchmark::DoNotOptimize(momp.movement().position().data());
  }
}
BENCHMARK(BM_MompSetup)->ArgName("L")->Arg(25)->Arg(300);

tl::CrkrConfig crkrConfig() {
  tl::CrkrConfig c;
  c.length_scale = Eigen::VectorXd::Constant(6, 0.5);
  return c;
}

tl::Crkr crkrWith(int n, ttsim::RngStream& rng) {
  tl::Crkr crkr(crkrConfig());
  Eigen::VectorXd s(6), d(15);
  for (int j = 0; j < n; ++j) {
    for (int m = 0; m < 6; ++m) s(m) = rng.uniform(-1.0, 1.0);
    for (int o = 0; o < 15; ++o) d(o) = rng.uniform(-1.0, 1.0);
    crkr.add(s, d, rng.uniform(0.1, 2.0));
  }
  return crkr;
}

void BM_CrkrAdd(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  ttsim::RngStream rng(1, "bench", "crkr", 0);
  const tl::Crkr base = crkrWith(n - 1, rng);
  Eigen::VectorXd s = Eigen::VectorXd::Constant(6, 0.1), d = Eigen::VectorXd::Constant(15, 0.2);
  for (auto _ : state) {
    state.PauseTiming();
    tl::Crkr crkr = base;  // n − 1 samples, capacity for the n-th
    state.ResumeTiming();
    crkr.add(s, d, 0.5);
    benchmark::DoNotOptimize(crkr.size());
  }
}
BENCHMARK(BM_CrkrAdd)->ArgName("n")->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_CrkrPredict(benchmark::State& state) {
  ttsim::RngStream rng(2, "bench", "crkr", 0);
  const tl::Crkr crkr = crkrWith(static_cast<int>(state.range(0)), rng);
  Eigen::VectorXd s = Eigen::VectorXd::Constant(6, 0.1), mean(15);
  for (auto _ : state) {
    benchmark::DoNotOptimize(crkr.predict(s, mean));
  }
}
BENCHMARK(BM_CrkrPredict)->ArgName("n")->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_CrkrBatchRefit(benchmark::State& state) {
  ttsim::RngStream rng(3, "bench", "crkr", 0);
  const tl::Crkr crkr = crkrWith(static_cast<int>(state.range(0)), rng);
  Eigen::MatrixXd l, w;
  for (auto _ : state) {
    crkr.batchFactor(l, w);
    benchmark::DoNotOptimize(l.data());
  }
}
BENCHMARK(BM_CrkrBatchRefit)->ArgName("n")->Arg(1000)->Unit(benchmark::kMillisecond);

// Prints every benchmark's CPU time per iteration as a multiple of the baseline's.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.iterations == 0) continue;
      order_.push_back(r.benchmark_name());
      seconds_[r.benchmark_name()] = r.cpu_accumulated_time / static_cast<double>(r.iterations);
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const auto base = seconds_.find("BM_Baseline_Tick7");
    if (base == seconds_.end()) return;
    std::printf(
        "\nCPU-time ratios against BM_Baseline_Tick7 (one tick of one 7-DoF primitive), same "
        "run:\n");
    for (const std::string& name : order_) {
      std::printf("  %-40s %12.2f x\n", name.c_str(), seconds_[name] / base->second);
    }
  }

 private:
  std::vector<std::string> order_;
  std::map<std::string, double> seconds_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
