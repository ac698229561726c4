#include "models/ball/ball_model.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ttsim::ball {
namespace {

constexpr int kNumGuards = 5;
constexpr int kGuardRobotHalf = 0, kGuardOpponentHalf = 1, kGuardNet = 2, kGuardFloor = 3,
              kGuardRacket = 4;

N_Vector nv(void* p) { return static_cast<N_Vector>(p); }

int rhsTrampoline(sunrealtype /*t*/, N_Vector y, N_Vector ydot, void* user_data) {
  return static_cast<const BallModel*>(user_data)->rhs(N_VGetArrayPointer(y),
                                                        N_VGetArrayPointer(ydot));
}

// CVODE's messages would go to stderr; numeric trouble is counted as a BallWarning instead.
void silentErrHandler(int, const char*, const char*, char*, void* user_data) {
  static_cast<BallModel*>(user_data)->noteSolverMessage();
}

int guardTrampoline(sunrealtype t, N_Vector y, sunrealtype* g, void* user_data) {
  static_cast<const BallModel*>(user_data)->guards(t, N_VGetArrayPointer(y), g);
  return 0;
}

void check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(std::string("BallModel: ") + what + " failed, flag " +
                                         std::to_string(flag));
}

void requireRange(double v, double lo, double hi, const char* field) {
  if (!(v >= lo && v <= hi)) {
    std::ostringstream os;
    os << "BallModelConfig." << field << " = " << v << ": expected a value in [" << lo << ", "
       << hi << "]";
    throw std::invalid_argument(os.str());
  }
}

// Largest travel into an obstacle's neighbourhood per step [m] (see advanceToSeconds).
constexpr double kGrazeTravel = 4e-4;

std::uint32_t auditBit(int guard) {
  switch (guard) {
    case kGuardRobotHalf: return kAuditRobotHalf;
    case kGuardOpponentHalf: return kAuditOpponentHalf;
    case kGuardNet: return kAuditNet;
    case kGuardRacket: return kAuditRacket;
    default: return 0;
  }
}

}  // namespace

proto::BallModelConfig ballConfigFromWorld(const proto::World& w, const proto::BallModelConfig& base) {
  proto::BallModelConfig c = base;
  if (w.has_gravity_mps2()) c.mutable_flight()->set_gravity_mps2(w.gravity_mps2());
  if (w.has_base_height_m()) c.mutable_table()->set_base_height_m(w.base_height_m());
  const proto::Table& t = w.table();
  auto* ct = c.mutable_table();
  if (t.has_length_m()) ct->set_length_m(t.length_m());
  if (t.has_width_m()) ct->set_width_m(t.width_m());
  if (t.has_height_m()) ct->set_height_m(t.height_m());
  if (t.has_distance_m()) ct->set_distance_m(t.distance_m());
  if (t.has_net_height_m()) ct->set_net_height_m(t.net_height_m());
  if (t.has_net_overhang_m()) ct->set_net_overhang_m(t.net_overhang_m());
  const proto::Ball& b = w.ball();
  if (b.has_radius_m()) c.mutable_flight()->set_radius_m(b.radius_m());
  if (b.has_mass_kg()) c.mutable_flight()->set_mass_kg(b.mass_kg());
  if (b.has_table_restitution()) c.mutable_contact()->set_table_restitution(b.table_restitution());
  if (b.has_rest_speed_mps()) c.mutable_contact()->set_rest_speed_mps(b.rest_speed_mps());
  return c;
}

