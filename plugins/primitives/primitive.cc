#include "plugins/primitives/primitive.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace ttsim::primitives {

namespace {

std::string sizeMessage(const std::string& what, Eigen::Index expected, Eigen::Index got) {
  return what + ": expected " + std::to_string(expected) + ", got " + std::to_string(got);
}

void requireSize(const Eigen::VectorXd& v, int n, const char* what) {
  if (v.size() != n) throw std::invalid_argument(sizeMessage(what, n, v.size()));
}

}  // namespace

const char* formulationName(Formulation formulation) {
  switch (formulation) {
    case Formulation::kIjspeert2002: return "ijspeert2002";
    case Formulation::kKober2010: return "kober2010";
    case Formulation::kMuelling2013: return "muelling2013";
  }
  return "unknown";
}

proto::PrimitiveFormulation toProto(Formulation formulation) {
  switch (formulation) {
    case Formulation::kIjspeert2002: return proto::PRIMITIVE_FORMULATION_IJSPEERT_2002;
    case Formulation::kKober2010: return proto::PRIMITIVE_FORMULATION_KOBER_2010;
    case Formulation::kMuelling2013: return proto::PRIMITIVE_FORMULATION_MUELLING_2013;
  }
  return proto::PRIMITIVE_FORMULATION_UNSPECIFIED;
}

Formulation fromProto(proto::PrimitiveFormulation formulation) {
  switch (formulation) {
    case proto::PRIMITIVE_FORMULATION_IJSPEERT_2002: return Formulation::kIjspeert2002;
    case proto::PRIMITIVE_FORMULATION_KOBER_2010: return Formulation::kKober2010;
    case proto::PRIMITIVE_FORMULATION_MUELLING_2013: return Formulation::kMuelling2013;
    default: break;
  }
  throw std::invalid_argument("formulation: expected IJSPEERT_2002, KOBER_2010 or "
                              "MUELLING_2013, got " + std::to_string(static_cast<int>(formulation)));
}

void PrimitiveParameters::validate() const {
  const int n = dofs();
  if (n < 1) throw std::invalid_argument("primitive: expected >= 1 DoF, got 0");
  requireSize(start_velocity, n, "start_velocity");
  requireSize(start_acceleration, n, "start_acceleration");
  requireSize(goal_position, n, "goal_position");
  requireSize(goal_velocity, n, "goal_velocity");
  requireSize(goal_acceleration, n, "goal_acceleration");
  requireSize(amplitude, n, "amplitude");
  if (weights.rows() != n) throw std::invalid_argument(sizeMessage("weights rows", n, weights.rows()));
  if (weights.cols() != basis.size()) {
    throw std::invalid_argument(sizeMessage("weights cols", basis.size(), weights.cols()));
  }
  if (!weights.allFinite()) throw std::invalid_argument("weights: expected finite values");
  if (!dof_names.empty() && static_cast<int>(dof_names.size()) != n) {
    throw std::invalid_argument(sizeMessage("dof_names", n, static_cast<Eigen::Index>(dof_names.size())));
  }
  if (!(alpha_y > 0.0)) throw std::invalid_argument("alpha_y: expected > 0, got " + std::to_string(alpha_y));
  if (!(beta_y > 0.0)) throw std::invalid_argument("beta_y: expected > 0, got " + std::to_string(beta_y));
  if (!(alpha_z > 0.0)) throw std::invalid_argument("alpha_z: expected > 0, got " + std::to_string(alpha_z));
  if (!(duration_s > 0.0)) {
    throw std::invalid_argument("duration_s: expected > 0, got " + std::to_string(duration_s));
  }
  if (substeps < 1) throw std::invalid_argument("substeps: expected >= 1, got " + std::to_string(substeps));
}

