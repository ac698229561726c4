#include "plugins/crkr_agent/crkr_agent.h"

#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "learning.pb.h"
#include "models/arm/arm_params.h"
#include "plugins/kinematics/wam_kinematics_proto.h"
#include "plugins/learning/agent_state.h"
#include "plugins/player/court.h"
#include "plugins/player/stroke_finish.h"

namespace ttsim::crkr_agent {
namespace {

[[noreturn]] void bad(const std::string& field, double value, const std::string& expected) {
  std::ostringstream o;
  o << "crkr_player config: " << field << " = " << value << ": expected " << expected;
  throw std::invalid_argument(o.str());
}

void positive(const std::string& field, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) bad(field, value, "a finite value > 0");
}

void accel(const player::FlightModel& m, const Eigen::Vector3d& v, Eigen::Vector3d& a) {
  a = -m.drag_k_per_m * v.norm() * v;
  a.z() -= m.g_mps2;
}

}  // namespace

double trialCost(const proto::CrkrAgentConfig& c, double distance_m) {
  const double u = std::max(distance_m, c.cost_floor_m()) / c.cost_distance_m();
  if (c.cost_form() == proto::CrkrAgentConfig::INVERSE_GAUSSIAN_REWARD)
    return std::exp(std::min(0.5 * u * u, 300.0));
  return u * u;
}

void flyBy(const player::FlightModel& model, Eigen::Vector3d& p, Eigen::Vector3d& v, double dt_s) {
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(dt_s) / model.step_s)));
  const double h = dt_s / n;
  Eigen::Vector3d a1, a2, a3, a4;
  for (int i = 0; i < n; ++i) {
    accel(model, v, a1);
    const Eigen::Vector3d v2 = v + 0.5 * h * a1;
    accel(model, v2, a2);
    const Eigen::Vector3d v3 = v + 0.5 * h * a2;
    accel(model, v3, a3);
    const Eigen::Vector3d v4 = v + h * a3;
    accel(model, v4, a4);
    p += h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4);
    v += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  }
}

bool crossPlaneY(const player::FlightModel& model, Eigen::Vector3d p, Eigen::Vector3d v, double t_s,
                 double plane_y_m, Vector6d& s, double& t_cross_s) {
  if (std::abs(v.y()) < 1e-9) return false;
  // Steps towards the plane until it is passed, then Newton on y(t) within the last step.
  const double dir = (plane_y_m - p.y()) * v.y() >= 0.0 ? 1.0 : -1.0;
  const double h = dir * model.step_s;
  double t = t_s;
  for (int i = 0; i < 1000; ++i) {
    if ((plane_y_m - p.y()) * dir * v.y() <= 0.0) break;
    flyBy(model, p, v, h);
    t += h;
    if (i == 999) return false;
  }
  for (int it = 0; it < 4; ++it) {
    const double dt = (plane_y_m - p.y()) / v.y();
    flyBy(model, p, v, dt);
    t += dt;
  }
  s << p, v;
  t_cross_s = t;
  return true;
}

