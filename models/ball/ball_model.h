// The true ball: flight integrated with SUNDIALS CVODE, exact contact events from root
// functions, contact laws, FCL audit. A ttsim::ContinuousModel.
//
// Theory (flight; reference/tabletennis.md §2.2, optimpoly table_tennis.cpp):
//   ṗ = v
//   v̇ = g + a_drag + a_magnus,   g = (0, 0, −g),   a_drag = −k‖v‖v,   a_magnus = k_l (ω × v)
//   ω̇ = −c ω
// Defaults k = 0.1414 1/m, k_l = 0.001, c = 0 (optimpoly); either force can be switched off,
// as in the paper's simulation study (§3.3.1, no air drag).
//
// Events: one CVODE root function per surface, each the continuous signed distance of the
// ball centre to the surface minus the radius, triggered on falling crossings only:
//   0 robot half of the table, 1 opponent half (boxes of the table slab: the top inside the
//   edges, and the edges themselves), 2 net (a box with tape, posts and the overhang),
//   3 floor (plane), 4 racket (a disc moving as the RacketSource says, evaluated at the
//   root function's t).
// At a root the state is snapped onto the guard (distance exactly r along the contact
// normal), the impact law of contact.h applied, and CVODE re-initialised there. A contact
// with a table/floor that leaves less than `rest_speed` along the normal puts the ball at
// rest (frozen), which bounds the number of bounces (no Zeno).
//
// No contact hides inside a step: CVODE sees a guard's sign only at step ends, so near the
// table, the net and the racket each step is cut to move the ball at most (gap + 0.4 mm)
// relative to it; a missed graze is then shallower than ~1e-6 m. Every step is audited with
// FCL (ccd_audit.h); a disagreement throws CcdAuditError.
//
// Determinism (reference/engine.md §0.3, §2.1): CVODE runs in CV_ONE_STEP mode with a fixed
// initial step; its steps end only where the physics says (error control, a reset, the
// proximity cut above, or the racket's horizon), never at the engine's frontier. The integrator may therefore be ahead
// of the engine's time; a root it found beyond the frontier is held until the frontier
// reaches it. stateAt() interpolates inside the last step with CVodeGetDky and never moves
// the integrator, so cameras and recorders cannot change a bit of the physics.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>

#include "ball.pb.h"
#include "engine/simulation.h"
#include "messages.pb.h"
#include "scenario.pb.h"
#include "models/ball/ccd_audit.h"
#include "models/ball/contact.h"
#include "models/ball/geometry.h"
#include "models/ball/racket.h"

namespace ttsim::ball {

/// Position, velocity and spin of the ball in W.
struct BallState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();   ///< centre [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();   ///< [m/s]
  Eigen::Vector3d w_W = Eigen::Vector3d::Zero();   ///< spin [rad/s]
};

/// One contact, as applied by the model (the payload of a "ball/contact" message).
struct ContactRecord {
  std::uint32_t id = 0;
  double t_s = 0.0;
  proto::Surface surface = proto::SURFACE_UNSPECIFIED;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();   ///< ball centre at contact (snapped)
  Eigen::Vector3d v_in_W = Eigen::Vector3d::Zero(), v_out_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_in_W = Eigen::Vector3d::Zero(), w_out_W = Eigen::Vector3d::Zero();
  bool at_rest = false;
};

/// Codes of numeric trouble met inside a step (never thrown; counted, with a recovery).
enum class BallWarning : int {
  kIntegratorFailure = 0,   ///< CVode returned an error: the ball is frozen where it is
  kSolverMessage = 1,       ///< CVODE reported an error or warning message (not printed)
  kCount = 2,
};

/// Resolved parameters (config defaults applied, restitution derived), fixed at construction.
struct BallParams {
  double g_mps2, radius_m, mass_kg;
  double drag_k, magnus_k, spin_decay;   ///< 0 when switched off
  double rel_tol, abs_tol, init_step_s, max_step_s;
  ImpactLaw table, racket, net, floor;
  double rest_speed_mps;
  RacketDisc disc;
  bool ccd_audit;

  /// @throws std::invalid_argument naming the field for a non-physical value.
  static BallParams fromConfig(const proto::BallModelConfig& config);
};

/// A BallModelConfig that takes from the scenario's World (engine/proto/scenario.proto)
/// every field it sets: gravity, base height, table dimensions and distance, net height and
/// overhang, ball radius and mass, table restitution, rest speed; the rest from `base`.
proto::BallModelConfig ballConfigFromWorld(const proto::World& world,
                                           const proto::BallModelConfig& base = {});

class BallModel final : public ContinuousModel {
 public:
  /// Contacts are published on this topic as proto::BallContact.
  static constexpr const char* kContactTopic = "ball/contact";

