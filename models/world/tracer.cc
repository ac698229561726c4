#include "models/world/tracer.h"

#include <algorithm>

namespace ttsim::models {

Tracer::Tracer(std::string name, const proto::Recording& cfg, const ball::BallModel& ball,
               const arm::ArmInterface* arm)
    : Component(std::move(name)), cfg_(cfg), ball_(ball), arm_(arm) {}

void Tracer::sampleRacket(double t) {
  // The arm has advanced past t (it is advanced before anything is handled at t), and its
  // racket window covers its last two steps.
  const arm::RacketState r = arm_->racketAt(std::max(t, arm_->racketWindowStart_s()));
  auto* s = trace_.add_racket();
  s->set_t_s(t);
  s->set_x(r.p_W_m.x());
  s->set_y(r.p_W_m.y());
  s->set_z(r.p_W_m.z());
  s->set_nx(r.n_W.x());
  s->set_ny(r.n_W.y());
  s->set_nz(r.n_W.z());
  const arm::ArmState st = arm_->state();  // at the last control tick
  for (int i = 0; i < 7; ++i) s->add_q(st.q_rad[i]);
}

void Tracer::declare(Wiring& w) {
  w.subscribe<proto::BallContact>("ball/contact", 0,
                                  [this](EngineContext&, const proto::BallContact& c) {
                                    if (!active_) return;
                                    *trace_.add_contact() = c;
                                    if (arm_ && c.surface() == proto::RACKET) sampleRacket(c.t_s());
                                  });
}

void Tracer::onTrialStart(EngineContext& ctx) {
  trace_.Clear();
  active_ = cfg_.trace_rate_hz() > 0 &&
            (cfg_.trace_max_trials() == 0 || ctx.trial() < cfg_.trace_max_trials());
  if (!active_) return;
  trace_.set_rate_hz(cfg_.trace_rate_hz());
  ctx.schedulePeriodic(cfg_.trace_rate_hz(), 1, 0, Phase::kRecord, [this](EngineContext& c) {
    if (!ball_.exists()) return;
    const double t = c.nowSeconds();
    const ball::BallState b = ball_.stateAt(t);
    auto* s = trace_.add_ball();
    s->set_t_s(t);
    s->set_x(b.p_W.x());
    s->set_y(b.p_W.y());
    s->set_z(b.p_W.z());
    s->set_vx(b.v_W.x());
    s->set_vy(b.v_W.y());
    s->set_vz(b.v_W.z());
    s->set_in_flight(ball_.inFlight());
    if (arm_) sampleRacket(t);
  });
}

void Tracer::onTrialEnd(EngineContext&, proto::TrialRecord& record) {
  if (active_) *record.mutable_trace() = trace_;
}

}  // namespace ttsim::models
