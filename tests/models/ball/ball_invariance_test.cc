// Observation invariance: cameras and recorders read interpolated state and never change
// where the integrator steps. Bounce times and states are bit-identical with observers at
// 37, 60 and 1000 Hz, and with and without a recorder.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "engine/simulation.h"
#include "models/ball/ball_model.h"
#include "models/ball/camera.h"

namespace ttsim::ball {
namespace {

// Serves one spinning ball with drag at t = 0.1 s from the opponent's side.
class TestLauncher : public Component {
 public:
  explicit TestLauncher(BallModel& ball) : Component("launcher"), ball_(ball) {}
  void onTrialStart(EngineContext& ctx) override {
    ctx.scheduleAt(100'000'000, Phase::kPhysics, [this](EngineContext& c) {
      const TableGeometry& t = ball_.table();
      ball_.launch(c.nowSeconds(), Eigen::Vector3d(0.1, t.y_far_m - 0.2, t.z_top_m + 0.25),
                   Eigen::Vector3d(-0.4, 5.2, 1.6), Eigen::Vector3d(-120.0, 15.0, 40.0));
    });
  }

 private:
  BallModel& ball_;
};

// A camera-like observer: samples the truth at its own rate in the sense phase.
class Sampler : public Component {
 public:
  Sampler(std::string name, BallModel& ball, std::uint64_t rate_hz, Phase phase)
      : Component(std::move(name)), ball_(ball), rate_hz_(rate_hz), phase_(phase) {}
  void onTrialStart(EngineContext& ctx) override {
    samples_.clear();
    ctx.schedulePeriodic(rate_hz_, 1, 0, phase_, [this](EngineContext& c) {
      if (ball_.exists() && c.nowSeconds() >= ball_.resetTime()) {
        samples_.push_back(ball_.stateAt(c.nowSeconds()).p_W);
      }
    });
  }
  std::vector<Eigen::Vector3d> samples_;

 private:
  BallModel& ball_;
  std::uint64_t rate_hz_;
  Phase phase_;
};

// A recorder: subscribes to the contacts and samples the truth at 500 Hz.
class Recorder : public Sampler {
 public:
  explicit Recorder(BallModel& ball) : Sampler("recorder", ball, 500, Phase::kRecord) {}
  void declare(Wiring& w) override {
    w.subscribe<proto::BallContact>("ball/contact", 0,
                                    [this](EngineContext&, const proto::BallContact& m) {
                                      contacts_.push_back(m);
                                    });
  }
  std::vector<proto::BallContact> contacts_;
};

// Receives the camera system's delayed frames.
class FrameSink : public Component {
 public:
  FrameSink() : Component("agent") {}
  void declare(Wiring& w) override {
    w.subscribe<proto::CameraFrame>("camera/ball", 0,
                                    [this](EngineContext& ctx, const proto::CameraFrame& f) {
                                      ++frames_;
                                      if (f.valid()) ++valid_;
                                      // Delivered exactly one latency after the exposure.
                                      max_delay_err_ = std::max(max_delay_err_,
                                          std::abs(ctx.nowSeconds() - f.t_s() - 0.015));
                                    });
  }
  std::uint64_t frames_ = 0, valid_ = 0;
  double max_delay_err_ = 0.0;
};

struct RunResult {
  std::vector<ContactRecord> contacts;
  long steps = 0;
  std::size_t samples = 0;
  std::uint64_t frames = 0, valid_frames = 0;
  double max_delay_err = 0.0;
  std::vector<proto::BallContact> recorded;
};

RunResult run(std::uint64_t camera_hz, bool with_recorder) {
  SimulationConfig sc;
  sc.seed = 1;
  sc.trial_timeout_ns = 3 * kNsPerSecond;
  Simulation sim(sc);
  auto& ball = sim.add(std::make_unique<BallModel>(proto::BallModelConfig{}));
  sim.add(std::make_unique<TestLauncher>(ball));
  Sampler* cam = nullptr;
  Recorder* rec = nullptr;
  FrameSink* sink = nullptr;
  if (camera_hz > 0) {
    // The real camera system at this rate (noise, dropouts, latency), and a plain sampler.
    proto::CameraSystemConfig cc = CameraRig::defaultConfig(ball.table());
    cc.set_rate_hz(static_cast<std::uint32_t>(camera_hz));
    sim.add(std::make_unique<CameraSystem>(cc, ball));
    sink = &sim.add(std::make_unique<FrameSink>());
    cam = &sim.add(std::make_unique<Sampler>("sampler", ball, camera_hz + 7, Phase::kSense));
  }
  if (with_recorder) rec = &sim.add(std::make_unique<Recorder>(ball));
  sim.assemble();
  proto::TrialRecord record;
  sim.runTrial(0, record);
  RunResult r;
  r.contacts = ball.contacts();
  r.steps = ball.integratorSteps();
  if (cam) r.samples = cam->samples_.size();
  if (sink) {
    r.frames = sink->frames_;
    r.valid_frames = sink->valid_;
    r.max_delay_err = sink->max_delay_err_;
  }
  if (rec) r.recorded = rec->contacts_;
  return r;
}

bool bitEqual(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool bitEqual(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return bitEqual(a.x(), b.x()) && bitEqual(a.y(), b.y()) && bitEqual(a.z(), b.z());
}

TEST(ObservationInvariance, BounceTimesAndStatesBitIdenticalAcrossObservers) {
  const RunResult base = run(0, false);
  // The serve bounces on the robot's court and ends on the floor.
  ASSERT_GE(base.contacts.size(), 2u);
  EXPECT_EQ(base.contacts.front().surface, proto::TABLE_ROBOT_SIDE);
  EXPECT_EQ(base.contacts.back().surface, proto::FLOOR);
  for (std::uint64_t hz : {37u, 60u, 1000u}) {
    for (bool recorder : {false, true}) {
      const RunResult r = run(hz, recorder);
      SCOPED_TRACE(::testing::Message() << hz << " Hz, recorder " << recorder);
      EXPECT_GT(r.samples, 0u);
      EXPECT_GT(r.valid_frames, 0u);
      EXPECT_LT(r.max_delay_err, 1e-9);
      EXPECT_EQ(r.steps, base.steps);
      ASSERT_EQ(r.contacts.size(), base.contacts.size());
      for (std::size_t i = 0; i < r.contacts.size(); ++i) {
        const ContactRecord &a = r.contacts[i], &b = base.contacts[i];
        EXPECT_TRUE(bitEqual(a.t_s, b.t_s)) << i;
        EXPECT_TRUE(bitEqual(a.p_W, b.p_W)) << i;
        EXPECT_TRUE(bitEqual(a.v_in_W, b.v_in_W)) << i;
        EXPECT_TRUE(bitEqual(a.v_out_W, b.v_out_W)) << i;
        EXPECT_TRUE(bitEqual(a.w_out_W, b.w_out_W)) << i;
      }
      if (recorder) {
        // The published contacts carry the same exact times.
        ASSERT_EQ(r.recorded.size(), base.contacts.size());
        for (std::size_t i = 0; i < r.recorded.size(); ++i) {
          EXPECT_TRUE(bitEqual(r.recorded[i].t_s(), base.contacts[i].t_s)) << i;
        }
      }
    }
  }
}

}  // namespace
}  // namespace ttsim::ball