double forcingScale(Formulation formulation, bool scale_forcing, double goal_rad,
                    double start_rad, double amplitude_rad) {
  if (!scale_forcing) return 1.0;
  const double amplitude_now = goal_rad - start_rad;
  if (formulation == Formulation::kMuelling2013) {
    // Eq. 8: η = exp(g_f − y0)/exp(a), evaluated as one exp (no overflow for large angles).
    return std::exp(amplitude_now - amplitude_rad);
  }
  // Eq. 6's η = g_f − y0, relative to the demonstration's amplitude (weights hold 1/a).
  if (std::abs(amplitude_rad) < kMinAmplitudeRad) return 1.0;
  return amplitude_now / amplitude_rad;
}

Primitive::Primitive(PrimitiveParameters params)
    : params_(std::move(params)), phase_(params_.alpha_z) {
  params_.validate();
  const int n = params_.dofs();
  const int nb = params_.basis.size();
  target_.resize(n);
  for (Eigen::VectorXd* v : {&start_y_, &start_yd_, &start_ydd_, &goal_, &goal_vel_, &scale_, &e_,
                             &ed_, &y_, &yd_, &ydd_, &f0_, &fm_, &f1_, &d1v_, &e2_, &v2_, &d2v_,
                             &e3_, &v3_, &d3v_, &e4_, &v4_, &d4v_}) {
    v->setZero(n);
  }
  psi_.setZero(nb);
}

void Primitive::checkSize(const Eigen::Ref<const Eigen::VectorXd>& v, const char* what) const {
  if (v.size() != dofs()) throw std::invalid_argument(sizeMessage(what, dofs(), v.size()));
}

void Primitive::start(const Eigen::Ref<const Eigen::VectorXd>& y0,
                      const Eigen::Ref<const Eigen::VectorXd>& yd0,
                      const Eigen::Ref<const Eigen::VectorXd>& ydd0,
                      const Eigen::Ref<const Eigen::VectorXd>& goal,
                      const Eigen::Ref<const Eigen::VectorXd>& goal_velocity, double duration_s) {
  checkSize(y0, "y0");
  checkSize(yd0, "yd0");
  checkSize(ydd0, "ydd0");
  checkSize(goal, "goal");
  checkSize(goal_velocity, "goal_velocity");
  if (!(duration_s > 0.0)) {
    throw std::invalid_argument("duration_s: expected > 0, got " + std::to_string(duration_s));
  }
  start_y_ = y0;
  start_yd_ = yd0;
  start_ydd_ = ydd0;
  goal_ = goal;
  goal_vel_ = goal_velocity;
  duration_s_ = duration_s;
  tau_s_ = duration_s;
  ab_ = params_.alpha_y * params_.beta_y;
  at_ = params_.alpha_y * tau_s_;
  inv_tau2_ = 1.0 / (tau_s_ * tau_s_);
  phase_.reset(duration_s);  // τ = T_f, so z(T_f) = exp(−α_z)
  for (int d = 0; d < dofs(); ++d) {
    scale_(d) = forcingScale(params_.formulation, params_.scale_forcing, goal_(d), start_y_(d),
                             params_.amplitude(d));
    // Eq. 8: the quintic starts from the ACTUAL start state (y0, ẏ0, ÿ0), not from rest.
    target_[d].plan(0.0, duration_s, {y0(d), yd0(d), ydd0(d)},
                    {goal_(d), goal_vel_(d), params_.goal_acceleration(d)});
  }
  started_ = true;
  // e = y − r at t = 0 (exactly 0 for the quintic target).
  for (int d = 0; d < dofs(); ++d) {
    TargetState r;
    referenceDof(d, 0.0, r);
    e_(d) = y0(d) - r.position;
    ed_(d) = yd0(d) - r.velocity;
  }
  forcing(phase_.phase(), f1_);
  updateOutputs();
}

void Primitive::startAsDemonstrated() {
  start(params_.start_position, params_.start_velocity, params_.start_acceleration,
        params_.goal_position, params_.goal_velocity, params_.duration_s);
}