BallParams BallParams::fromConfig(const proto::BallModelConfig& config) {
  const auto& f = config.flight();
  const auto& c = config.contact();
  BallParams p{};
  requireRange(f.gravity_mps2(), 1e-9, 1e3, "flight.gravity_mps2");
  requireRange(f.radius_m(), 1e-4, 1.0, "flight.radius_m");
  requireRange(f.mass_kg(), 1e-6, 10.0, "flight.mass_kg");
  requireRange(f.drag_k_per_m(), 0.0, 10.0, "flight.drag_k_per_m");
  requireRange(f.magnus_k(), 0.0, 1.0, "flight.magnus_k");
  requireRange(f.spin_decay_per_s(), 0.0, 1e3, "flight.spin_decay_per_s");
  requireRange(f.rel_tol(), 1e-15, 1e-2, "flight.rel_tol");
  requireRange(f.abs_tol(), 1e-15, 1e-2, "flight.abs_tol");
  requireRange(f.init_step_s(), 1e-9, 1.0, "flight.init_step_s");
  requireRange(f.max_step_s(), f.init_step_s(), 10.0, "flight.max_step_s");
  p.g_mps2 = f.gravity_mps2();
  p.radius_m = f.radius_m();
  p.mass_kg = f.mass_kg();
  p.drag_k = f.drag_enabled() ? f.drag_k_per_m() : 0.0;
  p.magnus_k = f.magnus_enabled() ? f.magnus_k() : 0.0;
  p.spin_decay = f.spin_decay_per_s();
  p.rel_tol = f.rel_tol();
  p.abs_tol = f.abs_tol();
  p.init_step_s = f.init_step_s();
  p.max_step_s = f.max_step_s();

  const double e_table =
      c.has_table_restitution() ? c.table_restitution() : ittfTableRestitution(p.drag_k);
  requireRange(e_table, 0.0, 1.0, "contact.table_restitution");
  requireRange(c.table_friction(), 0.0, 10.0, "contact.table_friction");
  requireRange(c.racket_restitution(), 0.0, 1.0, "contact.racket_restitution");
  requireRange(c.racket_friction(), 0.0, 10.0, "contact.racket_friction");
  requireRange(c.net_restitution(), 0.0, 1.0, "contact.net_restitution");
  requireRange(c.floor_restitution(), 0.0, 1.0, "contact.floor_restitution");
  requireRange(c.rest_speed_mps(), 0.0, 100.0, "contact.rest_speed_mps");
  requireRange(c.racket_radius_m(), 1e-3, 1.0, "contact.racket_radius_m");
  requireRange(c.racket_thickness_m(), 1e-4, 0.1, "contact.racket_thickness_m");
  const double kShell = 2.0 / 3.0;  // I = (2/3) m r² (thin shell; DeepMind diaginertia 7.2e-7)
  p.table = ImpactLaw{e_table, c.table_friction(), p.radius_m, kShell};
  p.racket = ImpactLaw{c.racket_restitution(), c.racket_friction(), p.radius_m, kShell};
  p.net = ImpactLaw{c.net_restitution(), 0.0, p.radius_m, kShell};
  p.floor = ImpactLaw{c.floor_restitution(), 0.0, p.radius_m, kShell};
  p.rest_speed_mps = c.rest_speed_mps();
  p.disc = RacketDisc{c.racket_radius_m(), c.racket_thickness_m()};
  p.ccd_audit = c.ccd_audit();
  return p;
}

BallModel::BallModel(const proto::BallModelConfig& config, std::string name)
    : ContinuousModel(std::move(name)),
      params_(BallParams::fromConfig(config)),
      table_(TableGeometry::fromConfig(config.table())) {
  auditor_ = std::make_unique<CcdAuditor>(table_, params_.radius_m, params_.disc);
  SUNContext ctx = nullptr;
  check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  sunctx_ = ctx;
  y_ = N_VNew_Serial(9, ctx);
  ytmp_ = N_VNew_Serial(9, ctx);
  if (!y_ || !ytmp_) throw std::runtime_error("BallModel: N_VNew_Serial failed");
  N_VConst(0.0, nv(y_));
  cvode_ = CVodeCreate(CV_ADAMS, ctx);
  if (!cvode_) throw std::runtime_error("BallModel: CVodeCreate failed");
  check(CVodeInit(cvode_, rhsTrampoline, 0.0, nv(y_)), "CVodeInit");
  check(CVodeSetUserData(cvode_, this), "CVodeSetUserData");
  check(CVodeSetErrHandlerFn(cvode_, silentErrHandler, this), "CVodeSetErrHandlerFn");
  check(CVodeSStolerances(cvode_, params_.rel_tol, params_.abs_tol), "CVodeSStolerances");
  SUNNonlinearSolver nls = SUNNonlinSol_FixedPoint(nv(y_), 0, ctx);
  if (!nls) throw std::runtime_error("BallModel: SUNNonlinSol_FixedPoint failed");
  nls_ = nls;
  check(CVodeSetNonlinearSolver(cvode_, nls), "CVodeSetNonlinearSolver");
  check(CVodeRootInit(cvode_, kNumGuards, guardTrampoline), "CVodeRootInit");
  int dir[kNumGuards] = {-1, -1, -1, -1, -1};  // approach only, never separation
  check(CVodeSetRootDirection(cvode_, dir), "CVodeSetRootDirection");
  CVodeSetNoInactiveRootWarn(cvode_);
  // A fixed first step: otherwise it would be sized from tout (engine.md §2.1).
  check(CVodeSetInitStep(cvode_, params_.init_step_s), "CVodeSetInitStep");
  check(CVodeSetMaxStep(cvode_, params_.max_step_s), "CVodeSetMaxStep");
  check(CVodeSetMaxNumSteps(cvode_, 1000000), "CVodeSetMaxNumSteps");
}

