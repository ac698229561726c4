// Movement-primitive benchmarks. Figures are ratios against BM_Baseline_Quintic7 (evaluating the
// seven quintic moving targets of one tick, i.e. the cheapest thing a 500 Hz joint-trajectory
// generator must do), measured in the same run; never absolute timings.
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "plugins/primitives/imitation.h"
#include "plugins/primitives/primitive.h"
#include "plugins/primitives/segmentation.h"
#include "plugins/primitives/stroke_synthesis.h"

namespace tp = ttsim::primitives;

namespace {

const tp::Demonstration& hitSegment() {
  static const tp::Demonstration hit = [] {
    const tp::SyntheticStroke stroke = tp::synthesizeStroke(1, 0, tp::StrokeOptions{});
    tp::Demonstration rec = stroke.recording;
    rec.velocity.resize(rec.position.rows(), rec.position.cols());
    rec.acceleration.resize(rec.position.rows(), rec.position.cols());
    tp::differentiate(rec.position, rec.sample_period_s, rec.velocity, rec.acceleration);
    const tp::StrokeSegments seg = tp::segmentStroke(rec.velocity, stroke.contact_index);
    return tp::sliceDemonstration(rec, seg[tp::Submovement::kHit].first, seg[tp::Submovement::kHit].last);
  }();
  return hit;
}

tp::PrimitiveParameters hitPrimitive(tp::Formulation f, int basis) {
  tp::ImitationOptions o;
  o.formulation = f;
  o.basis_count = basis;
  return tp::imitate(hitSegment(), o);
}

// Restart the movement when it ends so every measured tick is inside [0, T_f].
template <typename Stepper>
void tickLoop(benchmark::State& state, tp::Primitive& prim, Stepper&& step) {
  const double dt = 0.002;
  const int ticks = static_cast<int>(prim.parameters().duration_s / dt) - 1;
  int k = 0;
  for (auto _ : state) {
    if (k++ == ticks) {
      state.PauseTiming();
      prim.startAsDemonstrated();
      k = 1;
      state.ResumeTiming();
    }
    step(dt);
    benchmark::DoNotOptimize(prim.position().data());
  }
}

void BM_Baseline_Quintic7(benchmark::State& state) {
  std::vector<tp::QuinticTarget> q(7);
  for (int d = 0; d < 7; ++d) q[static_cast<size_t>(d)].plan(0.0, 0.3, {0.1 * d, 0.2, 0.0}, {1.0, 2.0, 0.0});
  double t = 0.0, sink = 0.0;
  for (auto _ : state) {
    t = t > 0.3 ? 0.0 : t + 0.002;
    for (const auto& qi : q) sink += qi.evaluate(t).acceleration;
    benchmark::DoNotOptimize(sink);
  }
}
BENCHMARK(BM_Baseline_Quintic7);

void BM_Tick7(benchmark::State& state) {
  const auto f = static_cast<tp::Formulation>(state.range(0));
  tp::Primitive prim(hitPrimitive(f, static_cast<int>(state.range(1))));
  prim.startAsDemonstrated();
  tickLoop(state, prim, [&](double dt) { prim.step(dt); });
  state.SetLabel(tp::formulationName(f));
}
BENCHMARK(BM_Tick7)
    ->ArgNames({"formulation", "basis"})
    ->Args({static_cast<int>(tp::Formulation::kMuelling2013), 30})
    ->Args({static_cast<int>(tp::Formulation::kMuelling2013), 60})
    ->Args({static_cast<int>(tp::Formulation::kKober2010), 30})
    ->Args({static_cast<int>(tp::Formulation::kIjspeert2002), 30});

// MoMP with L primitives: naive L-fold integration vs the collapsed blended primitive (DESIGN.md).
void BM_MixtureNaive7(benchmark::State& state) {
  const int L = static_cast<int>(state.range(0));
  std::vector<tp::Primitive> prims;
  for (int i = 0; i < L; ++i) {
    prims.emplace_back(hitPrimitive(tp::Formulation::kMuelling2013, 30));
    prims.back().startAsDemonstrated();
  }
  Eigen::VectorXd mix(7);
  const double dt = 0.002;
  const int ticks = static_cast<int>(prims[0].parameters().duration_s / dt) - 1;
  int k = 0;
  for (auto _ : state) {
    if (k++ == ticks) {
      state.PauseTiming();
      for (auto& p : prims) p.startAsDemonstrated();
      k = 1;
      state.ResumeTiming();
    }
    mix.setZero();
    for (auto& p : prims) {
      p.step(dt);
      mix += (1.0 / L) * p.position();
    }
    benchmark::DoNotOptimize(mix.data());
  }
}
BENCHMARK(BM_MixtureNaive7)->Arg(10);

void BM_MixtureCollapsed7(benchmark::State& state) {
  const int L = static_cast<int>(state.range(0));
  std::vector<tp::PrimitiveParameters> lib(static_cast<size_t>(L), hitPrimitive(tp::Formulation::kMuelling2013, 30));
  std::vector<const tp::PrimitiveParameters*> ptrs;
  for (const auto& p : lib) ptrs.push_back(&p);
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(L, 1.0 / L);
  tp::Primitive prim(tp::collapseMixture(ptrs, c, lib[0].start_position, lib[0].goal_position));
  prim.startAsDemonstrated();
  tickLoop(state, prim, [&](double dt) { prim.step(dt); });
}
BENCHMARK(BM_MixtureCollapsed7)->Arg(10);

void BM_ImitationPerDemonstration7(benchmark::State& state) {
  const tp::Demonstration& hit = hitSegment();
  tp::ImitationOptions o;
  o.basis_count = static_cast<int>(state.range(0));
  for (auto _ : state) {
    tp::PrimitiveParameters p = tp::imitate(hit, o);
    benchmark::DoNotOptimize(p.weights.data());
  }
  state.SetLabel(std::to_string(hit.position.cols()) + " samples");
}
BENCHMARK(BM_ImitationPerDemonstration7)->Arg(30);

// Prints every benchmark's time per iteration as a multiple of the baseline's.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.iterations == 0) continue;
      const double per_iter = r.cpu_accumulated_time / static_cast<double>(r.iterations);  // CPU: the 2 cores are shared
      order_.push_back(r.benchmark_name());
      seconds_[r.benchmark_name()] = per_iter;
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const auto base = seconds_.find("BM_Baseline_Quintic7");
    if (base == seconds_.end()) return;
    std::printf("\nCPU-time ratios against BM_Baseline_Quintic7 (7 quintic target evaluations), same run:\n");
    for (const std::string& name : order_) {
      std::printf("  %-60s %10.2f x\n", name.c_str(), seconds_[name] / base->second);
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
