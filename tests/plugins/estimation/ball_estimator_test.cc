// The estimator plugin in an engine trial: the true ball, the launcher, the camera system
// and the plugin; its published hitting-point predictions converge on the true crossing.
#include <gtest/gtest.h>

#include "engine/plugin_registry.h"
#include "models/ball/camera.h"
#include "models/ball/serve.h"
#include "plugins/estimation/ball_estimator.h"

namespace ttsim::estimation {
namespace {

class Launcher : public Component {
 public:
  Launcher(ball::BallModel& b, const ball::Serve& s) : Component("launcher"), ball_(b), serve_(s) {}
  void onTrialStart(EngineContext& ctx) override {
    ctx.scheduleAt(0, Phase::kPhysics, [this](EngineContext& c) {
      ball_.launch(c.nowSeconds(), serve_.p_W, serve_.v_W, serve_.w_W);
    });
  }

 private:
  ball::BallModel& ball_;
  ball::Serve serve_;
};

class EstimateSink : public Component {
 public:
  EstimateSink() : Component("agent") {}
  void declare(Wiring& w) override {
    w.subscribe<proto::BallEstimateMsg>("ball/estimate", 0,
                                        [this](EngineContext&, const proto::BallEstimateMsg& m) {
                                          msgs_.push_back(m);
                                        });
  }
  std::vector<proto::BallEstimateMsg> msgs_;
};

TEST(BallEstimatorPlugin, PublishesConvergingHitPredictionsInATrial) {
  proto::BallModelConfig bc;
  bc.mutable_table()->set_distance_m(0.8);
  ball::BallModel offline(bc);
  const proto::ServeConfig sc = ball::paperServeConfig(ball::ServeMode::kOscillatingLauncher, offline.table());
  RngStream rng(3, "launcher", "serve", 0);
  const ball::Serve serve = ball::sampleServe(sc, offline.params(), offline.table(), rng);
  const ball::PlaneCrossing truth = ball::flyToHittingPlane(offline, serve, 0.0, sc.hit_plane_y_m());
  ASSERT_TRUE(truth.reached);

  SimulationConfig cfg;
  cfg.seed = 11;
  cfg.trial_timeout_ns = 2 * kNsPerSecond;
  Simulation sim(cfg);
  auto& b = sim.add(std::make_unique<ball::BallModel>(bc));
  sim.add(std::make_unique<Launcher>(b, serve));
  sim.add(std::make_unique<ball::CameraSystem>(ball::CameraRig::defaultConfig(b.table()), b));
  // Built through the registry, as a scenario would.
  PluginRegistry reg;
  registerEstimationPlugins(reg);
  proto::PluginSpec spec;
  spec.set_name("ekf");
  spec.set_type("ball_ekf");
  spec.set_config("table_z_top_m: " + std::to_string(b.table().z_top_m) +
                  " table_y_near_m: -0.8 table_y_far_m: -3.54 hit_plane_y_m: " +
                  std::to_string(sc.hit_plane_y_m()));
  proto::Scenario scenario;
  sim.add(reg.create(PluginArgs{spec, scenario, ""}));
  auto& sink = sim.add(std::make_unique<EstimateSink>());
  sim.assemble();
  proto::TrialRecord rec;
  sim.runTrial(0, rec);

  ASSERT_GT(sink.msgs_.size(), 20u);
  // The last prediction made at least 100 ms before the true crossing.
  const proto::BallEstimateMsg* last = nullptr;
  for (const auto& m : sink.msgs_) {
    if (m.hit_valid() && m.t_s() <= truth.t_s - 0.1) last = &m;
  }
  ASSERT_NE(last, nullptr);
  const Eigen::Vector3d p(last->hit(0), last->hit(1), last->hit(2));
  EXPECT_LT((p - truth.state.p_W).norm(), 0.08);
  EXPECT_NEAR(last->hit_t_s(), truth.t_s, 0.02);
  EXPECT_EQ(last->cov_size(), 36);
  EXPECT_EQ(last->hit_cov_size(), 49);
}

TEST(BallEstimatorPlugin, RejectsAConfigThatIsNotText) {
  PluginRegistry reg;
  registerEstimationPlugins(reg);
  proto::PluginSpec spec;
  spec.set_name("ekf");
  spec.set_type("ball_ekf");
  spec.set_config("no_such_field: 1");
  proto::Scenario scenario;
  try {
    reg.create(PluginArgs{spec, scenario, ""});
    FAIL() << "expected an exception";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_field"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ttsim::estimation