BallModel::~BallModel() {
  if (cvode_) CVodeFree(&cvode_);
  if (nls_) SUNNonlinSolFree(static_cast<SUNNonlinearSolver>(nls_));
  if (y_) N_VDestroy(nv(y_));
  if (ytmp_) N_VDestroy(nv(ytmp_));
  if (sunctx_) {
    SUNContext ctx = static_cast<SUNContext>(sunctx_);
    SUNContext_Free(&ctx);
  }
}

int BallModel::rhs(const double* y, double* ydot) const {
  const double vx = y[3], vy = y[4], vz = y[5];
  const double wx = y[6], wy = y[7], wz = y[8];
  const double speed = std::sqrt(vx * vx + vy * vy + vz * vz);
  const double kd = params_.drag_k * speed;
  const double kl = params_.magnus_k;
  ydot[0] = vx;
  ydot[1] = vy;
  ydot[2] = vz;
  ydot[3] = -kd * vx + kl * (wy * vz - wz * vy);
  ydot[4] = -kd * vy + kl * (wz * vx - wx * vz);
  ydot[5] = -params_.g_mps2 - kd * vz + kl * (wx * vy - wy * vx);
  ydot[6] = -params_.spin_decay * wx;
  ydot[7] = -params_.spin_decay * wy;
  ydot[8] = -params_.spin_decay * wz;
  return 0;
}

double BallModel::obstacleGap(const Eigen::Vector3d& p) const {
  return std::min({table_.robot_half.signedDistance(p), table_.opponent_half.signedDistance(p),
                   table_.net.signedDistance(p)}) -
         params_.radius_m;
}

void BallModel::guards(double t_s, const double* y, double* g) const {
  const Eigen::Vector3d p(y[0], y[1], y[2]);
  const double r = params_.radius_m;
  g[kGuardRobotHalf] = table_.robot_half.signedDistance(p) - r;
  g[kGuardOpponentHalf] = table_.opponent_half.signedDistance(p) - r;
  g[kGuardNet] = table_.net.signedDistance(p) - r;
  g[kGuardFloor] = p.z() - table_.z_floor_m - r;
  g[kGuardRacket] = racket_ ? params_.disc.signedDistance(racket_->racketAt(t_s), p) - r : 1.0;
}

proto::Surface BallModel::surfaceOfGuard(int guard) {
  switch (guard) {
    case kGuardRobotHalf: return proto::TABLE_ROBOT_SIDE;
    case kGuardOpponentHalf: return proto::TABLE_OPPONENT_SIDE;
    case kGuardNet: return proto::NET;
    case kGuardFloor: return proto::FLOOR;
    case kGuardRacket: return proto::RACKET;
    default: return proto::SURFACE_UNSPECIFIED;
  }
}

void BallModel::reinit(double t_s, const double* y) {
  double* s = N_VGetArrayPointer(nv(y_));
  for (int i = 0; i < 9; ++i) s[i] = y[i];
  // Keeps tolerances, roots and their directions, the initial and maximum step.
  check(CVodeReInit(cvode_, t_s, nv(y_)), "CVodeReInit");
  t_reset_s_ = t_s;
  for (int i = 0; i < 9; ++i) y_reset_[i] = y[i];
  t_n_s_ = t_s;
  t_audited_s_ = t_s;
  p_audited_ = Eigen::Vector3d(y[0], y[1], y[2]);
  held_.reset();
}

