// Multi-DoF dynamical-system motor primitives for striking movements (IJRR 2013, §2.3).
//
// Three transformed systems, all DoFs driven by ONE canonical system (Eq. 5; same start, same
// duration, §3.3.1):
//   Ijspeert 2002:   τ v̇ = α_y(β_y(g_f − y) − v) + η f(z),                 η = (g_f − y0)/a
//   Kober 2010:      τ v̇ = (1 − z) α_y(β_y(g − y) + ġ_f τ − v) + η f(z),   η = (g_f − y0)/a   (Eq. 6)
//                    g(t) = g_f − ġ_f (T_f − t)  (linear moving target)
//   Mülling 2013:    τ v̇ = α_y(β_y(g − y) + ġ τ − v) + g̈ τ² + η f(z),       η = exp(g_f − y0)/exp(a)
//                    g(t) quintic from the actual start state (y0, ẏ0, ÿ0) to (g_f, ġ_f, 0)  (Eq. 8)
//   τ ẏ = v in all three; f(z) of Eq. 7; a = g_f − y0 of the demonstration, so η = 1 on it.
//
// Conventions and choices (learning.md §4; each is tested in tests/plugins/primitives):
//   * Units: radians, seconds. η of Eq. 8 is exp of an angle difference; it is meaningless in
//     degrees. It is computed as exp((g_f − y0) − a), equal to Eq. 8's ratio and overflow-free.
//   * Ijspeert/Kober: the amplitude scaling is written relative to the demonstration,
//     η = (g_f − y0)/a, so the learned weights already contain the demo amplitude (Eq. 6's
//     η = g_f − y0 with w/a). If |a| < kMinAmplitudeRad the scaling is 1 (no division by ~0).
//   * Integration in error coordinates: with r(t) the reference (static goal, linear or quintic
//     target) and e = y − r, all three systems read τ² ë = −k(z)(α_y β_y e + α_y τ ė) + η f(z),
//     ÿ = r̈ + ë, with k = 1 − z for Kober 2010 and 1 otherwise. e is integrated with classical
//     RK4 (`substeps` per step()), the phase and the reference are evaluated exactly inside the
//     step. Consequence: with f ≡ 0 and a quintic target from the actual start state, e stays
//     exactly 0 and y equals the moving target bit for bit.
//   * Online changes (modified primitive): a new goal, final velocity or duration re-plans the
//     quintic from the target's CURRENT state (g, ġ, g̈ at t) to (g_f, ġ_f, 0) at T_f, so g, ġ, g̈
//     are continuous. η and the dynamics' τ stay at their values from start(): a change of η or
//     τ would multiply the forcing acceleration η f/τ² and make the commanded acceleration jump.
//     A duration change re-times the phase so that z still reaches z_end = exp(−α_z) at the new
//     T_f. Ijspeert/Kober have no such re-planning: their goal (linear target) jumps, and their
//     η = (g_f − y0)/a is recomputed from the new g_f (Eq. 6), so their forcing term jumps too.
//   * After T_f the quintic continues with constant velocity ġ_f and zero acceleration (the
//     paper: "velocity and acceleration ... constant outside [0, T_f]"); the phase keeps
//     decaying. Before start() there is no movement (step() throws).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "plugins/primitives/phase.h"
#include "plugins/primitives/quintic.h"
#include "primitives.pb.h"