  /// @throws std::invalid_argument for a bad config (see BallParams, TableGeometry).
  /// @throws std::runtime_error if CVODE cannot be created.
  explicit BallModel(const proto::BallModelConfig& config, std::string name = "ball");
  ~BallModel() override;

  /// Attach (or detach with nullptr) the racket. Not owned; must outlive its use. The
  /// racket's source must be advanced before the ball (declared earlier in the engine):
  /// advanceTo throws std::logic_error if the racket's horizon is not ahead of the ball.
  void setRacket(const RacketSource* racket) { racket_ = racket; }

  /// Put a ball in flight at `t_s` from `p_W` [m] with velocity `v_W` [m/s] and spin `w_W`
  /// [rad/s]. Replaces any ball in flight (its held events are dropped). In the engine, call
  /// it from an event handler with t_s = ctx.nowSeconds().
  /// @throws std::invalid_argument if the state is not finite.
  void launch(double t_s, const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
              const Eigen::Vector3d& w_W = Eigen::Vector3d::Zero());

  /// Remove the ball (no more events).
  void clear();

  /// The true state at `t_s`, interpolated inside the integrator's last step (CVodeGetDky);
  /// never moves the integrator. Precondition: a ball exists, and t_s lies between the last
  /// reset and the integrator's time, not past a held (unreported) event.
  /// @throws std::out_of_range otherwise.
  BallState stateAt(double t_s) const;

  bool inFlight() const { return flying_; }
  bool exists() const { return exists_; }
  /// Time [s] of the last reset (launch, contact) and the integrator's own time.
  double resetTime() const { return t_reset_s_; }
  double integratorTime() const { return t_n_s_; }
  /// Earliest time stateAt() accepts now: the start of the integrator's last step (or the
  /// last reset, whichever is later).
  double interpolationStart() const;
  /// Latest time stateAt() accepts now: the integrator's time, or a held event's time.
  double interpolationEnd() const { return held_ ? held_->t_s : t_n_s_; }

  const TableGeometry& table() const { return table_; }
  const BallParams& params() const { return params_; }
  /// Every contact applied since the last launch, in order.
  const std::vector<ContactRecord>& contacts() const { return history_; }
  std::uint64_t warningCount(BallWarning w) const { return warnings_[static_cast<int>(w)]; }
  long integratorSteps() const { return steps_; }
  const CcdAuditor& auditor() const { return *auditor_; }

  // ContinuousModel
  void declare(Wiring& wiring) override;
  void onTrialStart(EngineContext& ctx) override;
  Advance advanceTo(TimeNs frontier_ns) override;
  /// Advance to a physics time [s] directly (tests, benchmarks, serve studies without the
  /// engine): same semantics as advanceTo, with the frontier in seconds.
  Advance advanceToSeconds(double frontier_s);
  void onStateEvent(EngineContext& ctx, const Advance& event) override;
  void hashState(Sha256& h) const override;

  /// The surface of root function `guard` (0..4, see the theory block).
  static proto::Surface surfaceOfGuard(int guard);

  // CVODE callbacks (public for the C trampolines; not part of the API).
  int rhs(const double* y, double* ydot) const;
  void guards(double t_s, const double* y, double* g) const;
  void noteSolverMessage() { warn(BallWarning::kSolverMessage); }

 private:
  struct Held {
    double t_s;
    int guard;
    double y[9];
  };
  /// Smallest distance between the ball's surface and the table halves or the net [m].
  double obstacleGap(const Eigen::Vector3d& p_W) const;
  void reinit(double t_s, const double* y);
  void applyHeld();
  void auditStep(double ta, double tb, std::uint32_t root_bit);
  void warn(BallWarning w) { ++warnings_[static_cast<int>(w)]; }

  BallParams params_;
  TableGeometry table_;
  const RacketSource* racket_ = nullptr;
  std::unique_ptr<CcdAuditor> auditor_;

  // SUNDIALS objects.
  void* sunctx_ = nullptr;
  void* cvode_ = nullptr;
  void* y_ = nullptr;      // N_Vector
  void* ytmp_ = nullptr;   // N_Vector for GetDky
  void* nls_ = nullptr;

  // Per-ball state (all of it visible to hashState).
  bool exists_ = false;
  bool flying_ = false;
  double t_reset_s_ = 0.0;
  double y_reset_[9] = {};
  double t_n_s_ = 0.0;         // integrator time
  double t_audited_s_ = 0.0;
  Eigen::Vector3d p_audited_ = Eigen::Vector3d::Zero();
  std::optional<Held> held_;
  std::uint32_t next_id_ = 0;
  std::deque<ContactRecord> unpublished_;
  std::vector<ContactRecord> history_;
  std::uint64_t warnings_[static_cast<int>(BallWarning::kCount)] = {};
  long steps_ = 0;
};

}  // namespace ttsim::ball