proto::CrkrAgentConfig validatedConfig(const proto::CrkrAgentConfig& config) {
  proto::CrkrAgentConfig c = config;
  if (c.estimate_topic().empty())
    throw std::invalid_argument(
        "crkr_player config: estimate_topic is empty: expected a topic name");
  if (c.demonstration_phase().empty())
    throw std::invalid_argument(
        "crkr_player config: demonstration_phase is empty: expected a study phase name");
  positive("ridge", c.ridge());
  if (c.kernel_length_scale_size() == 0) {
    for (double l : {0.3, 0.3, 0.2, 0.6, 1.0, 1.0}) c.add_kernel_length_scale(l);
  }
  if (c.kernel_length_scale_size() != kStateDim)
    bad("kernel_length_scale (count)", c.kernel_length_scale_size(),
        "6 values (p and v at the net)");
  for (int i = 0; i < kStateDim; ++i)
    positive("kernel_length_scale[" + std::to_string(i) + "]", c.kernel_length_scale(i));
  positive("exploration_q_rad", c.exploration_q_rad());
  positive("exploration_qd_radps", c.exploration_qd_radps());
  positive("exploration_t_s", c.exploration_t_s());
  positive("cost_distance_m", c.cost_distance_m());
  positive("cost_floor_m", c.cost_floor_m());
  positive("refused_distance_m", c.refused_distance_m());
  positive("teacher_speed_scale", c.teacher_speed_scale());
  if (c.teacher_ik_restarts() > 100)
    bad("teacher_ik_restarts", c.teacher_ik_restarts(), "at most 100 (< 0: the IK's own)");
  if (!(c.exploration_demonstration_fraction() >= 0.0) ||
      !std::isfinite(c.exploration_demonstration_fraction()))
    bad("exploration_demonstration_fraction", c.exploration_demonstration_fraction(),
        "a finite value >= 0");
  if (c.kernel_hit_length_scale_size() != 0 && c.kernel_hit_length_scale_size() != 3)
    bad("kernel_hit_length_scale (count)", c.kernel_hit_length_scale_size(),
        "none or 3 values (x [m], z [m], t [s] of the hit)");
  for (int i = 0; i < c.kernel_hit_length_scale_size(); ++i)
    positive("kernel_hit_length_scale[" + std::to_string(i) + "]", c.kernel_hit_length_scale(i));
  if (!(c.kernel_hit_ridge() >= 0.0) || !std::isfinite(c.kernel_hit_ridge()))
    bad("kernel_hit_ridge", c.kernel_hit_ridge(), "a finite value >= 0");
  if (!std::isfinite(c.prior_linear_ridge()))
    bad("prior_linear_ridge", c.prior_linear_ridge(), "a finite value (< 0: constant prior)");
  if (!(c.finish_delay_s() >= 0.0) || !std::isfinite(c.finish_delay_s()))
    bad("finish_delay_s", c.finish_delay_s(), "a finite value >= 0");
  if (!(c.finish_deceleration() > 0.0 && c.finish_deceleration() <= 1.0))
    bad("finish_deceleration", c.finish_deceleration(), "a fraction in (0, 1]");
  if (c.prior_teacher_plan() && c.prior_linear_ridge() >= 0.0)
    bad("prior_linear_ridge", c.prior_linear_ridge(),
        "< 0 with prior_teacher_plan (the teacher's plan is the prior mean)");
  for (int i = 0; i < c.prior_teacher_fallback_speed_scale_size(); ++i)
    positive("prior_teacher_fallback_speed_scale[" + std::to_string(i) + "]",
             c.prior_teacher_fallback_speed_scale(i));
  const auto& st = c.stroke();
  positive("stroke.swing_s", st.swing_s());
  positive("stroke.follow_through_s", st.follow_through_s());
  positive("stroke.return_s", st.return_s());
  if (!(st.velocity_margin() > 0.0 && st.velocity_margin() <= 1.0))
    bad("stroke.velocity_margin", st.velocity_margin(), "a fraction in (0, 1]");
  if (!(st.limit_margin_rad() >= 0.0))
    bad("stroke.limit_margin_rad", st.limit_margin_rad(), ">= 0");
  return c;
}

CrkrAgent::CrkrAgent(std::string name, const proto::CrkrAgentConfig& config, arm::ArmInterface& arm,
                     const proto::Scenario& scenario)
    : Component(std::move(name)),
      cfg_(validatedConfig(config)),
      arm_(arm),
      planner_(cfg_.stroke(), kinematics::kinematicParamsFromProto(arm::wam7wParams()),
               player::courtOf(scenario, cfg_.stroke()), player::qdMaxOf(arm::wam7wParams()),
               player::restOf(arm::wam7wParams())),
      rest_(player::restOf(arm::wam7wParams())),
      qd_max_(player::qdMaxOf(arm::wam7wParams())),
      qdd_max_(player::qddMaxOf(arm::wam7wParams())),
      table_(arm::wam7wParams(), scenario.world(), cfg_.stroke().table_clearance_margin_m()),
      clearance_m_(table_.clearance_m()),
      net_y_m_(planner_.court().net_y_m) {
  rate_hz_ = static_cast<std::int64_t>(arm::wam7wParams().control_rate_hz());
  period_s_ = 1.0 / static_cast<double>(rate_hz_);
  flight_.g_mps2 = cfg_.stroke().gravity_mps2();
  flight_.drag_k_per_m = cfg_.stroke().drag_k_per_m();
  crkr_ = std::make_unique<learning::Crkr>(
      crkrModelConfig(cfg_, Eigen::VectorXd::Zero(kDeltaDim), Eigen::MatrixXd()));
  delta_ = shift_ = Eigen::VectorXd::Zero(kDeltaDim);
}

CrkrAgent::~CrkrAgent() = default;