void Primitive::referenceDof(int d, double t_s, TargetState& out) const {
  switch (params_.formulation) {
    case Formulation::kIjspeert2002:
      out = {goal_(d), 0.0, 0.0};
      return;
    case Formulation::kKober2010:
      // Eq. 6: g = g⁰ + ġ_f t with g⁰ = g_f − T_f ġ_f (= g⁰ − ġ τ ln(z)/α_z for exact phase).
      out = {goal_(d) - goal_vel_(d) * (duration_s_ - t_s), goal_vel_(d), 0.0};
      return;
    case Formulation::kMuelling2013:
      out = target_[d].evaluate(t_s);
      return;
  }
}

void Primitive::reference(double t_s, Eigen::Ref<Eigen::VectorXd> position,
                          Eigen::Ref<Eigen::VectorXd> velocity,
                          Eigen::Ref<Eigen::VectorXd> acceleration) const {
  if (!started_) throw std::logic_error("Primitive::reference: no movement started");
  if (position.size() != dofs() || velocity.size() != dofs() || acceleration.size() != dofs()) {
    throw std::invalid_argument(sizeMessage("reference outputs", dofs(), position.size()));
  }
  for (int d = 0; d < dofs(); ++d) {
    TargetState r;
    referenceDof(d, t_s, r);
    position(d) = r.position;
    velocity(d) = r.velocity;
    acceleration(d) = r.acceleration;
  }
}

// η ∘ f(z) of Eq. 7 for all DoFs: the basis is shared, so one activation vector serves all.
void Primitive::forcing(double z, Eigen::VectorXd& f) {
  params_.basis.normalisedActivations(z, psi_);
  f.noalias() = params_.weights * psi_;
  f.array() *= z * scale_.array();
}

double Primitive::gate(double z) const {
  return params_.formulation == Formulation::kKober2010 ? 1.0 - z : 1.0;
}

// ë = (η f − k(z)(α_y β_y e + α_y τ ė)) / τ²  (Eq. 6/8 minus the reference's own acceleration).
void Primitive::errorAcceleration(const Eigen::VectorXd& e, const Eigen::VectorXd& ed, double k,
                                  const Eigen::VectorXd& f, Eigen::VectorXd& out) const {
  out.array() = (f.array() - k * (ab_ * e.array() + at_ * ed.array())) * inv_tau2_;
}

void Primitive::step(double dt_s) {
  if (!started_) throw std::logic_error("Primitive::step: no movement started");
  if (!(dt_s > 0.0)) throw std::invalid_argument("dt_s: expected > 0, got " + std::to_string(dt_s));
  const double h = dt_s / static_cast<double>(params_.substeps);
  const double h2 = 0.5 * h;
  const double h6 = h / 6.0;
  for (int k = 0; k < params_.substeps; ++k) {
    // The phase is known in closed form over the sub-step (Eq. 5 with τ constant).
    const double z0 = phase_.phase();
    const double zm = phase_.phaseAfter(h2);
    const double z1 = phase_.phaseAfter(h);
    // η f(z0) is the previous sub-step's η f(z1) (same phase bits, same weights and η; start()
    // computes it at z = 1), so only two basis evaluations per sub-step.
    f0_.swap(f1_);
    forcing(zm, fm_);
    forcing(z1, f1_);
    const double k0 = gate(z0), km = gate(zm), k1 = gate(z1);
    // Classical RK4 on (e, ė).
    errorAcceleration(e_, ed_, k0, f0_, d1v_);
    e2_ = e_ + h2 * ed_;
    v2_ = ed_ + h2 * d1v_;
    errorAcceleration(e2_, v2_, km, fm_, d2v_);
    e3_ = e_ + h2 * v2_;
    v3_ = ed_ + h2 * d2v_;
    errorAcceleration(e3_, v3_, km, fm_, d3v_);
    e4_ = e_ + h * v3_;
    v4_ = ed_ + h * d3v_;
    errorAcceleration(e4_, v4_, k1, f1_, d4v_);
    e_ += h6 * (ed_ + 2.0 * v2_ + 2.0 * v3_ + v4_);
    ed_ += h6 * (d1v_ + 2.0 * d2v_ + 2.0 * d3v_ + d4v_);
    phase_.step(h);
  }
  updateOutputs();
}

