#include "models/arm/sim_arm.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "models/arm/arm_params.h"
#include "models/arm/trajectory.h"

namespace ttsim::arm {
namespace {

// A fixed desired state (the per-tick setpoints of proto::ArmCommand TRACK).
class SetpointTrajectory final : public JointTrajectory {
 public:
  SetpointTrajectory(double t_s, const Vector7d& q, const Vector7d& qd, const Vector7d& qdd)
      : t_(t_s), q_(q), qd_(qd), qdd_(qdd) {}
  void evaluate(double, Vector7d& q, Vector7d& qd, Vector7d& qdd) const override {
    q = q_;
    qd = qd_;
    qdd = qdd_;
  }
  double startTime_s() const override { return t_; }
  double endTime_s() const override { return t_; }

 private:
  double t_;
  Vector7d q_, qd_, qdd_;
};

bool readVector(const google::protobuf::RepeatedField<double>& f, Vector7d& out) {
  if (f.size() == 0) {
    out.setZero();
    return true;
  }
  if (f.size() != kDof) return false;
  for (int i = 0; i < kDof; ++i) out[i] = f.Get(i);
  return out.allFinite();
}

}  // namespace

proto::ArmStop toProto(const StopRecord& s) {
  static_assert(static_cast<int>(StopReason::kBadCommand) == proto::ARM_STOP_BAD_COMMAND,
                "StopReason must mirror proto::ArmStopReason");
  proto::ArmStop p;
  p.set_t_s(s.t_s);
  p.set_reason(static_cast<proto::ArmStopReason>(s.reason));
  p.set_text(s.text);
  return p;
}

SimArmConfig SimArmConfig::defaults() {
  SimArmConfig c;
  c.params = wam7wParams();
  return c;
}

SimulatedArm::SimulatedArm(std::string name, SimArmConfig config)
    : ContinuousModel(std::move(name)),
      config_((validateArmParams(config.params), std::move(config))),
      plant_(std::make_unique<WamPlant>(config_.params, config_.plant)),
      controller_(config_.params, config_.feed_forward,
                  config_.compensate_friction ? config_.plant.friction_smoothing_radps : 0.0,
                  config_.plant.cable_transmission),
      guard_(std::make_unique<TableGuard>(config_.params, config_.table)),
      chain_(config_.params),
      grid_(static_cast<std::uint64_t>(config_.params.control_rate_hz()), 1, 0) {
  const auto& p = config_.params;
  for (int i = 0; i < kDof; ++i) {
    q_rest_[i] = p.rest_q_rad(i);
    q_min_[i] = p.joint(i).q_min_rad();
    q_max_[i] = p.joint(i).q_max_rad();
    qd_max_[i] = p.joint(i).velocity_max_radps();
    qdd_max_[i] = p.joint(i).acceleration_max_radps2();
    joint_names_.push_back(p.joint(i).name());
  }
  const auto& rk = p.racket();
  p_7R_ = {rk.center_in_flange_m().x(), rk.center_in_flange_m().y(), rk.center_in_flange_m().z()};
  n_7R_ = Eigen::Vector3d(rk.normal_in_flange().x(), rk.normal_in_flange().y(),
                          rk.normal_in_flange().z()).normalized();
  if (!(config_.guard_preview_s >= 0.0)) {
    throw std::invalid_argument("SimArmConfig.guard_preview_s must be >= 0");
  }
  resetTrial(config_.initial_q_rad.allFinite() ? config_.initial_q_rad : q_rest_);
}

SimulatedArm::~SimulatedArm() = default;

bool SimulatedArm::withinLimits(const Vector7d& q, double margin) const {
  return ((q.array() >= q_min_.array() + margin) && (q.array() <= q_max_.array() - margin)).all();
}

// ---------------------------------------------------------------- engine model
void SimulatedArm::declare(Wiring& wiring) {
  if (config_.command_topic.empty()) return;
  wiring.subscribe<proto::ArmCommand>(
      config_.command_topic, 0,
      std::function<void(EngineContext&, const proto::ArmCommand&)>(
          [this](EngineContext& ctx, const proto::ArmCommand& c) {
            Vector7d q, qd, qdd, tau;
            switch (c.mode()) {
              case proto::ArmCommand::HOLD:
                commandHold();
                return;
              case proto::ArmCommand::TRACK:
                if (c.q_rad_size() == kDof && readVector(c.q_rad(), q) &&
                    readVector(c.qd_radps(), qd) && readVector(c.qdd_radps2(), qdd)) {
                  commandTrajectory(
                      std::make_shared<SetpointTrajectory>(ctx.nowSeconds(), q, qd, qdd));
                  return;
                }
                break;
              case proto::ArmCommand::TORQUE:
                if (c.torque_nm_size() == kDof && readVector(c.torque_nm(), tau)) {
                  commandTorque(tau);
                  return;
                }
                break;
              case proto::ArmCommand::RETURN_TO_REST:
                pending_.returnToRest();
                return;
              default:
                break;
            }
            stops_.push_back({ctx.nowSeconds(), StopReason::kBadCommand,
                              "arm command refused: mode " + std::to_string(c.mode()) +
                                  " needs 7 finite values per vector"});
          }));
}

void SimulatedArm::onTrialStart(EngineContext& ctx) {
  resetTrial(config_.initial_q_rad.allFinite() ? config_.initial_q_rad : q_rest_);
  ctx.schedulePeriodic(grid_.rateNum(), grid_.rateDen(), 0, Phase::kActuate,
                       [this](EngineContext& c) {
                         const TimeNs now = c.now();
                         if (t_ns_ < now) advanceTo(now);  // not expected: the engine advances first
                         if (t_ns_ != now) {
                           throw std::logic_error("SimulatedArm: control tick at " +
                                                  std::to_string(now) + " ns but the arm is at " +
                                                  std::to_string(t_ns_) + " ns");
                         }
                         controlTick();
                       });
}

void SimulatedArm::onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) {
  for (const auto& s : stops_) *record.add_arm_stop() = toProto(s);
  ctx.reportMetric("stops", static_cast<double>(stops_.size()));
  ctx.reportMetric("first_stop_reason",
                   stops_.empty() ? 0.0 : static_cast<double>(stops_.front().reason));
  ctx.reportMetric("min_table_distance_m", min_table_distance_m_);
  ctx.reportMetric("saturated_ticks", static_cast<double>(loop_.saturated_ticks));
  ctx.reportMetric("missed_ticks", static_cast<double>(loop_.missed_ticks));
  ctx.reportMetric("skipped_periods", static_cast<double>(plant_->stats().skipped));
}