learning::CrkrConfig crkrModelConfig(const proto::CrkrAgentConfig& cfg,
                                     const Eigen::VectorXd& prior_mean,
                                     const Eigen::MatrixXd& demo_covariance) {
  learning::CrkrConfig c;
  c.state_dim = kStateDim;
  c.output_dim = kDeltaDim;
  c.ridge = cfg.ridge();
  c.length_scale.resize(kStateDim);
  for (int i = 0; i < kStateDim; ++i) c.length_scale[i] = cfg.kernel_length_scale(i);
  c.prior_mean = prior_mean;
  c.exploration_scale.resize(kDeltaDim);
  c.exploration_scale.head<7>().setConstant(cfg.exploration_q_rad());
  c.exploration_scale.segment<7>(7).setConstant(cfg.exploration_qd_radps());
  c.exploration_scale[14] = cfg.exploration_t_s();
  const double f = cfg.exploration_demonstration_fraction();
  if (f > 0.0 && demo_covariance.size() != 0) {
    c.exploration_covariance = f * f * demo_covariance;
    c.exploration_covariance.diagonal() += c.exploration_scale.array().square().matrix();
  }
  return c;
}

std::unique_ptr<learning::Crkr> withDemonstrationPrior(const proto::CrkrAgentConfig& cfg,
                                                       const learning::Crkr& demos,
                                                       const kinematics::WamKinematics& kin) {
  const int n = demos.size();
  if (n == 0) throw std::logic_error("withDemonstrationPrior: no demonstrations");
  const Eigen::VectorXd mean = demos.deltas().colwise().mean().transpose();
  const Eigen::MatrixXd centred = demos.deltas().rowwise() - mean.transpose();
  const Eigen::MatrixXd cov = centred.transpose() * centred / static_cast<double>(n);
  learning::CrkrConfig c = crkrModelConfig(cfg, mean, cov);
  if (cfg.prior_linear_ridge() >= 0.0) {
    // Ridge least squares of δ on s in kernel units: B̃ = Dcᵀ S̃c (S̃cᵀ S̃c + n ρ I)⁻¹, B = B̃ / ℓ.
    const Eigen::VectorXd s_mean = demos.states().colwise().mean().transpose();
    Eigen::MatrixXd sc = demos.states().rowwise() - s_mean.transpose();
    for (int i = 0; i < kStateDim; ++i) sc.col(i) /= cfg.kernel_length_scale(i);
    Eigen::MatrixXd g = sc.transpose() * sc;
    g.diagonal().array() += n * cfg.prior_linear_ridge() + 1e-9;
    Eigen::MatrixXd b = g.ldlt().solve(sc.transpose() * centred).transpose();  // 15 x 6
    for (int i = 0; i < kStateDim; ++i) b.col(i) /= cfg.kernel_length_scale(i);
    c.prior_slope = b;
    c.prior_state = s_mean;
  }
  if (cfg.kernel_hit_length_scale_size() == 3) {
    // Affine least squares of (x, z of the racket at the hit, δ[14]) on s, in kernel units.
    Eigen::MatrixXd y(n, 3);
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d p =
          kin.racketPose(demos.deltas().row(k).head<7>().transpose()).translation();
      y.row(k) << p.x(), p.z(), demos.deltas()(k, 14);
    }
    const Eigen::VectorXd s_mean = demos.states().colwise().mean().transpose();
    Eigen::MatrixXd sc = demos.states().rowwise() - s_mean.transpose();
    for (int i = 0; i < kStateDim; ++i) sc.col(i) /= cfg.kernel_length_scale(i);
    const Eigen::MatrixXd yc = y.rowwise() - y.colwise().mean();
    Eigen::MatrixXd g = sc.transpose() * sc;
    g.diagonal().array() += n * cfg.kernel_hit_ridge() + 1e-9;
    Eigen::MatrixXd a = g.ldlt().solve(sc.transpose() * yc).transpose();  // 3 x 6
    for (int i = 0; i < kStateDim; ++i) a.col(i) /= cfg.kernel_length_scale(i);
    for (int r = 0; r < 3; ++r) a.row(r) /= cfg.kernel_hit_length_scale(r);
    c.kernel_projection = a;
  }
  auto rebuilt = std::make_unique<learning::Crkr>(c);
  // With the teacher's plan as the prior mean, a demonstration is its own ball's prior (the
  // teacher's speed is tried first): it is stored as δ − δ₀(s) + m = m.
  for (int k = 0; k < n; ++k) {
    const Eigen::VectorXd d =
        cfg.prior_teacher_plan() ? mean : Eigen::VectorXd(demos.deltas().row(k).transpose());
    rebuilt->add(demos.states().row(k).transpose(), d, demos.costs()[k]);
  }
  return rebuilt;
}