namespace ttsim::primitives {

enum class Formulation { kIjspeert2002, kKober2010, kMuelling2013 };

// "ijspeert2002" | "kober2010" | "muelling2013".
const char* formulationName(Formulation formulation);
proto::PrimitiveFormulation toProto(Formulation formulation);
// \throws std::invalid_argument for PRIMITIVE_FORMULATION_UNSPECIFIED.
Formulation fromProto(proto::PrimitiveFormulation formulation);

// Below this demo amplitude [rad] the Ijspeert/Kober amplitude scaling is disabled (η = 1).
inline constexpr double kMinAmplitudeRad = 1e-6;
// Shortest remaining time [s] a goal or duration change may re-plan over: the quintic's
// coefficients grow like 1/h⁵, so a re-plan in the last instant would command unbounded
// accelerations.
inline constexpr double kMinReplanHorizonS = 1e-4;

// The immutable description of a primitive (what imitation produces and what is serialised).
// All vectors have size dofs(); weights is dofs() × basis.size().
struct PrimitiveParameters {
  std::string name;
  Formulation formulation = Formulation::kMuelling2013;
  double alpha_y = 25.0;              // spring-damper, critically damped with β_y = α_y/4
  double beta_y = 6.25;
  double alpha_z = 4.605170185988091; // −ln(0.01): z(T_f) = 0.01
  double duration_s = 1.0;            // T_f = τ of the demonstration
  GaussianBasis basis{2, 4.605170185988091, 0.5};
  Eigen::MatrixXd weights;            // w_j per DoF (rows)
  Eigen::VectorXd start_position;     // demo y0 [rad]
  Eigen::VectorXd start_velocity;     // demo ẏ0 [rad/s]
  Eigen::VectorXd start_acceleration; // demo ÿ0 [rad/s²]
  Eigen::VectorXd goal_position;      // demo g_f [rad]
  Eigen::VectorXd goal_velocity;      // demo ġ_f [rad/s]
  Eigen::VectorXd goal_acceleration;  // g̈_f of the moving target [rad/s²] (0: paper)
  Eigen::VectorXd amplitude;          // a = g_f − y0 of the demo [rad]
  bool scale_forcing = true;          // false: η ≡ 1 (e.g. a collapsed mixture)
  int substeps = 1;                   // RK4 sub-steps per step()
  std::vector<std::string> dof_names; // empty or size dofs()
  proto::DmpAugmentedState augmented_state;
  proto::DmpProvenance provenance;

  int dofs() const { return static_cast<int>(start_position.size()); }
  // \throws std::invalid_argument naming the field: sizes ("expected N, got M"), α_y, β_y,
  // α_z, duration_s, substeps <= 0, non-finite weights.
  void validate() const;
};

// The forcing-term scaling η of one DoF for a movement from y0 to g_f (see header comment).
double forcingScale(Formulation formulation, bool scale_forcing, double goal_rad,
                    double start_rad, double amplitude_rad);

enum class ReplanMode {
  kFromCurrentState,  // re-plan the quintic from g, ġ, g̈ at the current time (continuous)
  kFromStart,         // re-solve from the start state (dfki/bolero/B-Human; g(t) jumps)
};

// A running primitive: the parameters plus the movement state (phase, time, error state).
// No heap allocation after construction.
class Primitive {
 public:
  // \throws std::invalid_argument if params.validate() fails.
  explicit Primitive(PrimitiveParameters params);

  const PrimitiveParameters& parameters() const { return params_; }
  int dofs() const { return params_.dofs(); }

  // Starts a movement at the robot's actual state (y0 [rad], ẏ0 [rad/s], ÿ0 [rad/s²], size
  // dofs()) towards goal g_f [rad] with final velocity ġ_f [rad/s] at duration_s = T_f [s] (> 0).
  // τ = T_f. \throws std::invalid_argument on sizes ("expected N, got M") or duration_s <= 0.
  void start(const Eigen::Ref<const Eigen::VectorXd>& y0,
             const Eigen::Ref<const Eigen::VectorXd>& yd0,
             const Eigen::Ref<const Eigen::VectorXd>& ydd0,
             const Eigen::Ref<const Eigen::VectorXd>& goal,
             const Eigen::Ref<const Eigen::VectorXd>& goal_velocity, double duration_s);
  // start() with the demonstration's own start state, goal and duration.
  void startAsDemonstrated();

  // New g_f [rad] / ġ_f [rad/s] during the movement. \throws std::logic_error before start() or
  // if less than kMinReplanHorizonS is left before T_f, std::invalid_argument on sizes.
  void changeGoal(const Eigen::Ref<const Eigen::VectorXd>& goal,
                  const Eigen::Ref<const Eigen::VectorXd>& goal_velocity,
                  ReplanMode mode = ReplanMode::kFromCurrentState);
  // New total duration T_f [s] (measured from start) during the movement.
  // \throws std::logic_error before start() or if less than kMinReplanHorizonS is left before
  // the current T_f, std::invalid_argument unless duration_s >= timeS() + kMinReplanHorizonS.
  void changeDuration(double duration_s);