void BallModel::launch(double t_s, const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
                       const Eigen::Vector3d& w_W) {
  if (!p_W.allFinite() || !v_W.allFinite() || !w_W.allFinite()) {
    throw std::invalid_argument("BallModel::launch: non-finite initial state");
  }
  const double y[9] = {p_W.x(), p_W.y(), p_W.z(), v_W.x(), v_W.y(), v_W.z(),
                       w_W.x(), w_W.y(), w_W.z()};
  reinit(t_s, y);
  exists_ = true;
  flying_ = true;
  history_.clear();
}

void BallModel::clear() {
  exists_ = false;
  flying_ = false;
  held_.reset();
  history_.clear();
  unpublished_.clear();
}

BallState BallModel::stateAt(double t_s) const {
  auto fromArray = [](const double* y) {
    BallState s;
    s.p_W = Eigen::Vector3d(y[0], y[1], y[2]);
    s.v_W = Eigen::Vector3d(y[3], y[4], y[5]);
    s.w_W = Eigen::Vector3d(y[6], y[7], y[8]);
    return s;
  };
  auto outOfRange = [&](const char* why) {
    std::ostringstream os;
    os.precision(17);
    os << "BallModel::stateAt(" << t_s << "): " << why << " (last reset " << t_reset_s_
       << " s, integrator at " << t_n_s_ << " s)";
    return std::out_of_range(os.str());
  };
  if (!exists_) throw outOfRange("no ball");
  if (t_s < t_reset_s_) throw outOfRange("before the last reset");
  if (!flying_ || t_s == t_reset_s_) return fromArray(y_reset_);
  if (held_ && t_s > held_->t_s) throw outOfRange("after a contact not yet reached by the engine");
  if (held_ && t_s == held_->t_s) return fromArray(held_->y);
  if (t_s > t_n_s_) throw outOfRange("ahead of the integrator");
  if (CVodeGetDky(cvode_, t_s, 0, nv(ytmp_)) != CV_SUCCESS) {
    throw outOfRange("outside the integrator's last step");
  }
  return fromArray(N_VGetArrayPointer(nv(ytmp_)));
}

double BallModel::interpolationStart() const {
  if (!flying_) return t_reset_s_;
  sunrealtype hu = 0.0;
  CVodeGetLastStep(cvode_, &hu);
  return std::max(t_reset_s_, t_n_s_ - hu);
}

void BallModel::auditStep(double ta, double tb, std::uint32_t root_bit) {
  if (!params_.ccd_audit || !(tb > ta)) return;
  AuditStep s;
  s.ta_s = ta;
  s.tb_s = tb;
  s.p_a = p_audited_;
  const double tm = 0.5 * (ta + tb);
  check(CVodeGetDky(cvode_, tm, 0, nv(ytmp_)), "CVodeGetDky (audit)");
  const double* ym = N_VGetArrayPointer(nv(ytmp_));
  s.p_mid = Eigen::Vector3d(ym[0], ym[1], ym[2]);
  if (held_ && held_->t_s == tb) {
    s.p_b = Eigen::Vector3d(held_->y[0], held_->y[1], held_->y[2]);
  } else {
    check(CVodeGetDky(cvode_, tb, 0, nv(ytmp_)), "CVodeGetDky (audit)");
    s.p_b = Eigen::Vector3d(ym[0], ym[1], ym[2]);
  }
  if (racket_) {
    s.has_racket = true;
    s.r_a = racket_->racketAt(ta);
    s.r_mid = racket_->racketAt(tm);
    s.r_b = racket_->racketAt(tb);
  }
  s.root_at_tb = root_bit;
  auditor_->audit(s);
  t_audited_s_ = tb;
  p_audited_ = s.p_b;
}

