#include "models/world/tracer.h"

namespace ttsim::models {

Tracer::Tracer(std::string name, const proto::Recording& cfg, const BallisticBall& ball)
    : Component(std::move(name)), cfg_(cfg), ball_(ball) {}

void Tracer::declare(Wiring& w) {
  w.subscribe<proto::BallContact>("ball/contact", 0,
                                  [this](EngineContext&, const proto::BallContact& c) {
                                    if (active_) *trace_.add_contact() = c;
                                  });
}

void Tracer::onTrialStart(EngineContext& ctx) {
  trace_.Clear();
  active_ = cfg_.trace_rate_hz() > 0 &&
            (cfg_.trace_max_trials() == 0 || ctx.trial() < cfg_.trace_max_trials());
  if (!active_) return;
  trace_.set_rate_hz(cfg_.trace_rate_hz());
  ctx.schedulePeriodic(cfg_.trace_rate_hz(), 1, 0, Phase::kRecord, [this](EngineContext& c) {
    const double t = c.nowSeconds();
    const auto p = ball_.position(t);
    const auto v = ball_.velocity(t);
    auto* s = trace_.add_ball();
    s->set_t_s(t);
    s->set_x(p[0]);
    s->set_y(p[1]);
    s->set_z(p[2]);
    s->set_vx(v[0]);
    s->set_vy(v[1]);
    s->set_vz(v[2]);
    s->set_in_flight(ball_.inFlight());
  });
}

void Tracer::onTrialEnd(EngineContext&, proto::TrialRecord& record) {
  if (active_) *record.mutable_trace() = trace_;
}

}  // namespace ttsim::models
