// Kinematics of the 7-DoF Barrett WAM with a racket, in Eigen (no Simbody, no engine).
//
// Used by planners and agents with their *own* parameters (WamKinematicParams), so model
// mismatch can be studied. tests/plugins/kinematics cross-checks it against the Simbody
// model (models/arm) to 1e-12.
//
// Theory. Standard Denavit-Hartenberg, as libbarrett (src/cdlbt/kinematics.c):
//   X_{i-1,i}(q_i) = Rz(q_i + offset_i) · Tz(d_i) · Tx(a_i) · Rx(alpha_i),   i = 1..7,
// frame 0 = the DH base frame (shoulder), frame 7 = the flange (tool plate). Joint i turns
// about z_{i-1}. The world pose is X_W0 · X_01 ··· X_67, and the racket frame R is fixed in
// the flange: origin at the racket centre, z_R = the racket normal, x_R = the flange z axis
// made orthogonal to the normal (along the handle), y_R = z_R × x_R.
// Geometric Jacobian of the racket centre (rows: linear velocity, angular velocity, both
// in W):  J_i = [ z_{i-1} × (p_R − o_{i-1}) ;  z_{i-1} ].
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <limits>
#include <stdexcept>

namespace ttsim::kinematics {

inline constexpr int kDof = 7;
using Vector7d = Eigen::Matrix<double, kDof, 1>;
using Matrix67d = Eigen::Matrix<double, 6, kDof>;

/// One standard-DH link: lengths in m, angles in rad.
struct DhLink {
  double a_m = 0.0;
  double alpha_rad = 0.0;
  double d_m = 0.0;
  double theta_offset_rad = 0.0;
};

/// Everything the kinematics needs. Built by the caller (for the nominal WAM from the
/// model's data file, see wam_kinematics_proto.h).
struct WamKinematicParams {
  std::array<DhLink, kDof> dh{};
  Vector7d q_min_rad = Vector7d::Constant(-3.14);
  Vector7d q_max_rad = Vector7d::Constant(3.14);
  /// Pose of the DH base frame (frame 0, the shoulder) in the world frame W.
  Eigen::Isometry3d X_W0 = Eigen::Isometry3d::Identity();
  /// Racket centre in the flange frame [m].
  Eigen::Vector3d p_7R_m = Eigen::Vector3d::Zero();
  /// Unit racket normal in the flange frame; must not be parallel to the flange z axis.
  Eigen::Vector3d n_7R = Eigen::Vector3d::UnitY();
};

/// Options of the inverse kinematics (damped least squares, DLS).
struct IkOptions {
  int max_iterations = 300;        ///< per start
  double damping = 0.02;           ///< λ of (J Jᵀ + λ² I)⁻¹ [m] (task rows in m and rad)
  double position_tolerance_m = 1e-4;
  double angle_tolerance_rad = 1e-3;  ///< angle between the racket normal and the target
  double max_step_rad = 0.2;       ///< largest joint change per iteration (∞-norm)
  double posture_gain = 0.1;       ///< null-space pull towards `posture` per iteration
  /// The pull fades linearly once the task error (m and rad together) is below this.
  double posture_fade_error = 0.05;
  /// Joints stay inside [q_min + margin, q_max − margin].
  double limit_margin_rad = 0.02;
  /// Null-space posture; if not finite (the default NaN), the seed is used.
  Vector7d posture = Vector7d::Constant(std::numeric_limits<double>::quiet_NaN());
  /// If the seed does not converge, restart from these many deterministic extra starts
  /// (the posture, the middle of the limits, then a fixed low-discrepancy set).
  int restarts = 8;
};

struct IkResult {
  bool converged = false;
  int iterations = 0;              ///< total over all starts
  int starts = 0;                  ///< starts tried
  double position_error_m = 0.0;   ///< of the returned q
  double angle_error_rad = 0.0;    ///< of the returned q
};

/// Single-start runs of the IK for one target, remembered across solveIk calls. A caller that
/// solves the same target from several seeds (each call restarting from the same fixed
/// sequence) passes one memo to all of them: a run from one start is a pure function of the
/// start, the target, the posture and the options (all but `restarts`), so a start met again
/// gives its earlier result, bit for bit, without iterating. The memo takes the target,
/// posture and options of the first call that uses it; calls with other ones (compared
/// bitwise) neither read nor write it. Fixed capacity (kCapacity runs; later ones are not
/// kept), no allocation.
class IkRunMemo {
 public:
  static constexpr int kCapacity = 16;
  /// Runs looked up and found (diagnostics and tests).
  int hits() const { return hits_; }
  int size() const { return count_; }

