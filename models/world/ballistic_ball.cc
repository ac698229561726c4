#include "models/world/ballistic_ball.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace ttsim::models {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// Descending root of z0 + vz·τ − ½gτ² = zc, or +inf if the ball never gets down to zc.
double descendingRoot(double z0, double vz, double g, double zc) {
  const double disc = vz * vz + 2.0 * g * (z0 - zc);
  if (disc < 0.0) return kInf;
  const double tau = (vz + std::sqrt(disc)) / g;
  return tau >= 0.0 ? tau : kInf;
}
}  // namespace

BallisticBall::BallisticBall(std::string name, const proto::World& world)
    : ContinuousModel(std::move(name)),
      geo_(TableGeometry::fromWorld(world)),
      g_(world.gravity_mps2()),
      radius_(world.ball().radius_m()),
      restitution_(world.ball().table_restitution()),
      rest_speed_(world.ball().rest_speed_mps()) {}

void BallisticBall::onTrialStart(EngineContext&) {
  mode_ = Mode::kIdle;
  t_ = 0.0;
  t0_ = 0.0;
  p0_ = v0_ = Vec3{};
  next_t_ = kInf;
  pending_.clear();
}

void BallisticBall::launch(double t_s, const Vec3& p_W_m, const Vec3& v_W_mps) {
  if (t_s < t_) throw std::logic_error("BallisticBall::launch in the past");
  mode_ = Mode::kFlight;
  t_ = t_s;
  t0_ = t_s;
  p0_ = p_W_m;
  v0_ = v_W_mps;
  planNextContact();
}

BallisticBall::Vec3 BallisticBall::position(double t_s) const {
  if (mode_ != Mode::kFlight) return p0_;
  const double tau = t_s - t0_;
  return {p0_[0] + v0_[0] * tau, p0_[1] + v0_[1] * tau, p0_[2] + v0_[2] * tau - 0.5 * g_ * tau * tau};
}

BallisticBall::Vec3 BallisticBall::velocity(double t_s) const {
  if (mode_ != Mode::kFlight) return {0.0, 0.0, 0.0};
  return {v0_[0], v0_[1], v0_[2] - g_ * (t_s - t0_)};
}

void BallisticBall::planNextContact() {
  next_t_ = kInf;
  next_surface_ = proto::SURFACE_UNSPECIFIED;
  // Table top: only if the ball is above it now.
  const double z_table = geo_.z_top_m + radius_;
  if (p0_[2] >= z_table) {
    const double tau = descendingRoot(p0_[2], v0_[2], g_, z_table);
    // A ball leaving the surface upwards has tau = 0 as a root of a zero-height start;
    // only strictly later contacts count.
    if (std::isfinite(tau) && tau > 0.0) {
      const double x = p0_[0] + v0_[0] * tau, y = p0_[1] + v0_[1] * tau;
      if (geo_.onTable(x, y)) {
        next_t_ = t0_ + tau;
        next_surface_ = y >= geo_.y_net_m ? proto::TABLE_ROBOT_SIDE : proto::TABLE_OPPONENT_SIDE;
        return;
      }
    }
  }
  const double tau = descendingRoot(p0_[2], v0_[2], g_, geo_.z_floor_m + radius_);
  if (std::isfinite(tau)) {
    next_t_ = t0_ + tau;
    next_surface_ = proto::FLOOR;
  }
}

Advance BallisticBall::advanceTo(TimeNs frontier_ns) {
  const double tf = nsToSeconds(frontier_ns);
  if (mode_ != Mode::kFlight || next_t_ > tf) {
    if (tf > t_) t_ = tf;
    return {};
  }
  // Contact at next_t_: evaluate the incoming state, snap onto the surface, apply the law.
  const double tc = next_t_;
  Vec3 p = position(tc);
  const Vec3 v_in = velocity(tc);
  Vec3 v_out = v_in;
  const bool floor = next_surface_ == proto::FLOOR;
  p[2] = (floor ? geo_.z_floor_m : geo_.z_top_m) + radius_;
  bool rest = floor;
  if (!floor) {
    v_out[2] = -restitution_ * v_in[2];
    rest = v_out[2] < rest_speed_;
  }
  if (rest) v_out = {0.0, 0.0, 0.0};

  proto::BallContact& c = pending_.emplace_back();
  c.set_t_s(tc);
  c.set_surface(next_surface_);
  c.set_px(p[0]);
  c.set_py(p[1]);
  c.set_pz(p[2]);
  c.set_vx_in(v_in[0]);
  c.set_vy_in(v_in[1]);
  c.set_vz_in(v_in[2]);
  c.set_vx_out(v_out[0]);
  c.set_vy_out(v_out[1]);
  c.set_vz_out(v_out[2]);
  c.set_at_rest(rest);

  t_ = tc;
  t0_ = tc;
  p0_ = p;
  v0_ = v_out;
  if (rest) {
    mode_ = Mode::kRest;
    next_t_ = kInf;
  } else {
    planNextContact();
  }
  return {true, tc, static_cast<std::uint32_t>(c.surface())};
}

void BallisticBall::onStateEvent(EngineContext& ctx, const Advance&) {
  if (pending_.empty()) throw std::logic_error("BallisticBall: state event without a contact");
  ctx.publish("ball/contact", pending_.front());
  pending_.pop_front();
}

void BallisticBall::hashState(Sha256& h) const {
  h.updateU64(static_cast<std::uint64_t>(mode_));
  h.updateDouble(t0_);
  for (double c : p0_) h.updateDouble(c);
  for (double c : v0_) h.updateDouble(c);
}

}  // namespace ttsim::models