void CrkrAgent::rebuildWithDemonstrationPrior() {
  prior_from_demonstrations_ = true;
  // No demonstrations: the paper's δ₀ = 0 is useless here, but honest.
  if (crkr_->size() == 0) return;
  crkr_ = withDemonstrationPrior(cfg_, *crkr_, planner_.kinematics());
}

double CrkrAgent::nextTick_s(double t_s) const {
  return player::nextControlTick_s(t_s, rate_hz_);
}

double CrkrAgent::tableDistance(const Vector7d& q) const { return table_.distance_m(q); }

bool CrkrAgent::clearOfTable(const Vector7d& q, std::string* why) const {
  return table_.clear(q, why);
}

Eigen::Vector3d CrkrAgent::ballAt(double t_s) const {
  Eigen::Vector3d p = hit_p_, v = hit_v_;
  flyBy(flight_, p, v, t_s - hit_t_s_);
  return p;
}

player::HitPlan CrkrAgent::teacherPlan(double speed_scale) const {
  player::HitPlan h = planner_.aim(hit_t_s_, hit_p_, hit_v_, speed_scale);
  if (!h.reason.empty()) return h;
  // With fallback seeds, reach() tries other seeds when the rest seed's solution is near the
  // table; without them the rest seed alone (and the IK's restarts, teacher_ik_restarts).
  const bool seeds = cfg_.teacher_fallback_seeds();
  player::HitPlanner::Clearance clearance;
  if (seeds) clearance = [this](const Vector7d& q) { return tableDistance(q); };
  planner_.reach(h, rest_, clearance, seeds ? clearance_m_ + 0.03 : 0.0, nullptr,
                 cfg_.teacher_ik_restarts());
  return h;
}

std::shared_ptr<const arm::JointTrajectory> CrkrAgent::strokeFor(const player::HitPlan& h,
                                                                 double t0, const Vector7d& q0,
                                                                 std::string* why,
                                                                 bool* braked) const {
  player::StageTimes st;
  st.swing_s = cfg_.stroke().swing_s();
  st.follow_through_s = cfg_.stroke().follow_through_s();
  st.return_s = cfg_.stroke().return_s();
  st.backswing_fraction = cfg_.stroke().backswing_fraction();
  const Vector7d zero = Vector7d::Zero();
  const player::ClearanceCheck clear = [this](const Vector7d& q, std::string* w) {
    return clearOfTable(q, w);
  };
  if (braked) *braked = false;
  if (cfg_.finish_at_rest()) {
    player::FinishOptions finish;
    finish.delay_s = cfg_.finish_delay_s();
    finish.deceleration = cfg_.finish_deceleration();
    return player::planStrokeOrBrake(h, t0, q0, zero, zero, st, rest_, planner_.kinematics(),
                                     qd_max_, cfg_.stroke().velocity_margin(),
                                     cfg_.stroke().limit_margin_rad(), qdd_max_, finish, why,
                                     braked, clear);
  }
  return player::planStroke(h, t0, q0, zero, zero, st, rest_, planner_.kinematics(), qd_max_,
                            cfg_.stroke().velocity_margin(), cfg_.stroke().limit_margin_rad(),
                            why, clear);
}

bool CrkrAgent::teacherPrior(double t0, const Vector7d& q0, Eigen::VectorXd& d0) const {
  // The teacher's speed first (so a demonstration's δ is its own ball's prior), then the
  // fallbacks; the first plan whose stroke passes the checks, else the first plan at all.
  bool found = false;
  const auto take = [&](const player::HitPlan& h) {
    d0.head<7>() = h.q_hit;
    d0.segment<7>(7) = h.qd_hit;
    d0[14] = h.t_hit_s - t_net_s_;
    found = true;
  };
  std::vector<double> speeds{cfg_.teacher_speed_scale()};
  for (double v : cfg_.prior_teacher_fallback_speed_scale()) speeds.push_back(v);
  for (double v : speeds) {
    const player::HitPlan h = teacherPlan(v);
    if (!h.ok) continue;
    if (h.t_hit_s > t0 && strokeFor(h, t0, q0, nullptr, nullptr)) {
      take(h);
      return true;
    }
    if (!found) take(h);
  }
  return found;
}

