// The robot's own model of its links and the table (the task's geometry), for the agents that
// plan strokes: the analytic player, the MoMP agent and the CrKR agent. A stroke that would
// bring a link within the arm's stop distance plus a planning margin of the table is not
// started (the arm's own guard, models/arm, would stop it).
#pragma once

#include <array>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "arm.pb.h"
#include "models/arm/table_guard.h"
#include "scenario.pb.h"

namespace ttsim::player {

class RobotTableModel {
 public:
  using Vector7d = Eigen::Matrix<double, 7, 1>;

  /// The table of `world` (arm::tableBoxFromWorld); clearance = params.table_stop_distance_m()
  /// + margin_m.
  RobotTableModel(const proto::ArmParams& params, const proto::World& world, double margin_m);

  double clearance_m() const { return clearance_m_; }

  /// Distance of the closest link to the table at q [m]: exact below clearance + 0.05 m, a lower
  /// bound above it (for ranking hitting postures by clearance).
  double distance_m(const Vector7d& q) const;

  /// The last configuration a check computed, for checks made in time order along a stroke.
  struct Memo {
    bool have = false;
    Vector7d q = Vector7d::Zero();
    double distance_m = 0.0;  ///< a lower bound on the distance at q
  };

  /// Whether every link stays at least clearance_m() from the table at q; if not, `why` names the
  /// link and its distance ("stroke brings <link> within <d> m of the table"). With `last`, a
  /// configuration whose distance provably stays above the clearance since `last` (the guard's
  /// displacement bound, 1 µm spare for FCL's accuracy) passes without a distance query, and
  /// `last` is updated by every query. The verdict is TableGuard::minDistance's either way.
  bool clear(const Vector7d& q, std::string* why, Memo* last = nullptr) const;

 private:
  arm::DhChain chain_;
  std::unique_ptr<arm::TableGuard> guard_;
  double clearance_m_ = 0.0;
};

}  // namespace ttsim::player
