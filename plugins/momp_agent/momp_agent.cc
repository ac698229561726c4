#include "plugins/momp_agent/momp_agent.h"

#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <stdexcept>

#include "engine/sha256.h"
#include "learning.pb.h"
#include "models/arm/arm_params.h"
#include "models/arm/trajectory.h"
#include "plugins/kinematics/wam_kinematics_proto.h"
#include "plugins/learning/agent_state.h"
#include "plugins/player/court.h"
#include "plugins/primitives/serialization.h"

namespace ttsim::momp_agent {

namespace tl = ttsim::learning;
namespace tp = ttsim::primitives;

namespace {

constexpr int kRecordedPrimitives = 8;

std::vector<proto::AugmentedField> fieldsOf(const proto::MompAgentConfig& c) {
  std::vector<proto::AugmentedField> f;
  for (int k = 0; k < c.field_size(); ++k) f.push_back(c.field(k));
  if (f.empty()) f = {proto::AUGMENTED_FIELD_HIT_POSITION, proto::AUGMENTED_FIELD_RACKET_VELOCITY};
  return f;
}

tl::MompConfig mompConfig(const proto::MompAgentConfig& c, tl::MompMode mode) {
  tl::MompConfig m;
  m.mode = mode;
  m.fields = fieldsOf(c);
  std::vector<double> ell;
  for (proto::AugmentedField f : m.fields) {
    switch (f) {
      case proto::AUGMENTED_FIELD_HIT_POSITION: ell.insert(ell.end(), 3, c.length_scale_m()); break;
      case proto::AUGMENTED_FIELD_RACKET_VELOCITY: ell.insert(ell.end(), 3, c.length_scale_mps()); break;
      case proto::AUGMENTED_FIELD_TIME_TO_HIT: ell.push_back(c.length_scale_s()); break;
      case proto::AUGMENTED_FIELD_JOINT_POSITION: ell.insert(ell.end(), 7, c.length_scale_rad()); break;
      case proto::AUGMENTED_FIELD_JOINT_VELOCITY: ell.insert(ell.end(), 7, c.length_scale_rad_s()); break;
      default: throw std::invalid_argument("field: AUGMENTED_FIELD_UNSPECIFIED is not a field");
    }
  }
  m.gating.length_scale = Eigen::Map<const Eigen::VectorXd>(ell.data(), static_cast<Eigen::Index>(ell.size()));
  m.gating.reward_scale = c.reward_scale();
  m.gating.locality_gain = c.locality_gain();
  m.gating.prior_precision = c.prior_precision();
  m.gating.noise_precision = c.noise_precision();
  m.gating.prune_ratio = c.prune_ratio();
  m.gating.prune_decay = c.prune_decay();
  m.gating.prune_min_observations = c.prune_min_observations();
  m.gating.bias_feature = c.bias_feature();
  m.gating.fixed_locality = c.fixed_locality();
  m.gating.exploration = tl::explorationFromProto(c.exploration());
  m.gating.exploration_scale = c.exploration_scale();
  return m;
}

// length_scale_fit: the widths fitted to the spread of the hitting strokes' augmented states
// (gating.h fittedLengthScale), the configured ones where the library does not vary.
void fitLengthScale(const proto::MompAgentConfig& c, const std::vector<tp::PrimitiveParameters>& hits,
                    tl::MompConfig& m, const std::string& who) {
  if (c.length_scale_fit() == 0.0) return;
  if (!(c.length_scale_fit() > 0.0) || !std::isfinite(c.length_scale_fit())) {
    throw std::invalid_argument(who + "length_scale_fit = " + std::to_string(c.length_scale_fit()) +
                                ": expected 0 (off) or a finite factor > 0");
  }
  const int dofs = hits.front().dofs();
  Eigen::MatrixXd centres(static_cast<Eigen::Index>(hits.size()), tl::augmentedSize(m.fields, dofs));
  for (std::size_t i = 0; i < hits.size(); ++i) {
    centres.row(static_cast<Eigen::Index>(i)) =
        tl::augmentedVector(hits[i].augmented_state, m.fields, dofs, hits[i].name).transpose();
  }
  m.gating.length_scale = tl::fittedLengthScale(centres, c.length_scale_fit(), m.gating.length_scale);
}

// x of the current situation, as the library's augmented states are built (momp.h
// augmentedVector): the same fields in the same order.
Eigen::VectorXd situation(const std::vector<proto::AugmentedField>& fields, const player::HitPlan& h,
                          double time_to_hit_s) {
  std::vector<double> x;
  for (proto::AugmentedField f : fields) {
    switch (f) {
      case proto::AUGMENTED_FIELD_HIT_POSITION: x.insert(x.end(), h.p_ball_W.data(), h.p_ball_W.data() + 3); break;
      case proto::AUGMENTED_FIELD_RACKET_VELOCITY: x.insert(x.end(), h.racket.v_W.data(), h.racket.v_W.data() + 3); break;
      case proto::AUGMENTED_FIELD_TIME_TO_HIT: x.push_back(time_to_hit_s); break;
      case proto::AUGMENTED_FIELD_JOINT_POSITION: x.insert(x.end(), h.q_hit.data(), h.q_hit.data() + 7); break;
      case proto::AUGMENTED_FIELD_JOINT_VELOCITY: x.insert(x.end(), h.qd_hit.data(), h.qd_hit.data() + 7); break;
      default: break;
    }
  }
  return Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
}

tl::MompMode parseMode(const std::string& field, const std::string& value) {
  try {
    return tl::parseMompMode(value);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(field + ": " + e.what());
  }
}

std::string fingerprintOf(const StrokeLibrary& lib) {
  Sha256 h;
  for (int s = 0; s < kStages; ++s) {
    for (const auto& p : lib.stage[static_cast<std::size_t>(s)]) {
      h.update(tp::toProto(p).SerializeAsString());
    }
  }
  return Sha256::hex(h.finish());
}

}  // namespace

MompAgent::MompAgent(std::string name, const proto::MompAgentConfig& config,
                     std::vector<tp::PrimitiveParameters> library, std::string library_where,
                     arm::ArmInterface& arm, const proto::Scenario& scenario)
    : Component(std::move(name)),
      cfg_(config),
      arm_(arm),
      library_(groupStrokes(library, static_cast<int>(config.max_strokes()), library_where)),
      planner_(config.planner(), kinematics::kinematicParamsFromProto(arm::wam7wParams()),
               player::courtOf(scenario, config.planner()), player::qdMaxOf(arm::wam7wParams()),
               player::restOf(arm::wam7wParams())),
      rest_(player::restOf(arm::wam7wParams())),
      qd_max_(player::qdMaxOf(arm::wam7wParams())),
      table_(arm::wam7wParams(), scenario.world(), config.planner().table_clearance_margin_m()),
      clearance_m_(table_.clearance_m()) {
  const std::string who = "plugin " + this->name() + ": config: ";
  const tl::MompMode mode = parseMode(who + "mode", cfg_.mode());
  for (const auto& pm : cfg_.phase_mode()) parseMode(who + "phase_mode[" + pm.phase() + "]", pm.mode());
  if (!(cfg_.finish_delay_s() >= 0.0 && cfg_.finish_delay_s() < 1.0)) {
    throw std::invalid_argument(who + "finish_delay_s = " + std::to_string(cfg_.finish_delay_s()) +
                                ": expected a time in [0, 1) s after the hit");
  }
  if (!(cfg_.finish_deceleration() > 0.0 && cfg_.finish_deceleration() <= 1.0)) {
    throw std::invalid_argument(who + "finish_deceleration = " +
                                std::to_string(cfg_.finish_deceleration()) +
                                ": expected a fraction of the acceleration limits in (0, 1]");
  }
  if (!std::isfinite(cfg_.refusal_reward())) {
    throw std::invalid_argument(who + "refusal_reward = " + std::to_string(cfg_.refusal_reward()) +
                                ": expected a finite reward");
  }
  for (int i = 0; i < library_.size(); ++i) {
    const std::string& src = library_.source[static_cast<std::size_t>(i)];
    const auto at = src.rfind(" trial=");
    if (at != std::string::npos) {
      demo_trial_[static_cast<std::uint32_t>(std::stoul(src.substr(at + 7)))] = i;
    }
  }
  if (cfg_.has_single() && cfg_.single().replay_own()) {
    if (demo_trial_.empty()) {
      throw std::invalid_argument(who + "single.replay_own: the library's strokes name no "
                                  "demonstration trial (provenance \"... trial=N\")");
    }
  } else if (cfg_.has_single()) {
    const auto& s = cfg_.single();
    if (s.primitives() < 1 || static_cast<int>(s.primitives()) > library_.size()) {
      throw std::invalid_argument(who + "single.primitives = " + std::to_string(s.primitives()) +
                                  ": expected 1 ... " + std::to_string(library_.size()) +
                                  " (the library's strokes)");
    }
    if (s.trials_each() < 1) {
      throw std::invalid_argument(who + "single.trials_each = 0: expected >= 1");
    }
  }
  if (cfg_.exploration_scale() < 0.0 || !std::isfinite(cfg_.exploration_scale())) {
    throw std::invalid_argument(who + "exploration_scale = " +
                                std::to_string(cfg_.exploration_scale()) +
                                ": expected a finite value >= 0");
  }
  tl::MompConfig momp_config;
  try {
    momp_config = mompConfig(cfg_, mode);
    fitLengthScale(cfg_, library_.stage[kHit], momp_config, who);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    throw std::invalid_argument(what.rfind(who, 0) == 0 ? what : library_where + ": " + what);
  }
  for (int s = 0; s < kStages; ++s) {
    try {
      stage_[static_cast<std::size_t>(s)] = std::make_unique<tl::MompPolicy>(
          library_.stage[static_cast<std::size_t>(s)], momp_config);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(library_where + ": " + stageName(s) + " primitives: " + e.what());
    }
  }
  fingerprint_ = fingerprintOf(library_);
  if (cfg_.has_single() && !cfg_.single().replay_own()) {
    single_success_.assign(cfg_.single().primitives(), 0);
    single_count_.assign(cfg_.single().primitives(), 0);
  }
  const auto& kp = planner_.kinematics().params();
  q_min_ = kp.q_min_rad;
  q_max_ = kp.q_max_rad;
  rate_hz_ = static_cast<std::int64_t>(arm::wam7wParams().control_rate_hz());
  period_s_ = 1.0 / static_cast<double>(rate_hz_);
  if (cfg_.has_crkr()) {
    // CrKR as the supervisory level: its config checked as the crkr_player's (the same
    // fields, the same expectations), named as this plugin's.
    try {
      crkr_cfg_ = crkr_agent::validatedConfig(cfg_.crkr());
    } catch (const std::invalid_argument& e) {
      std::string what = e.what();
      const std::string theirs = "crkr_player config: ";
      if (what.rfind(theirs, 0) == 0) what = what.substr(theirs.size());
      throw std::invalid_argument(who + "crkr." + what);
    }
    if (crkr_cfg_.prior_teacher_plan()) {
      throw std::invalid_argument(who + "crkr.prior_teacher_plan = true: expected false (with "
                                  "MoMP the planner's δ are the demonstrations, not a prior)");
    }
    // The demonstrations come first (after the single evaluation, if any): CrKR is rebuilt
    // from them when the first other trial starts.
    bool found = false;
    std::string phases, before;
    for (const auto& ph : scenario.study().phase()) {
      if (!found && ph.name() == crkr_cfg_.demonstration_phase()) found = true;
      if (!found && before.empty() && !(cfg_.has_single() && ph.name() == cfg_.single().phase())) {
        before = ph.name();
      }
      phases += (phases.empty() ? "" : ", ") + ("'" + ph.name() + "'");
    }
    if (found && !before.empty()) {
      throw std::invalid_argument(who + "crkr.demonstration_phase = '" +
                                  crkr_cfg_.demonstration_phase() +
                                  "': expected a phase before every other one (CrKR's initial "
                                  "policy), but phase '" + before + "' comes first");
    }
    if (!found) {
      throw std::invalid_argument(who + "crkr.demonstration_phase = '" +
                                  crkr_cfg_.demonstration_phase() +
                                  "': expected the name of a study phase (the planner's "
                                  "demonstrations are CrKR's initial policy); the study has " +
                                  (phases.empty() ? std::string("none") : phases));
    }
    crkr_ = std::make_unique<crkr_agent::CrkrSupervisor>(crkr_agent::crkrModelConfig(
        crkr_cfg_, Eigen::VectorXd::Zero(crkr_agent::kDeltaDim), Eigen::MatrixXd()));
    flight_.g_mps2 = cfg_.planner().gravity_mps2();
    flight_.drag_k_per_m = cfg_.planner().drag_k_per_m();
    net_y_m_ = planner_.court().net_y_m;
    crkr_delta_ = Eigen::VectorXd::Zero(crkr_agent::kDeltaDim);
  }
}

MompAgent::~MompAgent() = default;

int MompAgent::singleIndex(std::uint64_t j) const {
  // Stroke j of the evaluation: evenly spread over the library (the middle of its j-th share).
  return static_cast<int>((2 * j + 1) * static_cast<std::uint64_t>(library_.size()) /
                          (2 * cfg_.single().primitives()));
}

double MompAgent::nextTick_s(double t_s) const {
  return player::nextControlTick_s(t_s, rate_hz_);
}

double MompAgent::tableDistance(const Vector7d& q) const {
  return table_.distance_m(q);
}

learning::MompMode MompAgent::phaseMode(const std::string& phase) const {
  for (const auto& pm : cfg_.phase_mode()) {
    if (pm.phase() == phase) return tl::parseMompMode(pm.mode());
  }
  return tl::parseMompMode(cfg_.mode());
}

bool MompAgent::check(const SampledTrajectory& s, double t_hit_s, double from_s,
                      std::string* why, double* at_s) const {
  const auto when = [t_hit_s](double t) {
    return " at " + std::to_string(t - t_hit_s) + " s from the hit";
  };
  const double vmax = cfg_.planner().velocity_margin();
  const auto& samples = s.samples();
  double next_table_t = -1e300;
  for (const auto& k : samples) {
    if (k.t_s < from_s) continue;
    for (int i = 0; i < 7; ++i) {
      if (k.q[i] < q_min_[i] || k.q[i] > q_max_[i]) {
        if (at_s != nullptr) *at_s = k.t_s;
        *why = "stroke leaves the limits of joint " + std::to_string(i + 1) + " (" +
               std::to_string(k.q[i]) + " rad)" + when(k.t_s);
        return false;
      }
      if (std::abs(k.qd[i]) > vmax * qd_max_[i]) {
        if (at_s != nullptr) *at_s = k.t_s;
        *why = "stroke exceeds the velocity limit of joint " + std::to_string(i + 1) + " (" +
               std::to_string(k.qd[i]) + " rad/s)" + when(k.t_s);
        return false;
      }
    }
    if (k.t_s >= next_table_t) {  // every 10 ms, as the analytic player
      next_table_t = k.t_s + 0.01 - 1e-9;
      const double d = tableDistance(k.q);
      if (d < clearance_m_) {
        if (at_s != nullptr) *at_s = k.t_s;
        *why = "stroke brings a link within " + std::to_string(d) + " m of the table" + when(k.t_s);
        return false;
      }
    }
  }
  return true;
}

std::shared_ptr<const SampledTrajectory> MompAgent::checked(
    std::shared_ptr<const SampledTrajectory> traj, double t_hit_s, double from_s,
    std::string* why) {
  double at = 0.0;
  if (check(*traj, t_hit_s, from_s, why, &at)) return traj;
  if (!cfg_.finish_at_rest() || at <= t_hit_s) return nullptr;
  // The paper's robot stops a movement that comes too close to the table (§3.1); after the hit
  // that costs nothing, so the stroke is not refused for it: it follows its follow-through for
  // finish_delay_s past the hit (the racket keeps its hitting velocity through the contact),
  // then brakes to a stop, every joint at a constant deceleration within finish_deceleration of
  // its limit and all stopping together, and holds there (the trial ends with the ball's flight;
  // the next stroke starts from wherever the arm is).
  const double cut_s = t_hit_s + cfg_.finish_delay_s();
  if (at <= cut_s) return nullptr;
  const auto& in = traj->samples();
  std::vector<SampledTrajectory::Sample> out;
  for (const auto& k : in) {
    if (k.t_s > cut_s) break;
    out.push_back(k);
  }
  if (out.size() < 2) return nullptr;
  const SampledTrajectory::Sample from = out.back();
  double tb = period_s_;
  for (int i = 0; i < 7; ++i) {
    const double a = cfg_.finish_deceleration() * arm::wam7wParams().joint(i).acceleration_max_radps2();
    tb = std::max(tb, std::abs(from.qd[i]) / a);
  }
  for (double t = from.t_s + period_s_;; t += period_s_) {
    const double tau = std::min(t - from.t_s, tb);
    SampledTrajectory::Sample k{from.t_s + tau, {}, {}, {}};
    k.q = from.q + from.qd * (tau - tau * tau / (2.0 * tb));
    k.qd = from.qd * (1.0 - tau / tb);
    k.qdd = tau < tb ? Vector7d(-from.qd / tb) : Vector7d::Zero();
    out.push_back(k);
    if (tau >= tb) break;
  }
  auto finished = std::make_shared<const SampledTrajectory>(std::move(out));
  const std::string first = *why;
  if (!check(*finished, t_hit_s, from_s, why)) {
    *why = first + "; braking after the hit instead: " + *why;
    return nullptr;
  }
  ++finishes_;
  return finished;
}

void MompAgent::declare(Wiring& wiring) {
  wiring.subscribe<proto::BallEstimateMsg>(
      cfg_.planner().estimate_topic(), 0,
      std::function<void(EngineContext&, const proto::BallEstimateMsg&)>(
          [this](EngineContext& ctx, const proto::BallEstimateMsg& m) { onEstimate(ctx, m, false); }));
}

void MompAgent::onTrialStart(EngineContext& ctx) {
  single_ = cfg_.has_single() && ctx.studyPhase() == cfg_.single().phase();
  single_index_ = single_slot_ = -1;
  if (single_ && cfg_.single().replay_own()) {
    const auto it = demo_trial_.find(ctx.trial());
    single_index_ = it == demo_trial_.end() ? -1 : it->second;
    single_slot_ = -1;
    ++single_trials_;
  } else if (single_) {
    const auto& s = cfg_.single();
    const std::uint64_t j = (single_trials_ / s.trials_each()) % s.primitives();
    single_slot_ = static_cast<int>(j);
    single_index_ = singleIndex(j);
    ++single_trials_;
  } else {
    stage_[kHit]->setMode(phaseMode(ctx.studyPhase()));
  }
  if (crkr_) {
    // The demonstrations end where another phase starts: CrKR is rebuilt once with their mean
    // δ as δ₀ (the initial policy; without any, δ₀ stays 0). The single evaluation keeps the
    // planner and changes nothing.
    crkr_demo_ = ctx.studyPhase() == crkr_cfg_.demonstration_phase();
    crkr_trial_ = !crkr_demo_ && !single_;
    if (crkr_trial_ && !crkr_prior_rebuilt_) {
      crkr_prior_rebuilt_ = true;
      if (crkr_->crkr().size() > 0) {
        crkr_ = std::make_unique<crkr_agent::CrkrSupervisor>(std::move(
            *crkr_agent::withDemonstrationPrior(crkr_cfg_, crkr_->crkr(), planner_.kinematics())));
      }
    }
    crkr_decided_ = crkr_evaluated_ = false;
    crkr_s_.setZero();
    crkr_delta_.setZero();
    crkr_t_net_s_ = crkr_variance_ = crkr_distance_m_ = 0.0;
    ball_p_.setZero();
    ball_v_.setZero();
    ball_t_s_ = 0.0;
    crkr_timer_ = 0;
  }
  stroke_.reset();
  trajectory_.reset();
  plan_ = player::HitPlan{};
  executed_ = selected_ = false;
  refused_.clear();
  last_refusal_.clear();
  attempts_ = refusal_updates_ = finishes_ = 0;
  replans_ = 0;
  last_replan_s_ = 0.0;
  await_timer_ = 0;
  rec_.Clear();
}

void MompAgent::onEstimate(EngineContext& ctx, const proto::BallEstimateMsg& m, bool awaited) {
  const auto& pc = cfg_.planner();
  if (!m.valid() || !m.hit_valid() || m.hit_size() != 6) return;
  const double now = ctx.nowSeconds();
  const double t_hit = m.hit_t_s();
  const Eigen::Vector3d p(m.hit(0), m.hit(1), m.hit(2)), v(m.hit(3), m.hit(4), m.hit(5));
  if (!awaited && t_hit - now > pc.plan_horizon_s()) {
    if (await_timer_ != 0) ctx.cancel(await_timer_);
    await_timer_ = ctx.scheduleAt(secondsToNs(t_hit - pc.plan_horizon_s()), Phase::kDecide,
                                  [this, m](EngineContext& c) {
                                    await_timer_ = 0;
                                    onEstimate(c, m, true);
                                  });
    return;
  }
  const double t0 = nextTick_s(now);
  if (crkr_ && !crkr_evaluated_ && !(executed_ && now >= plan_.t_hit_s)) {
    // The ball the racket must meet: the latest prediction before the hit.
    ball_p_ = p;
    ball_v_ = v;
    ball_t_s_ = t_hit;
  }
  if (crkr_ && !crkr_decided_ && (crkr_demo_ || crkr_trial_)) {
    // s: the ball where it crosses the net plane, from the estimate of the first plan.
    if (m.x_size() != 6 ||
        !crkr_agent::crossPlaneY(flight_, {m.x(0), m.x(1), m.x(2)}, {m.x(3), m.x(4), m.x(5)},
                                 m.t_s(), net_y_m_, crkr_s_, crkr_t_net_s_)) {
      if (crkr_trial_) return;  // no δ without s; a demonstration can still be played
    } else {
      crkr_decided_ = true;
      if (crkr_trial_) {
        // δ once per ball: a draw where CrKR learns (Algorithm 1), else its greedy mean.
        crkr_variance_ = ctx.learning() || cfg_.crkr_draw_without_learning()
                             ? crkr_->propose(crkr_s_, ctx.rng("crkr"), crkr_delta_)
                             : crkr_->greedy(crkr_s_, crkr_delta_);
      }
    }
  }
  if (executed_) {
    // CrKR's δ is chosen once per ball (from s): nothing to re-plan.
    if (crkr_trial_) return;
    // Re-plan: the same mixture towards the new meta-parameters, from the next tick on.
    if (!cfg_.replan() || t_hit - now < pc.replan_cutoff_s()) return;
    if (now - last_replan_s_ < cfg_.replan_interval_s()) return;
    if ((p - plan_.p_ball_W).norm() < pc.replan_tolerance_m() &&
        std::abs(t_hit - plan_.t_hit_s) < pc.replan_tolerance_s()) {
      return;
    }
    // The committed stroke's flight time, as the analytic player re-plans.
    std::vector<player::HitPlan> aims = planner_.aimAll(t_hit, p, v);
    if (aims.empty()) return;
    player::HitPlanner::keepFlightTime(aims, plan_.flight_time_s);
    player::HitPlan h = aims.front();
    planner_.reach(h, plan_.q_hit);
    if (!h.ok) return;
    MixedStroke next = *stroke_;
    if (!next.changeGoal(t0, {h.t_hit_s, h.q_hit, h.qd_hit})) return;
    std::shared_ptr<const SampledTrajectory> traj;
    try {
      traj = next.rollOut();
    } catch (const std::runtime_error&) {
      return;
    }
    std::string why;
    traj = checked(std::move(traj), h.t_hit_s, t0, &why);
    if (!traj || !arm_.commandTrajectory(traj, h.t_hit_s)) return;
    stroke_ = std::move(next);
    trajectory_ = std::move(traj);
    plan_ = h;
    ++replans_;
    last_replan_s_ = now;
    if (crkr_demo_) scheduleCrkrEvaluation(ctx);
    return;
  }
  // First plan (or a retry after a refusal): the supervisory level's meta-parameters — the
  // analytic planner's, or CrKR's δ with the racket's state at the hit for the gate.
  const player::HitPlanner::Clearance clearance = [this](const Vector7d& q) {
    return tableDistance(q);
  };
  // The aims to try, slowest racket first: CrKR's one, or every flight time's (solved once)
  // up to planner.flight_time_fallbacks after the first. reached[k] is aim k with its
  // hitting posture from the rest seed (HitPlanner::reach), solved when first needed.
  std::vector<player::HitPlan> aims;
  std::vector<std::optional<player::HitPlan>> reached;
  const auto reachedAim = [&](std::size_t k) -> const player::HitPlan& {
    if (!reached[k]) {
      player::HitPlan& a = reached[k].emplace(aims[k]);
      if (a.reason.empty()) planner_.reach(a, rest_, clearance, clearance_m_ + 0.03);
    }
    return *reached[k];
  };
  std::size_t first = 0;  // the first reachable aim: the gate's situation is read from it
  Eigen::VectorXd x;
  if (crkr_trial_) {
    player::HitPlan h = crkrPlan();
    if (h.t_hit_s <= t0 + period_s_) {
      refuse("CrKR's hitting time is in the past (" + std::to_string(h.t_hit_s - t0) +
             " s from the next tick)");
      return;
    }
    player::HitPlan racket = h;
    racket.p_ball_W = h.p_racket_W;
    x = situation(stage_[kHit]->config().fields, racket, h.t_hit_s - t0);
    aims.push_back(h);
    reached.emplace_back(std::move(h));
  } else {
    // aimAll() then reach(), so that the mixture's own IK seed below reaches the same aim.
    aims = planner_.aimAll(t_hit, p, v);
    if (aims.empty()) aims.push_back(player::HitPlanner::noReturnFlight(t_hit, p, v));
    aims.resize(std::min<std::size_t>(aims.size(), 1 + std::size_t{pc.flight_time_fallbacks()}));
    reached.resize(aims.size());
    while (first < aims.size() && !reachedAim(first).ok) ++first;
    if (first == aims.size()) {
      if (!selected_) refuse(reached[0]->reason);
      return;
    }
    x = situation(stage_[kHit]->config().fields, *reached[first], reached[first]->t_hit_s - t0);
  }
  if (single_ && single_index_ < 0) {
    refuse("no stroke was demonstrated on this ball (single.replay_own)");
    return;
  }
  tl::MompPolicy& gate = *stage_[kHit];
  const bool learn_refusals =
      !single_ && ctx.learning() && gate.mode() != tl::MompMode::kUntrained;
  for (;;) {
    Eigen::VectorXd c;
    if (single_) {
      c = Eigen::VectorXd::Zero(library_.size());
      c(single_index_) = 1.0;
    } else {
      // Exploration (if configured) only where the gate learns; the "gate" stream is this
      // trial's, so the draws do not depend on --threads.
      const bool explore =
          learn_refusals && cfg_.exploration() != proto::GATING_EXPLORATION_NONE;
      c = gate.select(x, explore ? &ctx.rng("gate") : nullptr);
    }
    selected_ = true;
    // The hitting posture: the IK seeded at the mixture's demonstrated hitting posture
    // Σ c_i h_i (ik_seed MIXTURE), so that the stroke stays near the convex combination of its
    // demonstrations; the rest seed's solution if that one does not converge.
    const bool mixture_seed = !crkr_trial_ && cfg_.ik_seed() == proto::MompAgentConfig::MIXTURE;
    Vector7d seed = Vector7d::Zero();
    if (mixture_seed) {
      for (int i = 0; i < library_.size(); ++i) {
        if (c(i) > 0.0) seed += c(i) * Vector7d(library_.stage[kHit][static_cast<std::size_t>(i)].goal_position);
      }
    }
    // The mixture's stroke to the first reachable aim; if the stroke is refused (a link near
    // the table, a limit on the way), the same mixture to the next flight times' aims, as the
    // analytic player falls back. The gate chose c for the first aim's situation.
    bool played = false;
    for (std::size_t k = first; k < aims.size() && !played; ++k) {
      if (!reachedAim(k).ok) continue;
      player::HitPlan hm = *reached[k];
      if (mixture_seed) {
        player::HitPlan hs = aims[k];
        planner_.reach(hs, seed, clearance, clearance_m_ + 0.03);
        if (hs.ok) hm = hs;
      }
      plan_ = hm;
      played = tryStroke(hm, c, t0);
    }
    if (played) break;
    // Refused: learn it now as the miss it would be and choose again (refusal_updates).
    if (!learn_refusals || refusal_updates_ >= static_cast<int>(cfg_.refusal_updates())) return;
    learnNow(cfg_.refusal_reward());
    ++refusal_updates_;
  }
  executed_ = true;
  last_replan_s_ = now;
  refused_.clear();
  if (crkr_trial_ || crkr_demo_) scheduleCrkrEvaluation(ctx);
}

player::HitPlan MompAgent::crkrPlan() const {
  // δ = (q_hit, q̇_hit, hit time after the net crossing); the racket's centre and velocity at
  // the hit by forward kinematics, the ball where the latest prediction puts it then.
  player::HitPlan h;
  h.ok = true;
  h.q_hit = crkr_delta_.head<7>();
  h.qd_hit = crkr_delta_.segment<7>(7);
  h.t_hit_s = crkr_t_net_s_ + crkr_delta_[14];
  Eigen::Isometry3d X_WR;
  kinematics::Matrix67d J_W;
  planner_.kinematics().racketJacobian(h.q_hit, X_WR, J_W);
  h.p_racket_W = X_WR.translation();
  h.racket.n_W = X_WR.linear().col(2);
  h.racket.v_W = J_W.topRows<3>() * h.qd_hit;
  h.p_ball_W = ballAt(h.t_hit_s);
  return h;
}

Eigen::Vector3d MompAgent::ballAt(double t_s) const {
  Eigen::Vector3d p = ball_p_, v = ball_v_;
  crkr_agent::flyBy(flight_, p, v, t_s - ball_t_s_);
  return p;
}

void MompAgent::scheduleCrkrEvaluation(EngineContext& ctx) {
  if (crkr_timer_ != 0) ctx.cancel(crkr_timer_);
  const double t_hit = plan_.t_hit_s;
  crkr_timer_ = ctx.scheduleAt(secondsToNs(nextTick_s(t_hit)), Phase::kRecord,
                               [this, t_hit](EngineContext&) {
                                 crkr_timer_ = 0;
                                 const double t = std::max(t_hit, arm_.racketWindowStart_s());
                                 crkr_distance_m_ = (arm_.racketAt(t).p_W_m - ballAt(t_hit)).norm();
                                 crkr_evaluated_ = true;
                               });
}

void MompAgent::finishCrkrTrial(EngineContext& ctx) {
  // A demonstration is a sample only if it was played; CrKR's own δ always is (a refused
  // stroke is charged refused_distance_m).
  if (crkr_decided_ && (!crkr_demo_ || executed_)) {
    if (crkr_demo_) {
      // The demonstration's δ: its last plan (re-plans move it with the prediction).
      crkr_delta_.head<7>() = plan_.q_hit;
      crkr_delta_.segment<7>(7) = plan_.qd_hit;
      crkr_delta_[14] = plan_.t_hit_s - crkr_t_net_s_;
    }
    if (!crkr_evaluated_) {
      // Refused (charged refused_distance_m), or the trial ended before the hitting time.
      const double t_hit = crkr_t_net_s_ + crkr_delta_[14];
      crkr_distance_m_ =
          executed_ ? (planner_.kinematics().racketPose(crkr_delta_.head<7>()).translation() -
                       ballAt(t_hit))
                          .norm()
                    : crkr_cfg_.refused_distance_m();
    }
    const double cost = crkr_agent::trialCost(crkr_cfg_, crkr_distance_m_);
    // Demonstrations are the initial policy whether or not their phase learns; CrKR's own
    // draws are learned in learning phases only.
    if (crkr_demo_) {
      crkr_->addDemonstration(crkr_s_, crkr_delta_, cost);
    } else if (crkr_->pending()) {
      if (ctx.learning()) {
        crkr_->report(cost);
      } else {
        crkr_->discard();
      }
    }
    for (int i = 0; i < crkr_agent::kStateDim; ++i) rec_.add_crkr_state(crkr_s_[i]);
    for (int i = 0; i < crkr_agent::kDeltaDim; ++i) rec_.add_crkr_delta(crkr_delta_[i]);
    rec_.set_crkr_cost(cost);
    rec_.set_crkr_variance(crkr_variance_);
    rec_.set_ball_racket_distance_m(crkr_distance_m_);
    ctx.reportMetric("crkr_cost", cost);
    ctx.reportMetric("crkr_distance_m", crkr_distance_m_);
    ctx.reportMetric("crkr_variance", crkr_variance_);
  }
  crkr_->discard();
  ctx.reportMetric("crkr_samples", crkr_->crkr().size());
}

bool MompAgent::tryStroke(const player::HitPlan& h, const Eigen::VectorXd& c, double t0) {
  const arm::ArmState s = arm_.state();
  std::array<const tl::MompPolicy*, kStages> policies{};
  for (int k = 0; k < kStages; ++k) policies[static_cast<std::size_t>(k)] = stage_[static_cast<std::size_t>(k)].get();
  std::string why;
  const double margin = cfg_.planner().limit_margin_rad();
  try {
    MixedStroke stroke(policies, library_, c, t0, s.q_rad, s.qd_radps, Vector7d::Zero(),
                       {h.t_hit_s, h.q_hit, h.qd_hit}, rest_,
                       q_min_ + Vector7d::Constant(margin), q_max_ - Vector7d::Constant(margin),
                       period_s_);
    auto traj = checked(stroke.rollOut(), h.t_hit_s, t0, &why);
    if (!traj) {
      refuse(why);
      return false;
    }
    if (!arm_.commandTrajectory(traj, h.t_hit_s)) {
      refuse("the arm rejected the hitting configuration");
      return false;
    }
    stroke_.emplace(std::move(stroke));
    trajectory_ = std::move(traj);
  } catch (const std::exception& e) {
    refuse(e.what());
    return false;
  }
  return true;
}

void MompAgent::learnNow(double reward) {
  tl::MompPolicy& gate = *stage_[kHit];
  const std::vector<bool> before = gate.gating().prunedFlags();
  gate.learn(reward);
  const std::vector<bool>& after = gate.gating().prunedFlags();
  for (int i = 0; i < gate.size(); ++i) {
    if (after[static_cast<std::size_t>(i)] && !before[static_cast<std::size_t>(i)]) {
      rec_.add_pruned_now(static_cast<unsigned>(i));
    }
  }
}

void MompAgent::onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) {
  tl::MompPolicy& gate = *stage_[kHit];
  const int L = library_.size();
  rec_.set_mode(single_ ? "single" : tl::mompModeName(gate.mode()));
  rec_.set_library_size(static_cast<unsigned>(L));
  rec_.set_executed(executed_);
  if (!executed_ && !refused_.empty()) {
    rec_.set_refused(attempts_ > 1 ? refused_ + " (first of " + std::to_string(attempts_) +
                                         " attempts; the last: " + last_refusal_ + ")"
                                   : refused_);
  }
  double pruned_total = 0.0;
  if (selected_) {
    for (int k = 0; k < 3; ++k) rec_.add_hit_position_m(plan_.p_ball_W[k]);
    for (int k = 0; k < 3; ++k) rec_.add_hit_velocity_mps(plan_.v_in_W[k]);
    rec_.set_hit_t_s(plan_.t_hit_s);
    Eigen::VectorXd c;
    if (single_) {
      c = Eigen::VectorXd::Zero(L);
      c(single_index_) = 1.0;
    } else {
      c = gate.lastCoefficients();
    }
    std::vector<int> order(static_cast<std::size_t>(L));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return c(a) > c(b); });
    int mixed = 0;
    for (int i = 0; i < L; ++i) mixed += c(i) > gate.config().min_coefficient ? 1 : 0;
    for (int k = 0; k < std::min(kRecordedPrimitives, mixed); ++k) {
      rec_.add_primitive(static_cast<unsigned>(order[static_cast<std::size_t>(k)]));
      rec_.add_coefficient(c(order[static_cast<std::size_t>(k)]));
    }
    rec_.set_mixed(static_cast<unsigned>(mixed));
    rec_.set_effective_mixed(1.0 / c.squaredNorm());
    rec_.set_dominant(static_cast<unsigned>(order.front()));
    // The last selection, unless it was a refusal the gate has already learned from.
    const bool learn = !single_ && ctx.learning() && gate.mode() != tl::MompMode::kUntrained &&
                       gate.pending();
    if (learn) {
      learnNow(record.reward());
      rec_.set_reward(record.reward());
    }
    rec_.set_learned(learn || refusal_updates_ > 0);
    if (refusal_updates_ > 0) rec_.set_refusal_updates(static_cast<unsigned>(refusal_updates_));
    ctx.reportMetric("primitive", static_cast<double>(order.front()));
    ctx.reportMetric("mixed", static_cast<double>(mixed));
    ctx.reportMetric("effective_mixed", 1.0 / c.squaredNorm());
  }
  const int active = gate.gating().activeCount();
  pruned_total = static_cast<double>(L - active);
  if (single_slot_ >= 0) {
    ++single_count_[static_cast<std::size_t>(single_slot_)];
    if (record.success()) ++single_success_[static_cast<std::size_t>(single_slot_)];
  }
  if (!single_success_.empty()) {
    // The single-primitive figures so far: min / max success over the strokes evaluated, and
    // the mean single success of those the gate has since pruned (P5, §3.3.1).
    double lo = 2.0, hi = -1.0, pruned_sum = 0.0;
    int pruned_n = 0;
    for (std::size_t j = 0; j < single_count_.size(); ++j) {
      if (single_count_[j] == 0) continue;
      const double rate = static_cast<double>(single_success_[j]) / single_count_[j];
      lo = std::min(lo, rate);
      hi = std::max(hi, rate);
      if (gate.gating().pruned(singleIndex(j))) {
        pruned_sum += rate;
        ++pruned_n;
      }
    }
    if (hi >= 0.0) {
      ctx.reportMetric("single_success_min", lo);
      ctx.reportMetric("single_success_max", hi);
    }
    if (pruned_n > 0) ctx.reportMetric("pruned_single_success", pruned_sum / pruned_n);
  }
  ctx.reportMetric("pruned_fraction", pruned_total / L);
  rec_.set_active_primitives(static_cast<unsigned>(active));
  ctx.reportMetric("executed", executed_ ? 1.0 : 0.0);
  ctx.reportMetric("refused", !executed_ && selected_ ? 1.0 : 0.0);
  ctx.reportMetric("replans", replans_);
  ctx.reportMetric("refusal_updates", refusal_updates_);
  ctx.reportMetric("finished_at_rest", finishes_ > 0 ? 1.0 : 0.0);
  ctx.reportMetric("active", active);
  ctx.reportMetric("pruned", pruned_total);
  if (crkr_) finishCrkrTrial(ctx);
  *record.mutable_agent() = rec_;
}