void CrkrAgent::declare(Wiring& wiring) {
  wiring.subscribe<proto::BallEstimateMsg>(
      cfg_.estimate_topic(), 0,
      std::function<void(EngineContext&, const proto::BallEstimateMsg&)>(
          [this](EngineContext& ctx, const proto::BallEstimateMsg& m) { onEstimate(ctx, m); }));
  wiring.subscribe<proto::BallContact>(
      "ball/contact", 0,
      std::function<void(EngineContext&, const proto::BallContact&)>(
          [this](EngineContext&, const proto::BallContact& c) {
            if (c.surface() == proto::RACKET) contact_ = true;
          }));
}

void CrkrAgent::onTrialStart(EngineContext& ctx) {
  demonstrating_ = ctx.studyPhase() == cfg_.demonstration_phase();
  if (!demonstrating_ && !prior_from_demonstrations_) rebuildWithDemonstrationPrior();
  decided_ = executed_ = evaluated_ = contact_ = braked_ = false;
  shift_.setZero();
  refused_.clear();
  s_.setZero();
  delta_.setZero();
  t_net_s_ = t_hit_s_ = variance_ = distance_m_ = 0.0;
  hit_p_.setZero();
  hit_v_.setZero();
  hit_t_s_ = 0.0;
  eval_timer_ = 0;
}

void CrkrAgent::onEstimate(EngineContext& ctx, const proto::BallEstimateMsg& m) {
  if (!m.valid() || !m.hit_valid() || m.hit_size() != 6 || m.x_size() != 6) return;
  hit_p_ = {m.hit(0), m.hit(1), m.hit(2)};
  hit_v_ = {m.hit(3), m.hit(4), m.hit(5)};
  hit_t_s_ = m.hit_t_s();
  if (decided_) return;  // the meta-parameters are chosen once per ball
  if (!crossPlaneY(flight_, {m.x(0), m.x(1), m.x(2)}, {m.x(3), m.x(4), m.x(5)}, m.t_s(), net_y_m_,
                   s_, t_net_s_)) {
    return;
  }
  decided_ = true;
  const double now = ctx.nowSeconds();
  const double t0 = nextTick_s(now);
  const Vector7d q0 = arm_.state().q_rad;
  player::HitPlan h;
  if (demonstrating_) {
    // The teacher: the analytic player's plan for the predicted hitting-plane crossing.
    h = teacherPlan(cfg_.teacher_speed_scale());
    if (!h.ok) {
      refused_ = "teacher: " + h.reason;
      decided_ = false;  // not a demonstration; nothing is learned from this ball
      return;
    }
    delta_.head<7>() = h.q_hit;
    delta_.segment<7>(7) = h.qd_hit;
    delta_[14] = h.t_hit_s - t_net_s_;
    variance_ = 0.0;
  } else {
    variance_ = crkr_->variance(s_);
    crkr_->sample(s_, ctx.rng("crkr"), delta_);
    // With the teacher's plan as the prior mean, CrKR holds δ − δ₀(s) + m (m its constant
    // prior mean): the draw is shifted onto this ball's plan.
    if (cfg_.prior_teacher_plan()) {
      Eigen::VectorXd d0(kDeltaDim);
      if (teacherPrior(t0, q0, d0)) shift_ = d0 - crkr_->config().prior_mean;
      delta_ += shift_;
    }
    h.ok = true;
    h.q_hit = delta_.head<7>();
    h.qd_hit = delta_.segment<7>(7);
    h.t_hit_s = t_net_s_ + delta_[14];
    h.p_ball_W = ballAt(h.t_hit_s);
  }
  t_hit_s_ = h.t_hit_s;
  std::string why;
  std::shared_ptr<const arm::JointTrajectory> stroke;
  if (t_hit_s_ > t0) {
    stroke = strokeFor(h, t0, q0, &why, &braked_);
  } else {
    why = "the drawn hitting time is in the past";
  }
  if (!stroke || !arm_.commandTrajectory(stroke, t_hit_s_)) {
    refused_ = stroke        ? "the arm rejected the hitting configuration"
               : why.empty() ? "stroke refused"
                             : why;
    // A teacher's stroke that cannot be played is no demonstration: nothing is learned.
    if (demonstrating_) {
      refused_ = "teacher: " + refused_;
      decided_ = false;
    }
    return;
  }
  executed_ = true;
  eval_timer_ =
      ctx.scheduleAt(secondsToNs(nextTick_s(t_hit_s_)), Phase::kRecord, [this](EngineContext&) {
        eval_timer_ = 0;
        const double t = std::max(t_hit_s_, arm_.racketWindowStart_s());
        distance_m_ = (arm_.racketAt(t).p_W_m - ballAt(t_hit_s_)).norm();
        evaluated_ = true;
      });
}