Advance BallModel::advanceToSeconds(double tf) {
  for (;;) {
    if (!flying_) return {};
    if (held_) {
      if (held_->t_s <= tf) {
        const double t = held_->t_s;
        applyHeld();
        return Advance{true, t, history_.back().id};
      }
      return {};
    }
    if (t_n_s_ >= tf) return {};
    // One integrator step. Its end is set by error control, the maximum step, the racket's
    // horizon and the proximity of obstacles only -- never by tf, so observers cannot move it.
    // A stop time is set before every step (CVODE 6.4.1 clears it once reached, and a
    // stale one would lie behind the next step).
    double t_stop = t_n_s_ + 1e3;
    const BallState b = stateAt(t_n_s_);
    // CVODE sees a guard's sign only at step ends: a ball that enters and leaves an edge of
    // the table or the net inside one step would be missed. Near an obstacle the step is
    // therefore cut so that the ball moves at most (distance + kGrazeTravel) relative to it:
    // then a contact missed inside a step is a graze no deeper than
    // kGrazeTravel² / (8 r) ≈ 1e-6 m, the FCL audit's tolerance. Deterministic: it depends
    // on the state only.
    const double a_max = params_.g_mps2 + params_.drag_k * b.v_W.squaredNorm() +
                         params_.magnus_k * b.w_W.norm() * b.v_W.norm();
    auto limitStep = [&](double gap, double speed) {
      const double reach = std::max(gap, 0.0) + kGrazeTravel;
      const double v = speed + a_max * params_.max_step_s;
      if (v * params_.max_step_s > reach) t_stop = std::min(t_stop, t_n_s_ + reach / v);
    };
    limitStep(obstacleGap(b.p_W), b.v_W.norm());
    if (racket_) {
      const double horizon = racket_->horizonSeconds();
      if (!(horizon > t_n_s_)) {
        std::ostringstream os;
        os.precision(17);
        os << "BallModel: racket horizon " << horizon << " s is not ahead of the ball at "
           << t_n_s_ << " s; advance the racket's source before the ball";
        throw std::logic_error(os.str());
      }
      t_stop = std::min(t_stop, horizon);
      // The same rule relative to the racket, which may be fast: a swing at 10 m/s could
      // otherwise pass through the ball inside one step (tunnelling).
      const RacketState rs = racket_->racketAt(t_n_s_);
      const double d = params_.disc.signedDistance(rs, b.p_W) - params_.radius_m;
      const double v_rel = (b.v_W - rs.v_W_center).norm() +
                           rs.w_W.norm() * params_.disc.radius_m + 1.0;
      limitStep(d, v_rel);
    }
    check(CVodeSetStopTime(cvode_, t_stop), "CVodeSetStopTime");
    double t_ret = 0.0;
    const int flag = CVode(cvode_, t_n_s_ + 1.0, nv(y_), &t_ret, CV_ONE_STEP);
    ++steps_;
    if (flag < 0) {
      // Defined recovery: the ball is frozen at the last good state and counted.
      warn(BallWarning::kIntegratorFailure);
      const BallState s = stateAt(t_n_s_);
      const double y[9] = {s.p_W.x(), s.p_W.y(), s.p_W.z(), 0, 0, 0, 0, 0, 0};
      t_reset_s_ = t_n_s_;
      for (int i = 0; i < 9; ++i) y_reset_[i] = y[i];
      flying_ = false;
      continue;
    }
    sunrealtype t_cur = 0.0;
    CVodeGetCurrentTime(cvode_, &t_cur);
    t_n_s_ = t_cur;
    if (flag == CV_ROOT_RETURN) {
      int found[kNumGuards] = {};
      CVodeGetRootInfo(cvode_, found);
      int guard = -1;
      for (int i = 0; i < kNumGuards && guard < 0; ++i) {
        if (found[i] != 0) guard = i;
      }
      Held h{};
      h.t_s = t_ret;
      h.guard = guard;
      const double* y = N_VGetArrayPointer(nv(y_));
      for (int i = 0; i < 9; ++i) h.y[i] = y[i];
      held_ = h;
      auditStep(t_audited_s_, t_ret, auditBit(guard));
    } else {
      auditStep(t_audited_s_, t_n_s_, 0);
    }
  }
}

Advance BallModel::advanceTo(TimeNs frontier_ns) { return advanceToSeconds(nsToSeconds(frontier_ns)); }