std::string MompAgent::saveState() const {
  proto::LearningAgentState st;
  proto::MompState* m = st.mutable_momp();
  *m = tl::toProto(*stage_[kHit]);
  m->clear_library();  // re-read from the library file; the fingerprint ties them together
  st.set_momp_library_sha256(fingerprint_);
  st.set_single_trials(single_trials_);
  for (std::uint32_t v : single_success_) st.add_single_success(v);
  for (std::uint32_t v : single_count_) st.add_single_count(v);
  if (crkr_) {
    *st.mutable_crkr() = crkr_->state();
    st.set_crkr_prior_rebuilt(crkr_prior_rebuilt_);
  }
  return tl::serialize(st);
}

void MompAgent::loadState(const std::string& bytes) {
  proto::LearningAgentState st;
  tl::parse(bytes, st, "momp agent " + name() + " state");
  if (st.momp_library_sha256() != fingerprint_) {
    throw std::runtime_error("momp agent " + name() +
                             " state: it was saved with another movement library");
  }
  tl::GatingNetwork gating = tl::gatingFromProto(st.momp().gating());
  tl::MompConfig c = stage_[kHit]->config();
  stage_[kHit] = std::make_unique<tl::MompPolicy>(library_.stage[kHit], c, std::move(gating),
                                                  st.momp().movements(), st.momp().updates());
  single_trials_ = st.single_trials();
  if (static_cast<std::size_t>(st.single_success_size()) != single_success_.size() ||
      st.single_count_size() != st.single_success_size()) {
    throw std::runtime_error("momp agent " + name() +
                             " state: its single-primitive evaluation has another size");
  }
  single_success_.assign(st.single_success().begin(), st.single_success().end());
  single_count_.assign(st.single_count().begin(), st.single_count().end());
  if (crkr_) {
    if (!st.has_crkr()) {
      throw std::runtime_error("momp agent " + name() +
                               " state: it was saved without CrKR as the supervisory level");
    }
    crkr_->restore(st.crkr());
    crkr_prior_rebuilt_ = st.crkr_prior_rebuilt();
  }
}

