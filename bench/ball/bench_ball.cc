// Ball benchmarks. Figures are read as ratios against the baseline measured in the same run
// (BM_Flight_DragOff), never as absolute times:
//   BM_Flight_DragSpin   one full serve to the floor, drag + Magnus + spin, FCL audit on
//   BM_Flight_DragOff    the same serve without drag and Magnus (baseline)
//   BM_Flight_DragSpinNoAudit  the first without the FCL audit (the audit's share)
//   BM_EkfUpdate         one EKF update (predict over 1/60 s + gated correction)
//   BM_PredictHit        one prediction to the hitting plane with its unscented covariance
#include <benchmark/benchmark.h>

#include "models/ball/ball_model.h"
#include "models/ball/serve.h"
#include "plugins/estimation/ball_ekf.h"

namespace {

using namespace ttsim;

ball::Serve aServe(const ball::BallModel& b) {
  const proto::ServeConfig sc = ball::paperServeConfig(ball::ServeMode::kHumanOpponent, b.table());
  RngStream rng(1, "bench", "serve", 0);
  ball::Serve s = ball::sampleServe(sc, b.params(), b.table(), rng);
  s.w_W = Eigen::Vector3d(-150.0, 20.0, 30.0);
  return s;
}

void flight(benchmark::State& state, bool drag, bool audit) {
  proto::BallModelConfig c;
  c.mutable_table()->set_distance_m(0.8);
  c.mutable_flight()->set_drag_enabled(drag);
  c.mutable_flight()->set_magnus_enabled(drag);
  c.mutable_contact()->set_ccd_audit(audit);
  ball::BallModel b(c);
  const ball::Serve s = aServe(b);
  long contacts = 0;
  for (auto _ : state) {
    b.launch(0.0, s.p_W, s.v_W, s.w_W);
    while (b.inFlight()) {
      if (b.advanceToSeconds(10.0).state_event) ++contacts;
    }
    benchmark::DoNotOptimize(b.contacts().back().t_s);
  }
  state.counters["contacts"] = static_cast<double>(contacts) / state.iterations();
  state.counters["steps"] = static_cast<double>(b.integratorSteps()) / state.iterations();
}

void BM_Flight_DragOff(benchmark::State& s) { flight(s, false, true); }
void BM_Flight_DragSpin(benchmark::State& s) { flight(s, true, true); }
void BM_Flight_DragSpinNoAudit(benchmark::State& s) { flight(s, true, false); }

proto::CameraFrame frameAt(const estimation::BallDynamics& dyn, const estimation::Vector6d& x0, double t) {
  const estimation::Vector6d x = dyn.propagate(x0, t);
  proto::CameraFrame f;
  f.set_valid(true);
  f.set_t_s(t);
  f.set_px(x[0]);
  f.set_py(x[1]);
  f.set_pz(x[2]);
  return f;
}

void BM_EkfUpdate(benchmark::State& state) {
  proto::BallEstimatorConfig c;
  estimation::BallDynamics dyn(c);
  estimation::Vector6d x0;
  x0 << 0.1, -3.2, -0.6, -0.3, 4.5, 1.0;
  std::vector<proto::CameraFrame> frames;
  for (int k = 0; k < 30; ++k) frames.push_back(frameAt(dyn, x0, k / 60.0));
  estimation::BallEkf ekf(c);
  for (int k = 0; k < 10; ++k) ekf.update(frames[k]);
  const estimation::BallEkf warm = ekf;
  std::size_t k = 10;
  for (auto _ : state) {
    if (k == frames.size()) {
      state.PauseTiming();
      ekf = warm;
      k = 10;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(ekf.update(frames[k++]));
  }
}

void BM_PredictHit(benchmark::State& state) {
  proto::BallEstimatorConfig c;
  estimation::BallDynamics dyn(c);
  estimation::Vector6d x0;
  x0 << 0.1, -3.2, -0.6, -0.3, 4.5, 1.0;
  estimation::BallEkf ekf(c);
  for (int k = 0; k < 12; ++k) ekf.update(frameAt(dyn, x0, k / 60.0));
  for (auto _ : state) {
    const estimation::HitPrediction h = estimation::predictHit(ekf.dynamics(), ekf.estimate());
    benchmark::DoNotOptimize(h.t_s);
  }
}

BENCHMARK(BM_Flight_DragOff);
BENCHMARK(BM_Flight_DragSpin);
BENCHMARK(BM_Flight_DragSpinNoAudit);
BENCHMARK(BM_EkfUpdate);
BENCHMARK(BM_PredictHit);

}  // namespace

BENCHMARK_MAIN();
