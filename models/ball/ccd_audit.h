// Independent check of the event detection: FCL continuous collision (conservative
// advancement, reference/engine.md §2.3) over every integrator step, between the ball and
// the racket, both table halves and the net.
//
// The CVODE root functions are the authority on contact times (analytic, smooth guards);
// FCL is the auditor. Over a step [ta, tb] FCL moves each body along the chord between its
// end poses, while the ball flies an arc, so both tests use a margin m that bounds that
// difference (twice the measured mid-step sag of ball and racket, plus FCL's libccd distance
// error):
//   missed contact:  a ball of radius r − m collides during the step, but no root was found
//   phantom contact: a root was found at tb, but a ball of radius r + m never collides
// Either is a bug in the event logic and throws CcdAuditError (the only loud failure of the
// ball model). An axis-aligned bounding-box test skips FCL when the sweeps are far apart.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <stdexcept>

#include "models/ball/geometry.h"
#include "models/ball/racket.h"

namespace ttsim::ball {

/// The audit found a contact the root finder missed, or a root with no contact.
class CcdAuditError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// Obstacles audited, as bits.
enum AuditObstacle : std::uint32_t {
  kAuditRobotHalf = 1u << 0,
  kAuditOpponentHalf = 1u << 1,
  kAuditNet = 1u << 2,
  kAuditRacket = 1u << 3,
};

/// One integrator step as the auditor sees it.
struct AuditStep {
  double ta_s = 0.0, tb_s = 0.0;
  Eigen::Vector3d p_a = Eigen::Vector3d::Zero(), p_mid = Eigen::Vector3d::Zero(),
                  p_b = Eigen::Vector3d::Zero();             ///< ball centre at ta, mid, tb
  bool has_racket = false;
  RacketState r_a, r_mid, r_b;                              ///< racket at ta, mid, tb
  std::uint32_t root_at_tb = 0;  ///< AuditObstacle bit of the root that ended the step, or 0
};

class CcdAuditor {
 public:
  CcdAuditor(const TableGeometry& table, double ball_radius_m, const RacketDisc& disc);
  ~CcdAuditor();
  CcdAuditor(const CcdAuditor&) = delete;
  CcdAuditor& operator=(const CcdAuditor&) = delete;

  /// Audit one step. @throws CcdAuditError with the step, obstacle and positions on a
  /// disagreement.
  void audit(const AuditStep& step);

  std::uint64_t fclQueries() const { return fcl_queries_; }
  std::uint64_t stepsAudited() const { return steps_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double r_;
  RacketDisc disc_;
  TableGeometry table_;
  std::uint64_t fcl_queries_ = 0;
  std::uint64_t steps_ = 0;
};

}  // namespace ttsim::ball