Advance SimulatedArm::advanceTo(TimeNs frontier_ns) {
  while (t_ns_ < frontier_ns) advancePeriod();
  return {};
}

void SimulatedArm::hashState(Sha256& h) const {
  h.updateI64(t_ns_);
  for (int i = 0; i < kDof; ++i) {
    h.updateDouble(plant_->q()[i]);
    h.updateDouble(plant_->qd()[i]);
    h.updateDouble(plant_->torque()[i]);
  }
  h.updateU64(static_cast<std::uint64_t>(mode_));
}

// ---------------------------------------------------------------- commands
bool SimulatedArm::commandTrajectory(std::shared_ptr<const JointTrajectory> trajectory,
                                     double t_hit_s) {
  if (!trajectory) throw std::invalid_argument("SimulatedArm::commandTrajectory: null trajectory");
  std::string why;
  if (!plannedHitInside(*trajectory, t_hit_s, q_min_, q_max_, &joint_names_, "", &why)) {
    stops_.push_back({nsToSeconds(t_ns_), StopReason::kPlannedJointLimit, why});
    return false;
  }
  pending_.track(std::move(trajectory));
  return true;
}

void SimulatedArm::commandHold() { pending_.hold(); }

void SimulatedArm::commandTorque(const Eigen::Ref<const Vector7d>& torque) {
  if (!torque.allFinite()) {
    stops_.push_back({nsToSeconds(t_ns_), StopReason::kBadCommand,
                      "torque command refused: not finite; holding"});
    commandHold();
    return;
  }
  pending_.applyTorque(torque);
}

