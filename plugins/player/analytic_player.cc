#include "plugins/player/analytic_player.h"

#include <google/protobuf/text_format.h>

#include <array>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>

#include "models/arm/arm_params.h"
#include "plugins/player/court.h"
#include "plugins/kinematics/wam_kinematics_proto.h"

namespace ttsim::player {

AnalyticPlayer::AnalyticPlayer(std::string name, const proto::AnalyticPlayerConfig& config,
                               arm::ArmInterface& arm, const proto::Scenario& scenario)
    : Component(std::move(name)),
      cfg_(config),
      arm_(arm),
      planner_(config, kinematics::kinematicParamsFromProto(arm::wam7wParams()),
               courtOf(scenario, config), qdMaxOf(arm::wam7wParams()),
               restOf(arm::wam7wParams())),
      rest_(restOf(arm::wam7wParams())),
      qd_max_(qdMaxOf(arm::wam7wParams())),
      table_(arm::wam7wParams(), scenario.world(), config.table_clearance_margin_m()),
      clearance_m_(table_.clearance_m()) {
  rate_hz_ = static_cast<std::int64_t>(arm::wam7wParams().control_rate_hz());
  period_s_ = 1.0 / static_cast<double>(rate_hz_);
}

double AnalyticPlayer::nextTick_s(double t_s) const { return nextControlTick_s(t_s, rate_hz_); }

void AnalyticPlayer::declare(Wiring& wiring) {
  wiring.subscribe<proto::BallEstimateMsg>(
      cfg_.estimate_topic(), 0,
      std::function<void(EngineContext&, const proto::BallEstimateMsg&)>(
          [this](EngineContext& ctx, const proto::BallEstimateMsg& m) { onEstimate(ctx, m, false); }));
  wiring.subscribe<proto::BallContact>(
      "ball/contact", 0,
      std::function<void(EngineContext&, const proto::BallContact&)>(
          [this](EngineContext&, const proto::BallContact& c) {
            if (c.surface() == proto::RACKET && !contact_) {
              contact_ = true;
              contact_t_s_ = c.t_s();
            }
          }));
}

void AnalyticPlayer::onTrialStart(EngineContext& ctx) {
  stages_.swing_s = cfg_.swing_s();
  stages_.follow_through_s = cfg_.follow_through_s();
  stages_.return_s = cfg_.return_s();
  stages_.backswing_fraction = cfg_.backswing_fraction();
  speed_scale_ = 1.0;
  timing_offset_s_ = 0.0;
  if (cfg_.has_teacher()) {
    const auto& v = cfg_.teacher();
    RngStream& rng = ctx.rng("teacher");
    stages_.swing_s *= 1.0 + v.duration_jitter() * rng.uniform(-1.0, 1.0);
    stages_.follow_through_s *= 1.0 + v.duration_jitter() * rng.uniform(-1.0, 1.0);
    stages_.backswing_fraction *= 1.0 + v.backswing_jitter() * rng.uniform(-1.0, 1.0);
    speed_scale_ = 1.0 + v.speed_jitter() * rng.uniform(-1.0, 1.0);
    timing_offset_s_ = v.timing_sigma_s() * rng.normal();
  }
  stroke_.reset();
  plan_ = HitPlan{};
  aim_memo_ = AimMemo{};
  planned_ = gave_up_ = contact_ = ik_failed_ = false;
  replans_ = 0;
  unreachable_.clear();
  first_plan_s_ = contact_t_s_ = 0.0;
  first_state_.setZero();
  racket_error_m_ = -1.0;
  velocity_reward_ = 0.0;
  eval_timer_ = await_timer_ = 0;
  demo_.Clear();
  if (cfg_.record_demonstration()) {
    demo_.set_sample_period_s(period_s_);
    ctx.schedulePeriodic(static_cast<std::uint64_t>(rate_hz_), 1, 0, Phase::kRecord,
                         [this](EngineContext& c) {
                           if (!planned_) return;
                           if (demo_.q_rad_size() == 0) demo_.set_t0_s(c.nowSeconds());
                           if (c.nowSeconds() > stroke_->endTime_s() + 0.05) return;
                           const arm::ArmState s = arm_.state();
                           for (int i = 0; i < 7; ++i) demo_.add_q_rad(s.q_rad[i]);
                         });
  }
}

void AnalyticPlayer::onEstimate(EngineContext& ctx, const proto::BallEstimateMsg& m,
                                bool awaited) {
  if (!m.valid() || !m.hit_valid() || m.hit_size() != 6) return;
  const double now = ctx.nowSeconds();
  const double t_hit = m.hit_t_s() + timing_offset_s_;
  const Eigen::Vector3d p(m.hit(0), m.hit(1), m.hit(2)), v(m.hit(3), m.hit(4), m.hit(5));
  if (!awaited && t_hit - now > cfg_.plan_horizon_s()) {
    // Awaiting: look at this prediction again when the hit is within the horizon, unless a
    // newer one arrives first.
    if (await_timer_ != 0) ctx.cancel(await_timer_);
    await_timer_ = ctx.scheduleAt(secondsToNs(t_hit - cfg_.plan_horizon_s()), Phase::kDecide,
                                  [this, m](EngineContext& c) {
                                    await_timer_ = 0;
                                    onEstimate(c, m, true);
                                  });
    return;
  }
  if (planned_) {
    if (t_hit - now < cfg_.replan_cutoff_s()) return;  // committed to the swing
    if ((p - plan_.p_ball_W).norm() < cfg_.replan_tolerance_m() &&
        std::abs(t_hit - plan_.t_hit_s) < cfg_.replan_tolerance_s()) {
      return;
    }
  }
  if (!planned_ && ik_failed_ && (p - failed_p_W_).norm() < cfg_.replan_tolerance_m() &&
      std::abs(t_hit - failed_t_hit_s_) < cfg_.replan_tolerance_s()) {
    // The same tolerances as for re-planning: a prediction that has not moved from one the
    // IK could not reach is not solved again (the reference is the last one solved, so a
    // drifting prediction is tried again once it has moved that far).
    return;
  }
  const double t0 = nextTick_s(now);
  Vector7d q0, qd0, qdd0;
  if (stroke_) {
    stroke_->evaluate(t0, q0, qd0, qdd0);
  } else {
    q0 = arm_.state().q_rad;
    qd0.setZero();
    qdd0.setZero();
  }
  // The hitting configuration from the usual seed (with the planner's own choice for table
  // clearance) first; if no stroke to it passes the checks, other elbow swivels: the whole
  // stroke, not just the hit, has to stay clear of the table and inside the limits. For each,
  // the stages as configured, then a shallower backswing, then a shorter follow-through too.
  std::string why;
  std::shared_ptr<const StrokeTrajectory> stroke;
  HitPlan h;
  const Vector7d first_seed = planned_ ? plan_.q_hit : rest_;
  // The return flight and the racket's aim do not depend on the seed: solved once per
  // estimate (with drag this is the planner's costliest part), every attempt only solves the
  // posture. The slowest racket's flight time first; if no stroke to it can be executed,
  // the next slowest ones (flight_time_fallbacks), each with its own attempts. A re-plan
  // keeps the committed stroke's flight time (while it still clears the net): the slowest
  // racket's changes with the prediction, and switching moves the racket's normal and speed
  // late in the stroke (1,000 serves with the EKF: 87.7 -> 88.0 % without drag, 89.2 ->
  // 89.5 % with, landing error 0.015 m less, against re-planning to the slowest).
  std::vector<HitPlan> aims = planner_.aimAll(t_hit, p, v, speed_scale_, &aim_memo_);
  if (planned_) HitPlanner::keepFlightTime(aims, plan_.flight_time_s);
  if (aims.empty()) aims.push_back(HitPlanner::noReturnFlight(t_hit, p, v));   // its reason
  const std::size_t n_aims = std::min<std::size_t>(
      aims.size(), planned_ ? 1 : 1 + std::size_t{cfg_.flight_time_fallbacks()});
  bool out_of_reach = true;  // the IK converged from no seed, for every flight time tried
  std::string first_why;
  // The first flight time's hitting posture (if its IK converged): the fallbacks' IK seed.
  // Their racket targets are a few centimetres and degrees away, so the seed alone converges
  // in a few iterations; one that does not is not pursued (no restarts, no other seeds).
  std::optional<Vector7d> first_q_hit;
  for (std::size_t c = 0; c < n_aims && !stroke; ++c) {
    const HitPlan& aimed = aims[c];
    bool reach_out = false;
    // Every attempt solves the IK for the same racket target, and attempt 0 has already run
    // most of the starts the later ones would (HitPlanner::plan's extra seeds, the IK's fixed
    // restarts): one memo of those runs serves them all, with the same results.
    kinematics::IkRunMemo ik_memo;
    // Hitting configurations whose strokes all failed in this call, and why: an attempt whose
    // IK lands on one of them again (its seed converges to the same solution, or falls back
    // on the same restart) would build and check the very same strokes.
    struct Failed {
      Vector7d q_hit;
      std::string why;
    };
    std::array<Failed, 5> failed;
    int n_failed = 0;
    // A fallback flight time gets one attempt, from the first flight time's posture: the
    // other seeds' IK runs are most of a failed plan's cost.
    const int attempts = c == 0 ? 5 : 1;
    for (int attempt = 0; attempt < attempts && !stroke; ++attempt) {
      Vector7d seed = attempt == 0 ? first_seed : rest_;
      if (attempt > 0) seed[attempt <= 2 ? 0 : 2] += attempt % 2 ? -0.5 : 0.5;
      h = aimed;
      if (h.reason.empty()) {
        if (c > 0) {
          planner_.reach(h, *first_q_hit, {}, 0.0, nullptr, 0);
        } else if (attempt == 0) {
          planner_.reach(h, seed, [this](const Vector7d& q) { return table_.distance_m(q); },
                         clearance_m_ + 0.03, &ik_memo);
          if (h.reason.rfind("unreachable: IK residual", 0) != 0) first_q_hit = h.q_hit;
        } else {
          planner_.reach(h, seed, {}, 0.0, &ik_memo);
        }
      }
      if (!h.ok) {
        why = h.reason;
        if (attempt == 0 && h.reason.find("unreachable") == std::string::npos) break;
        // Attempt 0 (with the clearance) has solved the IK from every seed the later attempts
        // use (the rest posture with joint 1 or 3 turned ±0.5 rad, the same target and
        // options) and from all their restarts: if none converged (HitPlanner::plan's "IK
        // residual" reason), none of them can.
        if (attempt == 0 && h.reason.rfind("unreachable: IK residual", 0) == 0) {
          reach_out = true;
          break;
        }
        continue;
      }
      const Failed* seen = nullptr;
      for (int k = 0; k < n_failed && !seen; ++k) {
        if (std::memcmp(failed[k].q_hit.data(), h.q_hit.data(), sizeof(double) * 7) == 0) {
          seen = &failed[k];
        }
      }
      if (seen) {
        why = seen->why;
        continue;
      }
      for (const auto& [back, ft] : {std::pair{1.0, 1.0}, {0.25, 1.0}, {0.0, 0.5}}) {
        StageTimes st = stages_;
        st.backswing_fraction *= back;
        st.follow_through_s *= ft;
        RobotTableModel::Memo last;
        stroke = planStroke(h, t0, q0, qd0, qdd0, st, rest_, planner_.kinematics(), qd_max_,
                            cfg_.velocity_margin(), cfg_.limit_margin_rad(), &why,
                            [this, &last](const Vector7d& q, std::string* w) {
                              return table_.clear(q, w, &last);
                            });
        if (stroke) break;
      }
      if (!stroke && n_failed < static_cast<int>(failed.size())) failed[n_failed++] = {h.q_hit, why};
      if (planned_) break;  // re-planning: keep to the committed swivel
    }
    out_of_reach = out_of_reach && reach_out;
    if (c == 0) first_why = why;
    // Out of the IK's reach: the other flight times move the racket's target by a few
    // centimetres and turn its normal; they are not tried (over 1,000 oracle serves with and
    // without drag, trying them returned no more balls).
    if (reach_out || !first_q_hit) break;
  }
  if (!stroke) why = first_why;
  if (!stroke) {
    if (!planned_) {
      unreachable_ = why;
      ik_failed_ = out_of_reach;
      failed_p_W_ = p;
      failed_t_hit_s_ = t_hit;
    }
    return;
  }
  if (!arm_.commandTrajectory(stroke, h.t_hit_s)) {
    if (!planned_) unreachable_ = "the arm rejected the hitting configuration";
    return;
  }
  if (planned_) {
    ++replans_;
  } else {
    first_plan_s_ = now;
    for (int i = 0; i < 6; ++i) first_state_[i] = m.x_size() == 6 ? m.x(i) : 0.0;
  }
  // At the first control tick at or after the hit: the velocity reward and the racket's
  // distance from its planned place (from the arm's last two steps, which cover the hit).
  if (eval_timer_ != 0) ctx.cancel(eval_timer_);
  eval_timer_ = ctx.scheduleAt(secondsToNs(nextTick_s(h.t_hit_s)), Phase::kRecord,
                               [this](EngineContext&) {
                                 eval_timer_ = 0;
                                 const arm::ArmState s = arm_.state();
                                 velocity_reward_ = std::exp(-(plan_.qd_hit - s.qd_radps).norm());
                                 const double t = std::max(plan_.t_hit_s, arm_.racketWindowStart_s());
                                 racket_error_m_ = (arm_.racketAt(t).p_W_m - plan_.p_racket_W).norm();
                               });
  planned_ = true;
  unreachable_.clear();
  plan_ = h;
  stroke_ = std::move(stroke);
}

void AnalyticPlayer::onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) {
  ctx.reportMetric("planned", planned_ ? 1.0 : 0.0);
  ctx.reportMetric("unreachable", !planned_ && !unreachable_.empty() ? 1.0 : 0.0);
  ctx.reportMetric("replans", replans_);
  if (planned_) ctx.reportMetric("lead_s", plan_.t_hit_s - first_plan_s_);
  if (racket_error_m_ >= 0.0) {
    ctx.reportMetric("velocity_reward", velocity_reward_);
    ctx.reportMetric("hit_error_m", racket_error_m_);
  }
  if (cfg_.record_demonstration() && planned_) {
    demo_.set_contact(contact_);
    if (contact_) demo_.set_contact_t_s(contact_t_s_);
    demo_.set_planned_hit_t_s(plan_.t_hit_s);
    for (int k = 0; k < 3; ++k) demo_.add_ball_at_hit(plan_.p_ball_W[k]);
    for (int k = 0; k < 3; ++k) demo_.add_ball_at_hit(plan_.v_in_W[k]);
    for (int k = 0; k < 3; ++k) demo_.add_racket_position_m(plan_.p_racket_W[k]);
    for (int k = 0; k < 3; ++k) demo_.add_racket_velocity_mps(plan_.racket.v_W[k]);
    for (int k = 0; k < 3; ++k) demo_.add_racket_normal(plan_.racket.n_W[k]);
    for (int i = 0; i < 7; ++i) demo_.add_q_hit_rad(plan_.q_hit[i]);
    for (int i = 0; i < 7; ++i) demo_.add_qd_hit_rad(plan_.qd_hit[i]);
    for (int i = 0; i < 6; ++i) demo_.add_ball_state_s(first_state_[i]);
    *record.mutable_demonstration() = demo_;
  }
}

void registerPlayerPlugins(PluginRegistry& registry) {
  registry.add(
      "analytic_player",
      "biomimetic player of Mülling et al. 2011: hitting plane, racket law, IK, quintic stages",
      [](const PluginArgs& args) -> std::unique_ptr<Component> {
        proto::AnalyticPlayerConfig c;
        std::string errors;
        google::protobuf::TextFormat::Parser parser;
        if (!parser.ParseFromString(args.spec.config(), &c)) {
          throw std::invalid_argument("plugin " + args.spec.name() +
                                      ": config: expected a text-format AnalyticPlayerConfig");
        }
        arm::ArmInterface* arm =
            args.services ? args.services->find<arm::ArmInterface>("arm") : nullptr;
        if (arm == nullptr) {
          throw std::invalid_argument("plugin " + args.spec.name() +
                                      ": expected an arm in the world (add an `arm {}` section)");
        }
        return std::make_unique<AnalyticPlayer>(args.spec.name(), c, *arm, args.scenario);
      });
}

}  // namespace ttsim::player
