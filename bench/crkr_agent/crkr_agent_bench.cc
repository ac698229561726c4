// The CrKR agent's per-trial set-up cost (plugins/crkr_agent, issue 7). Figures are CPU-time
// ratios against BM_Baseline_CrkrAdd (appending the 1,000th sample to CrKR: the agent's per-trial
// learning update), measured in the same run; never absolute timings.
//   BM_NetCrossing     s: the ball's estimate flown to the net plane (RK4 with drag)
//   BM_CrkrDraw/n      σ²(s) and δ ~ N(δ̄(s), Σ(s)) at n samples
//   BM_StrokePlan      planStroke from rest to the drawn hit, with its limit and table checks
//   BM_TrialSetup/n    all three: what the agent does when the ball estimate arrives
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "engine/rng.h"
#include "models/arm/arm_params.h"
#include "models/arm/table_guard.h"
#include "plugins/crkr_agent/crkr_agent.h"
#include "plugins/kinematics/wam_kinematics_proto.h"

namespace tl = ttsim::learning;
namespace tc = ttsim::crkr_agent;
namespace tpl = ttsim::player;

namespace {

tl::CrkrConfig crkrConfig() {
  tl::CrkrConfig c;
  c.length_scale = Eigen::VectorXd::Constant(6, 0.5);
  c.exploration_scale = Eigen::VectorXd::Constant(15, 0.06);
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

// A served ball of the paper's simulation (defaults.pbtxt geometry) and the analytic player's
// plan for it: the hit the CrKR draw replaces.
struct Fixture {
  ttsim::proto::AnalyticPlayerConfig cfg;
  tpl::CourtModel court;
  tpl::Vector7d rest, qd_max;
  std::unique_ptr<tpl::HitPlanner> planner;
  ttsim::arm::DhChain chain{ttsim::arm::wam7wParams()};
  std::unique_ptr<ttsim::arm::TableGuard> guard;
  tpl::HitPlan hit;
  Eigen::Vector3d p0{0.1, -3.24, -0.76}, v0{0.0, 5.0, 1.2};

  Fixture() {
    const auto& arm = ttsim::arm::wam7wParams();
    for (int i = 0; i < 7; ++i) {
      rest[i] = arm.rest_q_rad(i);
      qd_max[i] = arm.joint(i).velocity_max_radps();
    }
    court.net_y_m = -0.3 - 1.37;
    court.net_top_z_m = -0.91 + 0.1525;
    court.target_W = {0.0, -0.3 - 2.055, -0.89};
    planner = std::make_unique<tpl::HitPlanner>(
        cfg, ttsim::kinematics::kinematicParamsFromProto(arm), court, qd_max, rest);
    ttsim::proto::World w;
    w.set_base_height_m(1.67);
    auto* t = w.mutable_table();
    t->set_length_m(2.74);
    t->set_width_m(1.525);
    t->set_height_m(0.76);
    t->set_distance_m(0.3);
    t->set_net_height_m(0.1525);
    t->set_net_overhang_m(0.1525);
    guard = std::make_unique<ttsim::arm::TableGuard>(arm, ttsim::arm::tableBoxFromWorld(w));
    hit = planner->plan(0.75, Eigen::Vector3d(0.2, 0.0, -0.55), Eigen::Vector3d(-0.2, 4.0, 0.8),
                        rest);
  }

  bool clear(const tpl::Vector7d& q, std::string* why) const {
    std::array<Eigen::Isometry3d, 8> X;
    chain.frames(q, X);
    const double stop = ttsim::arm::wam7wParams().table_stop_distance_m() + 0.005;
    const double d = guard->minDistance(X, stop + 0.05).distance_m;
    if (d >= stop) return true;
    if (why) *why = "table";
    return false;
  }

  std::shared_ptr<const tpl::StrokeTrajectory> stroke() const {
    std::string why;
    const tpl::Vector7d zero = tpl::Vector7d::Zero();
    return tpl::planStroke(hit, 0.1, rest, zero, zero, tpl::StageTimes{}, rest,
                           planner->kinematics(), qd_max, cfg.velocity_margin(),
                           cfg.limit_margin_rad(), &why,
                           [this](const tpl::Vector7d& q, std::string* w) { return clear(q, w); });
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_Baseline_CrkrAdd(benchmark::State& state) {
  ttsim::RngStream rng(1, "bench", "crkr", 0);
  const tl::Crkr base = crkrWith(999, rng);
  Eigen::VectorXd s = Eigen::VectorXd::Constant(6, 0.1), d = Eigen::VectorXd::Constant(15, 0.2);
  for (auto _ : state) {
    state.PauseTiming();
    tl::Crkr crkr = base;
    state.ResumeTiming();
    crkr.add(s, d, 0.5);
    benchmark::DoNotOptimize(crkr.size());
  }
}
BENCHMARK(BM_Baseline_CrkrAdd)->Unit(benchmark::kMicrosecond);

void BM_NetCrossing(benchmark::State& state) {
  const Fixture& f = fixture();
  tpl::FlightModel m;
  tc::Vector6d s;
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tc::crossPlaneY(m, f.p0, f.v0, 0.0, f.court.net_y_m, s, t));
    benchmark::DoNotOptimize(s.data());
  }
}
BENCHMARK(BM_NetCrossing)->Unit(benchmark::kMicrosecond);

void BM_CrkrDraw(benchmark::State& state) {
  ttsim::RngStream rng(2, "bench", "crkr", 0), draw(3, "bench", "draw", 0);
  const tl::Crkr crkr = crkrWith(static_cast<int>(state.range(0)), rng);
  Eigen::VectorXd s = Eigen::VectorXd::Constant(6, 0.1), d(15);
  for (auto _ : state) {
    benchmark::DoNotOptimize(crkr.variance(s));
    crkr.sample(s, draw, d);
    benchmark::DoNotOptimize(d.data());
  }
}
BENCHMARK(BM_CrkrDraw)->ArgName("n")->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_StrokePlan(benchmark::State& state) {
  const Fixture& f = fixture();
  if (!f.hit.ok || !f.stroke()) {
    state.SkipWithError("the fixture's hit is not playable");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(f.stroke().get());
}
BENCHMARK(BM_StrokePlan)->Unit(benchmark::kMicrosecond);

void BM_TrialSetup(benchmark::State& state) {
  const Fixture& f = fixture();
  ttsim::RngStream rng(2, "bench", "crkr", 0), draw(3, "bench", "draw", 0);
  const tl::Crkr crkr = crkrWith(static_cast<int>(state.range(0)), rng);
  tpl::FlightModel m;
  tc::Vector6d s;
  Eigen::VectorXd d(15);
  double t = 0.0;
  for (auto _ : state) {
    tc::crossPlaneY(m, f.p0, f.v0, 0.0, f.court.net_y_m, s, t);
    benchmark::DoNotOptimize(crkr.variance(Eigen::VectorXd::Constant(6, 0.1)));
    crkr.sample(Eigen::VectorXd::Constant(6, 0.1), draw, d);
    benchmark::DoNotOptimize(f.stroke().get());
  }
}
BENCHMARK(BM_TrialSetup)->ArgName("n")->Arg(1000)->Unit(benchmark::kMicrosecond);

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
    const auto base = seconds_.find("BM_Baseline_CrkrAdd");
    if (base == seconds_.end()) return;
    std::printf(
        "\nCPU-time ratios against BM_Baseline_CrkrAdd (CrKR's add at n = 1000), same run:\n");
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