ArmState SimulatedArm::state() const {
  ArmState s;
  s.t_s = nsToSeconds(t_ns_);
  s.q_rad = plant_->q();
  s.qd_radps = plant_->qd();
  s.torque_Nm = plant_->torque();
  s.mode = mode_;
  s.faults = faults_;
  return s;
}

// ---------------------------------------------------------------- the loop
void SimulatedArm::resetTrial(const Eigen::Ref<const Vector7d>& q0) {
  if (!q0.allFinite() || !withinLimits(q0)) {
    throw std::invalid_argument("SimulatedArm: initial configuration outside the joint limits");
  }
  plant_->reset(q0, Vector7d::Zero());
  t_ns_ = 0;
  k_ = 0;
  latched_ = false;
  at_rest_ = false;
  mode_ = ArmMode::kHold;
  faults_ = kFaultNone;
  hold_q_ = q0;
  q_d_ = q0;
  qd_d_.setZero();
  qdd_d_.setZero();
  torque_cmd_.setZero();
  trajectory_.reset();
  pending_.clear();
  tp_ns_ = t0_ns_ = t1_ns_ = 0;
  racket_memo_size_ = racket_memo_next_ = 0;
  qp_ = q0_ = q1_ = q0;
  qdp_.setZero();
  qd0_.setZero();
  qd1_.setZero();
  stops_.clear();
  loop_ = ArmLoopStats{};
  min_table_distance_m_ = std::numeric_limits<double>::infinity();
}

bool SimulatedArm::nextStateViolates(const Vector7d& q, const Vector7d& qd,
                                     std::string& text) const {
  for (int i = 0; i < kDof; ++i) {
    const bool pos = !(q[i] >= q_min_[i] && q[i] <= q_max_[i]);
    const bool vel = !(std::abs(qd[i]) <= qd_max_[i]);
    if (!pos && !vel) continue;
    std::ostringstream os;
    os.precision(6);
    os << "next desired state of joint " << i + 1 << " (" << config_.params.joint(i).name()
       << ") violates its limit: ";
    if (pos) {
      os << "q = " << q[i] << " rad outside [" << q_min_[i] << ", " << q_max_[i] << "]";
    } else {
      os << "|qd| = " << std::abs(qd[i]) << " rad/s above " << qd_max_[i];
    }
    text = os.str();
    return true;
  }
  return false;
}

void SimulatedArm::stop(StopReason reason, const std::string& text) {
  stops_.push_back({nsToSeconds(t_ns_), reason, text});
  faults_ |= kFaultStopped;
}

void SimulatedArm::startReturnToRest(const std::string& text) {
  stop(StopReason::kTableProximity, text);
  mode_ = ArmMode::kReturnToRest;
  trajectory_ = std::make_shared<StopAndReturnTrajectory>(
      nsToSeconds(t_ns_), plant_->q(), plant_->qd(), qdd_max_, q_rest_,
      config_.params.return_to_rest_s());
}

double SimulatedArm::tableDistance(const Vector7d* q, int* which) {
  std::array<Eigen::Isometry3d, 8> X_W;
  if (q) {
    chain_.frames(*q, X_W);
  } else {
    plant_->currentLinkFrames(X_W);
  }
  // Exact distances are needed only below the stop distance: a lower bound above it
  // already clears the check.
  const TableDistance d = guard_->minDistance(X_W, config_.params.table_stop_distance_m());
  if (d.exact) ++loop_.guard_exact_checks;
  if (which) *which = d.geometry;
  return d.distance_m;
}