// y = r + e, ẏ = ṙ + ė, ÿ = r̈ + ë at the current time; f1_ holds η f(z) at the current phase.
void Primitive::updateOutputs() {
  const double t = phase_.timeS();
  const double k = gate(phase_.phase());
  errorAcceleration(e_, ed_, k, f1_, d1v_);
  for (int d = 0; d < dofs(); ++d) {
    TargetState r;
    referenceDof(d, t, r);
    y_(d) = r.position + e_(d);
    yd_(d) = r.velocity + ed_(d);
    ydd_(d) = r.acceleration + d1v_(d);
  }
}

void Primitive::resetErrorFromOutputs() {
  const double t = phase_.timeS();
  for (int d = 0; d < dofs(); ++d) {
    TargetState r;
    referenceDof(d, t, r);
    e_(d) = y_(d) - r.position;
    ed_(d) = yd_(d) - r.velocity;
  }
}

void Primitive::changeGoal(const Eigen::Ref<const Eigen::VectorXd>& goal,
                           const Eigen::Ref<const Eigen::VectorXd>& goal_velocity,
                           ReplanMode mode) {
  if (!started_) throw std::logic_error("Primitive::changeGoal: no movement started");
  checkSize(goal, "goal");
  checkSize(goal_velocity, "goal_velocity");
  const double t = phase_.timeS();
  if (!(duration_s_ - t >= kMinReplanHorizonS)) {
    throw std::logic_error("Primitive::changeGoal: movement is at/after T_f = " +
                           std::to_string(duration_s_) + " s (t = " + std::to_string(t) + " s)");
  }
  if (params_.formulation == Formulation::kMuelling2013 && mode == ReplanMode::kFromCurrentState) {
    // Re-plan from the target's current state: g, ġ, g̈ continuous, e unchanged.
    for (int d = 0; d < dofs(); ++d) {
      const TargetState now = target_[d].evaluate(t);
      target_[d].plan(t, duration_s_ - t, now, {goal(d), goal_velocity(d), params_.goal_acceleration(d)});
    }
    goal_ = goal;
    goal_vel_ = goal_velocity;
    updateOutputs();
    return;
  }
  // The reference jumps (Ijspeert goal, Kober linear target, quintic re-solved from the start);
  // y and ẏ stay continuous, so the error state absorbs the jump.
  goal_ = goal;
  goal_vel_ = goal_velocity;
  if (params_.formulation != Formulation::kMuelling2013) {
    // Eq. 6 (and Ijspeert's): η = g_f − y0 follows the new goal ("for each new movement g and
    // ġ are computed based on the new desired goal"), so the forcing term jumps with it: the
    // jump §2.3.2 and Fig. 5 criticise when g_f − y0 is small.
    for (int d = 0; d < dofs(); ++d) {
      scale_(d) = forcingScale(params_.formulation, params_.scale_forcing, goal_(d), start_y_(d),
                               params_.amplitude(d));
    }
    forcing(phase_.phase(), f1_);
  }
  if (params_.formulation == Formulation::kMuelling2013) {
    for (int d = 0; d < dofs(); ++d) {
      target_[d].plan(0.0, duration_s_, {start_y_(d), start_yd_(d), start_ydd_(d)},
                      {goal(d), goal_velocity(d), params_.goal_acceleration(d)});
    }
  }
  resetErrorFromOutputs();
  updateOutputs();
}

void Primitive::changeDuration(double duration_s) {
  if (!started_) throw std::logic_error("Primitive::changeDuration: no movement started");
  const double t = phase_.timeS();
  if (!(duration_s_ - t >= kMinReplanHorizonS)) {
    throw std::logic_error("Primitive::changeDuration: movement is at/after T_f = " +
                           std::to_string(duration_s_) + " s");
  }
  if (!(duration_s - t >= kMinReplanHorizonS)) {
    throw std::invalid_argument("duration_s: expected > current time " + std::to_string(t) +
                                " s, got " + std::to_string(duration_s));
  }
  // Re-time Eq. 5: the phase speed is chosen so that z reaches z_end = exp(−α_z) at the new T_f.
  const double remaining_log = std::log(phase_.phase()) + params_.alpha_z;  // ln(z/z_end) > 0
  phase_.setTau(params_.alpha_z * (duration_s - t) / remaining_log);
  if (params_.formulation == Formulation::kMuelling2013) {
    for (int d = 0; d < dofs(); ++d) {
      const TargetState now = target_[d].evaluate(t);
      target_[d].plan(t, duration_s - t, now, {goal_(d), goal_vel_(d), params_.goal_acceleration(d)});
    }
    duration_s_ = duration_s;
    updateOutputs();
    return;
  }
  duration_s_ = duration_s;
  resetErrorFromOutputs();  // Kober: the linear target g_f − ġ_f (T_f − t) moves
  updateOutputs();
}