  // Advances by dt_s [s] (> 0). \throws std::logic_error before start(), std::invalid_argument
  // if dt_s <= 0. Never allocates.
  void step(double dt_s);

  // Batch roll-out from the current state: column 0 is the current output, column k the output
  // after k steps of dt_s. Outputs dofs() × (steps + 1), caller storage. Same code path as
  // step(), so the result equals step-wise execution bit for bit.
  // \throws as step(), and std::invalid_argument on output sizes.
  void rollout(double dt_s, int steps, Eigen::Ref<Eigen::MatrixXd> position,
               Eigen::Ref<Eigen::MatrixXd> velocity, Eigen::Ref<Eigen::MatrixXd> acceleration);

  // Reference r(t) of the current movement at time t_s (static goal, linear or quintic moving
  // target, extrapolated outside [0, T_f]). Outputs size dofs(). \throws std::logic_error
  // before start().
  void reference(double t_s, Eigen::Ref<Eigen::VectorXd> position,
                 Eigen::Ref<Eigen::VectorXd> velocity,
                 Eigen::Ref<Eigen::VectorXd> acceleration) const;

  bool started() const { return started_; }
  double timeS() const { return phase_.timeS(); }
  double phase() const { return phase_.phase(); }
  double plannedDurationS() const { return duration_s_; }
  const Eigen::VectorXd& position() const { return y_; }       // y [rad]
  const Eigen::VectorXd& velocity() const { return yd_; }      // ẏ [rad/s]
  const Eigen::VectorXd& acceleration() const { return ydd_; } // ÿ [rad/s²]
  const Eigen::VectorXd& forcingScales() const { return scale_; }  // η per DoF
  const Eigen::VectorXd& goal() const { return goal_; }
  const Eigen::VectorXd& goalVelocity() const { return goal_vel_; }

 private:
  void checkSize(const Eigen::Ref<const Eigen::VectorXd>& v, const char* what) const;
  void forcing(double z, Eigen::VectorXd& f);
  double gate(double z) const;
  void errorAcceleration(const Eigen::VectorXd& e, const Eigen::VectorXd& ed, double gate,
                         const Eigen::VectorXd& f, Eigen::VectorXd& out) const;
  void referenceDof(int d, double t_s, TargetState& out) const;
  void updateOutputs();
  void resetErrorFromOutputs();

  PrimitiveParameters params_;
  CanonicalSystem phase_;
  bool started_ = false;
  double duration_s_ = 1.0;  // current planned T_f
  double tau_s_ = 1.0;       // τ of the transformed system (fixed per movement)
  double ab_ = 0.0, at_ = 0.0, inv_tau2_ = 1.0;
  std::vector<QuinticTarget> target_;
  Eigen::VectorXd start_y_, start_yd_, start_ydd_, goal_, goal_vel_, scale_;
  Eigen::VectorXd e_, ed_;
  Eigen::VectorXd y_, yd_, ydd_;
  // Scratch (preallocated; the per-tick path never allocates).
  Eigen::VectorXd psi_, f0_, fm_, f1_, d1v_, e2_, v2_, d2v_, e3_, v3_, d3v_, e4_, v4_, d4v_;
};

// Mixture collapse (DESIGN.md, "Performance principles"; Algorithm 2 output): L primitives that
// share formulation, α's, basis and duration, started from the same state towards the same goal,
// have the same moving target, and the normalised mixture Σ c_i y_i (Σ c_i = 1) equals ONE
// primitive driven by the blended forcing term Σ c_i η_i f_i. Returns that primitive's
// parameters: weights Σ c_i η_i w_i, scale_forcing = false, the demo fields of primitives[0].
// \param coefficients  c_i, size L, normalised by the caller (γ_i/Σγ).
// \param y0, goal      start and goal of the movement [rad], size dofs (they fix η_i).
// \throws std::invalid_argument if L = 0, sizes differ, or the primitives are incompatible.
PrimitiveParameters collapseMixture(const std::vector<const PrimitiveParameters*>& primitives,
                                    const Eigen::Ref<const Eigen::VectorXd>& coefficients,
                                    const Eigen::Ref<const Eigen::VectorXd>& y0,
                                    const Eigen::Ref<const Eigen::VectorXd>& goal);

}  // namespace ttsim::primitives