void SimulatedArm::controlTick() {
  ++loop_.ticks;
  const double t = nsToSeconds(t_ns_);
  const double period = plant_->period_s();
  const Vector7d q = plant_->q();
  const Vector7d qd = plant_->qd();
  faults_ &= kFaultStopped;

  // 1. A pending command takes effect now (none during a safety return to rest).
  if (pending_.pending() && mode_ != ArmMode::kReturnToRest) {
    switch (pending_.mode()) {
      case ArmMode::kHold:
        mode_ = ArmMode::kHold;
        hold_q_ = q;
        break;
      case ArmMode::kTrack:
        mode_ = ArmMode::kTrack;
        trajectory_ = pending_.trajectory();
        break;
      case ArmMode::kTorque:
        mode_ = ArmMode::kTorque;
        torque_cmd_ = pending_.torque_Nm();
        break;
      case ArmMode::kReturnToRest:
        mode_ = ArmMode::kReturnToRest;
        trajectory_ = std::make_shared<StopAndReturnTrajectory>(
            t, q, qd, qdd_max_, q_rest_, config_.params.return_to_rest_s());
        break;
      case ArmMode::kStopped:
        break;
    }
    faults_ &= ~kFaultStopped;
  }
  pending_.clear();

  // 2. The desired state, and the paper's test of the next desired state.
  switch (mode_) {
    case ArmMode::kTrack: {
      trajectory_->evaluate(t, q_d_, qd_d_, qdd_d_);
      Vector7d qn, qdn, qddn;
      trajectory_->evaluate(t + period, qn, qdn, qddn);
      std::string text;
      if (nextStateViolates(qn, qdn, text)) {
        stop(StopReason::kNextJointLimit, text);
        mode_ = ArmMode::kStopped;
        trajectory_.reset();
        hold_q_ = q;
        q_d_ = q;
        qd_d_.setZero();
        qdd_d_.setZero();
      }
      break;
    }
    case ArmMode::kReturnToRest:
      trajectory_->evaluate(t, q_d_, qd_d_, qdd_d_);
      if (t >= trajectory_->endTime_s()) {
        mode_ = ArmMode::kHold;
        hold_q_ = q_d_;
        trajectory_.reset();
      }
      break;
    case ArmMode::kHold:
    case ArmMode::kStopped:
      q_d_ = hold_q_;
      qd_d_.setZero();
      qdd_d_.setZero();
      break;
    case ArmMode::kTorque:
      break;
  }

  // 3. Table proximity, at the measured configuration and the desired one ahead. Skipped
  // when the arm provably did not move since the last check.
  const bool resting = at_rest_ && (qd.array() == 0.0).all();
  if (config_.table_guard && mode_ != ArmMode::kReturnToRest && !resting) {
    // No strings are built unless the arm stops: this runs at every tick.
    int which = -1;
    double d = tableDistance(nullptr, &which);
    min_table_distance_m_ = std::min(min_table_distance_m_, d);
    bool ahead = false;
    if (mode_ == ArmMode::kTrack && config_.guard_preview_s > 0.0) {
      Vector7d qp, qdp, qddp;
      trajectory_->evaluate(t + config_.guard_preview_s, qp, qdp, qddp);
      int which_p = -1;
      const double dp = tableDistance(&qp, &which_p);
      if (dp < d) {
        d = dp;
        which = which_p;
        ahead = true;
      }
    }
    if (d < config_.params.table_stop_distance_m()) {
      std::ostringstream os;
      os.precision(6);
      os << "table proximity: " << (which >= 0 ? guard_->geometryName(which) : "?") << " " << d
         << " m from the table ("
         << (ahead ? "desired configuration " + std::to_string(config_.guard_preview_s) + " s ahead"
                   : std::string("measured configuration"))
         << "), below " << config_.params.table_stop_distance_m()
         << " m; stopping and returning to rest";
      startReturnToRest(os.str());
      trajectory_->evaluate(t, q_d_, qd_d_, qdd_d_);
    }
  }

  // 4. The torque, held until the next tick.
  Vector7d tau;
  bool saturated;
  if (mode_ == ArmMode::kTorque) {
    tau = torque_cmd_;
    saturated = controller_.saturate(tau);
  } else {
    saturated = controller_.compute(*plant_, q, qd, q_d_, qd_d_, qdd_d_, tau);
  }
  plant_->setTorque(tau);
  if (saturated) {
    faults_ |= kFaultTorqueSaturated;
    ++loop_.saturated_ticks;
  }

  // 5. Provably at rest: zero velocity exactly at the hold position, unsaturated, so the
  // PD terms vanish and the torque is exactly the gravity torque at q.
  at_rest_ = config_.skip_at_rest && (mode_ == ArmMode::kHold || mode_ == ArmMode::kStopped) &&
             !saturated && (qd.array() == 0.0).all() && (q.array() == q_d_.array()).all();
  latched_ = true;
}