void Primitive::rollout(double dt_s, int steps, Eigen::Ref<Eigen::MatrixXd> position,
                        Eigen::Ref<Eigen::MatrixXd> velocity,
                        Eigen::Ref<Eigen::MatrixXd> acceleration) {
  if (steps < 0) throw std::invalid_argument("steps: expected >= 0, got " + std::to_string(steps));
  for (auto* m : {&position, &velocity, &acceleration}) {
    if (m->rows() != dofs() || m->cols() != steps + 1) {
      throw std::invalid_argument("rollout output: expected " + std::to_string(dofs()) + "x" +
                                  std::to_string(steps + 1) + ", got " + std::to_string(m->rows()) +
                                  "x" + std::to_string(m->cols()));
    }
  }
  if (!started_) throw std::logic_error("Primitive::rollout: no movement started");
  position.col(0) = y_;
  velocity.col(0) = yd_;
  acceleration.col(0) = ydd_;
  for (int k = 1; k <= steps; ++k) {
    step(dt_s);
    position.col(k) = y_;
    velocity.col(k) = yd_;
    acceleration.col(k) = ydd_;
  }
}

PrimitiveParameters collapseMixture(const std::vector<const PrimitiveParameters*>& primitives,
                                    const Eigen::Ref<const Eigen::VectorXd>& coefficients,
                                    const Eigen::Ref<const Eigen::VectorXd>& y0,
                                    const Eigen::Ref<const Eigen::VectorXd>& goal) {
  if (primitives.empty()) throw std::invalid_argument("collapseMixture: expected >= 1 primitive, got 0");
  const auto L = static_cast<Eigen::Index>(primitives.size());
  if (coefficients.size() != L) throw std::invalid_argument(sizeMessage("coefficients", L, coefficients.size()));
  const PrimitiveParameters& p0 = *primitives[0];
  const int n = p0.dofs();
  if (y0.size() != n) throw std::invalid_argument(sizeMessage("y0", n, y0.size()));
  if (goal.size() != n) throw std::invalid_argument(sizeMessage("goal", n, goal.size()));
  PrimitiveParameters out = p0;
  out.weights.setZero();
  for (Eigen::Index i = 0; i < L; ++i) {
    const PrimitiveParameters& p = *primitives[static_cast<size_t>(i)];
    const bool compatible = p.dofs() == n && p.formulation == p0.formulation &&
                            p.alpha_y == p0.alpha_y && p.beta_y == p0.beta_y &&
                            p.alpha_z == p0.alpha_z && p.duration_s == p0.duration_s &&
                            p.basis.centres() == p0.basis.centres() &&
                            p.basis.widths() == p0.basis.widths() &&
                            p.goal_acceleration == p0.goal_acceleration;
    if (!compatible) {
      throw std::invalid_argument("collapseMixture: primitive " + std::to_string(i) +
                                  " does not share DoFs, formulation, constants, basis and duration "
                                  "with primitive 0");
    }
    for (int d = 0; d < n; ++d) {
      const double eta = forcingScale(p.formulation, p.scale_forcing, goal(d), y0(d), p.amplitude(d));
      out.weights.row(d) += (coefficients(i) * eta) * p.weights.row(d);
    }
  }
  out.scale_forcing = false;
  out.name = "mixture";
  return out;
}

}  // namespace ttsim::primitives