void CrkrAgent::onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) {
  ++trials_;
  proto::AgentTrialRecord& a = *record.mutable_agent();
  a.set_mode(demonstrating_ ? "crkr_demonstration" : "crkr");
  a.set_executed(executed_);
  if (!executed_ && !refused_.empty()) a.set_refused(refused_);
  if (!decided_) {
    if (refused_.empty()) a.set_refused("no ball estimate with a net crossing");
    ctx.reportMetric("executed", 0.0);
    return;
  }
  if (!evaluated_) {
    // Refused, or the trial ended before the hitting time: the racket never got there.
    distance_m_ =
        executed_
            ? (planner_.kinematics().racketPose(delta_.head<7>()).translation() - ballAt(t_hit_s_))
                  .norm()
            : cfg_.refused_distance_m();
  }
  const double cost = trialCost(cfg_, distance_m_);
  for (int i = 0; i < 3; ++i) a.add_hit_position_m(hit_p_[i]);
  for (int i = 0; i < 3; ++i) a.add_hit_velocity_mps(hit_v_[i]);
  a.set_hit_t_s(t_hit_s_);
  for (int i = 0; i < kStateDim; ++i) a.add_crkr_state(s_[i]);
  for (int i = 0; i < kDeltaDim; ++i) a.add_crkr_delta(delta_[i]);
  a.set_crkr_cost(cost);
  a.set_crkr_variance(variance_);
  a.set_ball_racket_distance_m(distance_m_);
  const bool learn = ctx.learning();
  a.set_learned(learn);
  if (learn) crkr_->add(s_, delta_ - shift_, cost);
  ctx.reportMetric("hit", contact_ ? 1.0 : 0.0);
  ctx.reportMetric("cost", cost);
  ctx.reportMetric("ball_racket_distance_m", distance_m_);
  ctx.reportMetric("executed", executed_ ? 1.0 : 0.0);
  if (cfg_.finish_at_rest()) ctx.reportMetric("finished_at_rest", executed_ && braked_ ? 1.0 : 0.0);
  ctx.reportMetric("variance", variance_);
  ctx.reportMetric("samples", crkr_->size());
}

std::string CrkrAgent::saveState() const {
  proto::LearningAgentState st;
  *st.mutable_crkr() = learning::toProto(*crkr_);
  st.set_trials(trials_);
  return learning::serialize(st);
}

void CrkrAgent::loadState(const std::string& bytes) {
  proto::LearningAgentState st;
  learning::parse(bytes, st, "crkr_player " + name() + " state");
  if (!st.has_crkr()) throw std::runtime_error("crkr_player " + name() + " state: no crkr");
  crkr_ = std::make_unique<learning::Crkr>(learning::crkrFromProto(st.crkr()));
  prior_from_demonstrations_ = crkr_->config().prior_mean.cwiseAbs().maxCoeff() > 0.0;
  trials_ = st.trials();
}

void registerCrkrAgentPlugins(PluginRegistry& registry) {
  registry.add(
      "crkr_player",
      "CrKR over the 15 stroke meta-parameters from the ball above the net (IJRR 2013 §3.2)",
      [](const PluginArgs& args) -> std::unique_ptr<Component> {
        proto::CrkrAgentConfig c;
        google::protobuf::TextFormat::Parser parser;
        if (!parser.ParseFromString(args.spec.config(), &c)) {
          throw std::invalid_argument("plugin " + args.spec.name() +
                                      ": config: expected a text-format CrkrAgentConfig");
        }
        arm::ArmInterface* arm =
            args.services ? args.services->find<arm::ArmInterface>("arm") : nullptr;
        if (arm == nullptr) {
          throw std::invalid_argument("plugin " + args.spec.name() +
                                      ": expected an arm in the world (add an `arm {}` section)");
        }
        return std::make_unique<CrkrAgent>(args.spec.name(), c, *arm, args.scenario);
      });
}

}  // namespace ttsim::crkr_agent