void SimulatedArm::advancePeriod() {
  if (!latched_) {
    faults_ |= kFaultMissedTick;
    ++loop_.missed_ticks;
  }
  racket_memo_size_ = racket_memo_next_ = 0;
  tp_ns_ = t0_ns_;
  qp_ = q0_;
  qdp_ = qd0_;
  t0_ns_ = t_ns_;
  q0_ = plant_->q();
  qd0_ = plant_->qd();
  if (at_rest_) {
    plant_->skipPeriod();
  } else {
    plant_->stepPeriod();
  }
  ++k_;
  t_ns_ = grid_.time(k_);
  t1_ns_ = t_ns_;
  q1_ = plant_->q();
  qd1_ = plant_->qd();
  latched_ = false;
}

RacketState SimulatedArm::racketAt(double t_s) const {
  const double tp = nsToSeconds(tp_ns_), t1 = nsToSeconds(t1_ns_);
  if (t_s < tp - 1e-9 || t_s > t1 + 1e-9) {
    throw std::out_of_range("SimulatedArm::racketAt: t = " + std::to_string(t_s) +
                            " s outside the last two steps [" + std::to_string(tp) + ", " +
                            std::to_string(t1) + "] s");
  }
  for (int i = 0; i < racket_memo_size_; ++i) {
    if (racket_memo_[i].t_s == t_s) return racket_memo_[i].racket;
  }
  const RacketState r = racketInWindow(t_s);
  racket_memo_[racket_memo_next_] = RacketMemo{t_s, r};
  racket_memo_next_ = (racket_memo_next_ + 1) % static_cast<int>(racket_memo_.size());
  racket_memo_size_ = std::min(racket_memo_size_ + 1, static_cast<int>(racket_memo_.size()));
  return r;
}

RacketState SimulatedArm::racketInWindow(double t_s) const {
  const double tp = nsToSeconds(tp_ns_), t0 = nsToSeconds(t0_ns_), t1 = nsToSeconds(t1_ns_);
  // The step containing t_s: the last one, or the one before it.
  const bool previous = t_s < t0 && t0_ns_ > tp_ns_;
  const double a = previous ? tp : t0, b = previous ? t0 : t1;
  const Vector7d& qa = previous ? qp_ : q0_;
  const Vector7d& qda = previous ? qdp_ : qd0_;
  const Vector7d& qb = previous ? q0_ : q1_;
  const Vector7d& qdb = previous ? qd0_ : qd1_;
  if (b == a) return racketFromJoints(qb, qdb);
  // Cubic Hermite in joint space between the step's end states (C¹ across steps).
  const double h = b - a;
  const double s = std::min(1.0, std::max(0.0, (t_s - a) / h));
  const double s2 = s * s, s3 = s2 * s;
  const Vector7d q = (2 * s3 - 3 * s2 + 1) * qa + (s3 - 2 * s2 + s) * h * qda +
                     (-2 * s3 + 3 * s2) * qb + (s3 - s2) * h * qdb;
  const Vector7d qd = (6 * s2 - 6 * s) / h * qa + (3 * s2 - 4 * s + 1) * qda +
                      (-6 * s2 + 6 * s) / h * qb + (3 * s2 - 2 * s) * qdb;
  return racketFromJoints(q, qd);
}

RacketState SimulatedArm::racketFromJoints(const Vector7d& q, const Vector7d& qd) const {
  // The DH chain's frames (WamPlant's bodies to 1e-12, ~20x cheaper than realizing a
  // Simbody state) and the geometric Jacobian: joint i turns about z_{i-1} through o_{i-1}.
  std::array<Eigen::Isometry3d, 8> X;
  chain_.frames(q, X);
  RacketState r;
  r.p_W_m = X[7] * p_7R_;
  r.n_W = X[7].linear() * n_7R_;
  r.v_W_mps.setZero();
  r.w_W_radps.setZero();
  for (int i = 0; i < kDof; ++i) {
    const Eigen::Vector3d z = X[i].linear().col(2);
    r.v_W_mps += qd[i] * z.cross(r.p_W_m - X[i].translation());
    r.w_W_radps += qd[i] * z;
  }
  return r;
}

}  // namespace ttsim::arm