void registerMompAgentPlugin(PluginRegistry& registry) {
  registry.add(
      "momp_player",
      "MoMP agent (IJRR 2013 §2.1, §3.3): gated mixture of a movement library's strokes, "
      "meta-parameters from the hitting plane and IK, online gating updates and pruning",
      [](const PluginArgs& args) -> std::unique_ptr<Component> {
        const std::string who = "plugin " + args.spec.name();
        proto::MompAgentConfig c;
        google::protobuf::TextFormat::Parser parser;
        if (!parser.ParseFromString(args.spec.config(), &c)) {
          throw std::invalid_argument(who + ": config: expected a text-format MompAgentConfig");
        }
        if (c.library().empty()) {
          throw std::invalid_argument(who + ": config: library: expected the path of a movement "
                                      "library (`ttsim library RUN_DIR --out LIB.pb`)");
        }
        arm::ArmInterface* arm =
            args.services ? args.services->find<arm::ArmInterface>("arm") : nullptr;
        if (arm == nullptr) {
          throw std::invalid_argument(who + ": expected an arm in the world (add an `arm {}` section)");
        }
        std::filesystem::path path(c.library());
        if (path.is_relative() && !args.scenario_dir.empty()) path = args.scenario_dir / path;
        proto::DmpLibrary lib;
        try {
          lib = tp::readLibrary(path.string());
        } catch (const std::exception& e) {
          throw std::invalid_argument(who + ": config: library \"" + c.library() + "\": " + e.what());
        }
        return std::make_unique<MompAgent>(args.spec.name(), c, tp::fromProto(lib),
                                           who + ": library " + path.string(), *arm, args.scenario);
      });
}

}  // namespace ttsim::momp_agent