 private:
  friend class WamKinematics;
  struct Run {
    Vector7d start = Vector7d::Zero();  // after clamping into the limits
    Vector7d q = Vector7d::Zero();      // where the run ended
    bool converged = false;
    int iterations = 0;
    double e_p = 0.0, e_a = 0.0;
  };
  bool bound_ = false;
  Eigen::Vector3d p_t_ = Eigen::Vector3d::Zero(), n_t_ = Eigen::Vector3d::Zero();
  Vector7d posture_ = Vector7d::Zero();
  IkOptions options_;
  std::array<Run, kCapacity> runs_{};
  int count_ = 0;
  int hits_ = 0;
};

/// FK, Jacobian and IK of the WAM + racket. Immutable after construction; all methods are
/// const, allocation-free and safe to call from several threads.
class WamKinematics {
 public:
  /// @throws std::invalid_argument if a limit pair is not q_min < q_max, a number is not
  ///         finite, n_7R is not a unit vector (1e-12) or is parallel to the flange z axis.
  explicit WamKinematics(const WamKinematicParams& params);

  const WamKinematicParams& params() const { return params_; }

  /// Frames 0..7 in W: X_W[0] = X_W0 (shoulder), X_W[i] = DH frame i, X_W[7] = flange.
  void frames(const Eigen::Ref<const Vector7d>& q_rad, std::array<Eigen::Isometry3d, 8>& X_W) const;

  /// Pose of the racket frame R in W (origin at the racket centre, z_R = normal).
  Eigen::Isometry3d racketPose(const Eigen::Ref<const Vector7d>& q_rad) const;

  /// Racket pose and the geometric Jacobian of the racket centre, both in W:
  /// v_W_racket = J_W.topRows<3>() q̇, ω_W = J_W.bottomRows<3>() q̇.
  void racketJacobian(const Eigen::Ref<const Vector7d>& q_rad, Eigen::Isometry3d& X_WR,
                      Matrix67d& J_W) const;

  /// True if q_min + margin ≤ q ≤ q_max − margin for every joint.
  bool withinLimits(const Eigen::Ref<const Vector7d>& q_rad, double margin_rad = 0.0) const;

  /// Inverse kinematics for a racket position and normal (5 constraints, 2 redundant DoF):
  /// damped least squares on [p_W; normal direction], with a null-space pull towards the
  /// posture and joints clamped inside the limits (minus the margin). Deterministic.
  /// @param p_W_target_m   racket centre target in W [m]
  /// @param n_W_target     racket normal target in W (normalised here; must be non-zero)
  /// @param q_seed_rad     first start
  /// @param[out] q_rad     the best configuration found (always within the limits)
  /// @param memo           optional: runs of earlier calls for the same target (IkRunMemo);
  ///                       the result is the same with or without it.
  /// @return convergence flag and the residual errors of `q_rad`.
  /// @throws std::invalid_argument if n_W_target is zero or a target is not finite.
  /// A start equal to an earlier one of the same call (the seed is often the posture) is not
  /// run again: it would repeat that run, so its result is reused (counted in `starts` and
  /// `iterations` as if run).
  IkResult solveIk(const Eigen::Vector3d& p_W_target_m, const Eigen::Vector3d& n_W_target,
                   const Eigen::Ref<const Vector7d>& q_seed_rad, const IkOptions& options,
                   Vector7d& q_rad, IkRunMemo* memo = nullptr) const;

 private:
  // One DLS run from `q`; returns converged.
  bool runDls(const Eigen::Vector3d& p_t, const Eigen::Vector3d& n_t, const Vector7d& posture,
              const IkOptions& o, Vector7d& q, int& iterations, double& e_p,
              double& e_a) const;

  // Frames 0..7 in W (rotation R[i], origin o[i]) and the racket frame, from one pass.
  struct Chain {
    std::array<Eigen::Matrix3d, 8> R;
    std::array<Eigen::Vector3d, 8> o;
    Eigen::Matrix3d R_WR;
    Eigen::Vector3d p_WR;
  };
  void chain(const Eigen::Ref<const Vector7d>& q_rad, Chain& c) const;

  WamKinematicParams params_;
  Eigen::Matrix3d R_7R_;  // racket frame in the flange frame
  std::array<double, kDof> cos_alpha_{}, sin_alpha_{};  // of each link's twist
};

}  // namespace ttsim::kinematics