void BallModel::applyHeld() {
  const Held h = *held_;
  held_.reset();
  const double r = params_.radius_m;
  const Eigen::Vector3d p(h.y[0], h.y[1], h.y[2]);
  const Eigen::Vector3d v(h.y[3], h.y[4], h.y[5]);
  const Eigen::Vector3d w(h.y[6], h.y[7], h.y[8]);

  // Closest surface point q, normal n towards the ball, surface velocity at q.
  Eigen::Vector3d q, n, v_surf = Eigen::Vector3d::Zero();
  const ImpactLaw* law = &params_.floor;
  switch (h.guard) {
    case kGuardRobotHalf:
    case kGuardOpponentHalf: {
      const Box& b = h.guard == kGuardRobotHalf ? table_.robot_half : table_.opponent_half;
      q = b.closestPoint(p);
      n = b.outwardNormal(p);
      law = &params_.table;
      break;
    }
    case kGuardNet:
      q = table_.net.closestPoint(p);
      n = table_.net.outwardNormal(p);
      law = &params_.net;
      break;
    case kGuardRacket: {
      const RacketState rs = racket_->racketAt(h.t_s);
      params_.disc.closest(rs, p, q, n);
      v_surf = rs.pointVelocity(q);
      law = &params_.racket;
      break;
    }
    case kGuardFloor:
    default:
      q = Eigen::Vector3d(p.x(), p.y(), table_.z_floor_m);
      n = Eigen::Vector3d::UnitZ();
      break;
  }
  // Snap onto the guard: exactly one radius from the surface along the normal.
  Eigen::Vector3d p_snap = q + r * n;
  if (h.guard == kGuardFloor) p_snap.z() = table_.z_floor_m + r;
  if ((h.guard == kGuardRobotHalf || h.guard == kGuardOpponentHalf) && n.z() == 1.0) {
    p_snap.z() = table_.z_top_m + r;
  }
  const ImpactResult out = applyImpact(v, w, n, v_surf, *law);

  ContactRecord rec;
  rec.id = next_id_++;
  rec.t_s = h.t_s;
  rec.surface = surfaceOfGuard(h.guard);
  rec.p_W = p_snap;
  rec.v_in_W = v;
  rec.w_in_W = w;
  rec.v_out_W = out.v_W;
  rec.w_out_W = out.w_W;
  const bool support = (h.guard != kGuardNet && h.guard != kGuardRacket) && n.z() > 0.5;
  rec.at_rest = support && std::abs(n.dot(out.v_W - v_surf)) < params_.rest_speed_mps;
  if (rec.at_rest) {
    rec.v_out_W.setZero();
    rec.w_out_W.setZero();
  }
  const double y[9] = {p_snap.x(),      p_snap.y(),      p_snap.z(),
                       rec.v_out_W.x(), rec.v_out_W.y(), rec.v_out_W.z(),
                       rec.w_out_W.x(), rec.w_out_W.y(), rec.w_out_W.z()};
  reinit(h.t_s, y);
  if (rec.at_rest) flying_ = false;
  history_.push_back(rec);
  unpublished_.push_back(rec);
}

void BallModel::declare(Wiring& wiring) {
  wiring.declareType(kContactTopic, proto::BallContact::descriptor()->full_name());
}

void BallModel::onTrialStart(EngineContext& /*ctx*/) {
  clear();
  t_reset_s_ = 0.0;
  t_n_s_ = 0.0;
  next_id_ = 0;
}

void BallModel::onStateEvent(EngineContext& ctx, const Advance& event) {
  for (auto it = unpublished_.begin(); it != unpublished_.end(); ++it) {
    if (it->id != event.event_id) continue;
    proto::BallContact m;
    m.set_t_s(it->t_s);
    m.set_surface(it->surface);
    m.set_px(it->p_W.x());
    m.set_py(it->p_W.y());
    m.set_pz(it->p_W.z());
    m.set_vx_in(it->v_in_W.x());
    m.set_vy_in(it->v_in_W.y());
    m.set_vz_in(it->v_in_W.z());
    m.set_vx_out(it->v_out_W.x());
    m.set_vy_out(it->v_out_W.y());
    m.set_vz_out(it->v_out_W.z());
    m.set_at_rest(it->at_rest);
    unpublished_.erase(it);
    ctx.publish(kContactTopic, m);
    return;
  }
}

void BallModel::hashState(Sha256& h) const {
  h.updateU64((exists_ ? 1u : 0u) | (flying_ ? 2u : 0u));
  h.updateDouble(t_reset_s_);
  for (double v : y_reset_) h.updateDouble(v);
  h.updateU64(next_id_);
}

}  // namespace ttsim::ball
