#include "models/world/oracle.h"

#include "estimation.pb.h"
#include "messages.pb.h"
#include "models/ball/serve.h"

namespace ttsim::models {

BallOracle::BallOracle(std::string name, const proto::Oracle& config,
                       const proto::BallModelConfig& truth)
    : Component(std::move(name)),
      config_(config),
      ball_(std::make_unique<ball::BallModel>(truth, "oracle_ball")) {}

void BallOracle::declare(Wiring& wiring) {
  wiring.declareType(config_.topic(), proto::BallEstimateMsg::descriptor()->full_name());
  wiring.subscribe<proto::BallServe>(
      "ball/serve", 0,
      std::function<void(EngineContext&, const proto::BallServe&)>(
          [this](EngineContext& ctx, const proto::BallServe& m) {
            ball::Serve s;
            s.p_W = {m.px(), m.py(), m.pz()};
            s.v_W = {m.vx(), m.vy(), m.vz()};
            s.w_W = {m.wx(), m.wy(), m.wz()};
            const ball::PlaneCrossing c =
                ball::flyToHittingPlane(*ball_, s, m.t_s(), config_.hit_plane_y_m());
            auto out = std::make_shared<proto::BallEstimateMsg>();
            out->set_t_s(m.t_s());
            out->set_valid(true);
            for (double x : {m.px(), m.py(), m.pz(), m.vx(), m.vy(), m.vz()}) out->add_x(x);
            for (int i = 0; i < 36; ++i) out->add_cov(0.0);
            out->set_hit_valid(c.reached);
            if (c.reached) {
              out->set_hit_t_s(c.t_s);
              for (int k = 0; k < 3; ++k) out->add_hit(c.state.p_W[k]);
              for (int k = 0; k < 3; ++k) out->add_hit(c.state.v_W[k]);
              for (int i = 0; i < 49; ++i) out->add_hit_cov(0.0);
            }
            ctx.publish(config_.topic(), std::move(out));
          }));
}

}  // namespace ttsim::models
