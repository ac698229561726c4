#include "plugins/estimation/ball_estimator.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <stdexcept>

namespace ttsim::estimation {

BallEstimator::BallEstimator(const proto::BallEstimatorConfig& config, std::string name)
    : Component(std::move(name)), config_(config), ekf_(config) {}

void BallEstimator::declare(Wiring& wiring) {
  wiring.declareType(kOutputTopic, proto::BallEstimateMsg::descriptor()->full_name());
  wiring.subscribe<proto::CameraFrame>(kInputTopic, 0, [this](EngineContext& ctx, const proto::CameraFrame& f) {
    const BallEkf::Result r = ekf_.update(f);
    if (r != BallEkf::Result::kAccepted && r != BallEkf::Result::kReset) return;
    const BallEstimate& e = ekf_.estimate();
    if (!e.valid) return;
    proto::BallEstimateMsg m;
    m.set_t_s(e.t_s);
    m.set_valid(true);
    for (int i = 0; i < 6; ++i) m.add_x(e.x[i]);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) m.add_cov(e.P(i, j));
    const HitPrediction h = predictHit(ekf_.dynamics(), e);
    m.set_hit_valid(h.valid);
    if (h.valid) {
      m.set_hit_t_s(h.t_s);
      for (int i = 0; i < 3; ++i) m.add_hit(h.p_W[i]);
      for (int i = 0; i < 3; ++i) m.add_hit(h.v_W[i]);
      for (int i = 0; i < 7; ++i)
        for (int j = 0; j < 7; ++j) m.add_hit_cov(h.cov(i, j));
    }
    ctx.publish(kOutputTopic, m);
  });
}

void BallEstimator::onTrialStart(EngineContext& /*ctx*/) { ekf_.reset(); }

namespace {
// Keeps the parser's messages for the exception instead of logging them.
struct Collector : google::protobuf::io::ErrorCollector {
  std::string text;
  void AddError(int line, int column, const std::string& message) override {
    text += std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " + message;
  }
};
}  // namespace

void registerEstimationPlugins(PluginRegistry& registry) {
  registry.add("ball_ekf", "EKF on camera frames + hitting-plane predictor (plugins/estimation)",
               [](const PluginArgs& args) -> std::unique_ptr<Component> {
                 proto::BallEstimatorConfig c;
                 Collector errors;
                 google::protobuf::TextFormat::Parser parser;
                 parser.RecordErrorsTo(&errors);
                 if (!parser.ParseFromString(args.spec.config(), &c)) {
                   throw std::invalid_argument("plugin " + args.spec.name() + ": config " +
                                               errors.text + ": expected a text-format BallEstimatorConfig");
                 }
                 // The table as the robot knows it: the scenario's (the task's geometry),
                 // unless the config states its own belief.
                 const auto& w = args.scenario.world();
                 const auto& t = w.table();
                 const double z_top = t.height_m() - w.base_height_m();
                 if (!c.has_table_z_top_m()) c.set_table_z_top_m(z_top);
                 if (!c.has_table_y_near_m()) c.set_table_y_near_m(-t.distance_m());
                 if (!c.has_table_y_far_m()) c.set_table_y_far_m(-t.distance_m() - t.length_m());
                 if (!c.has_table_half_width_m()) c.set_table_half_width_m(0.5 * t.width_m());
                 return std::make_unique<BallEstimator>(c, args.spec.name());
               });
}

}  // namespace ttsim::estimation
