// Stage-1 ball: exact ballistic flight under gravity with normal-restitution table bounces.
//
// Theory: between contacts p(t) = p0 + v0·τ + ½·g·τ², τ = t − t0, g = (0, 0, −g). The next
// contact with the horizontal plane z = z_c (table top or floor, offset by the radius) is
// the descending root τ* = (v_z + sqrt(v_z² + 2g(z0 − z_c))) / g, computed in closed form,
// so contact times are exact to rounding. A table contact counts if (x, y) at τ* is on the
// playing surface. Contact law: v_z⁺ = −e·v_z⁻, tangential velocity unchanged; the state is
// snapped onto the surface; if |v_z⁺| < rest speed the ball rests. The floor ends the flight.
// Drag, spin, the net and the racket arrive with the CVODE ball (issue 3), behind the same
// ContinuousModel interface.
#pragma once

#include <array>
#include <deque>

#include "engine/simulation.h"
#include "models/world/geometry.h"
#include "messages.pb.h"

namespace ttsim::models {

class BallisticBall final : public ContinuousModel {
 public:
  using Vec3 = std::array<double, 3>;

  BallisticBall(std::string name, const proto::World& world);

  /// Put the ball in flight at time t_s (>= the model's time) from p_W_m with v_W_mps.
  void launch(double t_s, const Vec3& p_W_m, const Vec3& v_W_mps);

  Advance advanceTo(TimeNs frontier_ns) override;
  void onStateEvent(EngineContext& ctx, const Advance& event) override;
  void onTrialStart(EngineContext& ctx) override;
  void hashState(Sha256& h) const override;

  /// Position and velocity at time t_s within the current flight segment.
  Vec3 position(double t_s) const;
  Vec3 velocity(double t_s) const;
  bool inFlight() const { return mode_ == Mode::kFlight; }
  double time() const { return t_; }

  /// Time of the next contact of the current segment (+inf if none), and its surface.
  double nextContactTime() const { return next_t_; }

 private:
  enum class Mode { kIdle, kFlight, kRest };
  void planNextContact();

  TableGeometry geo_;
  double g_;
  double radius_;
  double restitution_;
  double rest_speed_;

  Mode mode_ = Mode::kIdle;
  double t_ = 0.0;        // model time [s]
  double t0_ = 0.0;       // start of the current segment
  Vec3 p0_{}, v0_{};      // state at t0_
  double next_t_ = 0.0;   // next contact time
  proto::Surface next_surface_ = proto::SURFACE_UNSPECIFIED;
  // Contacts applied in advanceTo, published (in order) when the engine handles them.
  std::deque<proto::BallContact> pending_;
};

}  // namespace ttsim::models
