// Mixture of Motor Primitives (IJRR 2013 §2.1, Eq. 1, Algorithms 1–2): a movement library, a
// gating network over it, and the mixed motor policy
//   π(x) = Σ_i γ_i(x) π_i(x) / Σ_j γ_j(x)                                          (Eq. 1)
// where every π_i is a hitting DMP started from the robot's actual state towards the same
// meta-parameters δ (joint hitting position g_f, velocity ġ_f, duration T_f; from CrKR or from an
// analytic player) — so the primitives differ only in their forcing terms.
//
// The control tick does not grow with the library size L: primitives that share the canonical
// system and the moving target mix linearly, so Eq. 1 equals ONE primitive driven by the blended
// forcing term Σ c_i η_i f_i (DESIGN.md "Performance principles"; primitives::collapseMixture).
// startMovement() computes c, collapses the library once (O(L · dofs · basis)), and step() then
// integrates one 7-DoF primitive whatever L is.
//
// Modes (§3.3.2, Fig. 8a):
//   untrained — the prior gating (Gaussian locality around each x_i), never updated;
//   best      — only the primitive with the largest γ_i (c one-hot), gating learned;
//   mix       — c = γ, gating learned.
// learn(r) credits each primitive with the weight c_i it had in the executed movement (so in
// "best" only the executed primitive learns), then applies the pruning rule of gating.h.
//
// The library's primitives must share formulation, constants, basis and DoFs (checked at
// construction). Their demonstration durations may differ: a mixed movement's duration is T_f
// of the meta-parameters, and the demo duration plays no part in it.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "learning.pb.h"
#include "plugins/learning/gating.h"
#include "plugins/primitives/primitive.h"

namespace ttsim::learning {

enum class MompMode { kUntrained, kBest, kMix };

// "untrained" | "best" | "mix".
const char* mompModeName(MompMode mode);
// \throws std::invalid_argument naming the value and the accepted names.
MompMode parseMompMode(const std::string& name);
proto::MompMode toProto(MompMode mode);
// \throws std::invalid_argument for MOMP_MODE_UNSPECIFIED.
MompMode fromProto(proto::MompMode mode);

// Size of the augmented state built from `fields` for a primitive with `dofs` DoFs.
int augmentedSize(const std::vector<proto::AugmentedField>& fields, int dofs);
// The augmented state x_i of a primitive, the fields concatenated in order.
// \throws std::invalid_argument naming `who` and the field if a field is missing or mis-sized.
Eigen::VectorXd augmentedVector(const proto::DmpAugmentedState& state,
                                const std::vector<proto::AugmentedField>& fields, int dofs,
                                const std::string& who);

struct MompConfig {
  MompMode mode = MompMode::kMix;
  std::vector<proto::AugmentedField> fields{proto::AUGMENTED_FIELD_HIT_POSITION,
                                            proto::AUGMENTED_FIELD_RACKET_VELOCITY};
  GatingConfig gating;            // its length_scale has augmentedSize(fields, dofs) entries
  double min_coefficient = 1e-9;  // c_i <= this (after normalisation) are left out of the blend
};

class MompPolicy {
 public:
  // \throws std::invalid_argument on an empty or incompatible library (naming the primitive),
  // a missing augmented-state field, or a bad gating config.
  MompPolicy(std::vector<primitives::PrimitiveParameters> library, MompConfig config);
  // Restores a saved policy with its learned gating network.
  MompPolicy(std::vector<primitives::PrimitiveParameters> library, MompConfig config,
             GatingNetwork gating, std::uint64_t movements, std::uint64_t updates);

  int size() const { return static_cast<int>(library_.size()); }
  int dofs() const { return library_.front().dofs(); }
  int stateSize() const { return gating_.dim(); }
  const std::vector<primitives::PrimitiveParameters>& library() const { return library_; }
  const MompConfig& config() const { return config_; }
  const GatingNetwork& gating() const { return gating_; }
  MompMode mode() const { return config_.mode; }
  void setMode(MompMode mode) { config_.mode = mode; }

  // The augmented state of primitive i (its gating centre x_i).
  Eigen::VectorXd centre(int i) const { return gating_.centres().row(i).transpose(); }

  // The mixing coefficients c (size L, >= 0, sum 1) the current mode assigns to state x.
  void coefficients(const Eigen::Ref<const Eigen::VectorXd>& x,
                    Eigen::Ref<Eigen::VectorXd> c) const;
  // The mode's coefficients from weights γ (in place): best → one-hot at the first maximum.
  void applyMode(Eigen::Ref<Eigen::VectorXd> c) const;

  // Sets up a movement for augmented state x (size stateSize()): computes c, collapses the
  // mixture and starts it from the robot's state (y0, ẏ0, ÿ0) towards the meta-parameters
  // (goal g_f [rad], goal velocity ġ_f [rad/s], duration T_f [s]). All vectors size dofs().
  // \throws std::invalid_argument on sizes or duration_s <= 0.
  void startMovement(const Eigen::Ref<const Eigen::VectorXd>& x,
                     const Eigen::Ref<const Eigen::VectorXd>& y0,
                     const Eigen::Ref<const Eigen::VectorXd>& yd0,
                     const Eigen::Ref<const Eigen::VectorXd>& ydd0,
                     const Eigen::Ref<const Eigen::VectorXd>& goal,
                     const Eigen::Ref<const Eigen::VectorXd>& goal_velocity, double duration_s);
  // The gate's part of startMovement(): γ(x) and the mode's coefficients c for augmented state
  // x, remembered for learn() (this counts as a movement). Returns c (size L, sums to 1).
  // With `explore` (a learning phase's stream) and a mode that learns, c comes from the gate's
  // exploring scores (gating.h exploringWeights: Thompson draws from `explore`, or UCB) instead
  // of the posterior mean; lastGamma() stays the posterior mean's γ (pruning). Without it, or
  // in untrained mode, or with exploration none, it is the mean's c and `explore` is not drawn.
  const Eigen::VectorXd& select(const Eigen::Ref<const Eigen::VectorXd>& x,
                                RngStream* explore = nullptr);
  // The mixture with coefficients c (size L, >= 0; those <= min_coefficient dropped, the rest
  // renormalised) collapsed into one primitive for a movement from y0 to goal — e.g. the other
  // submovements of a stroke mixed as its hitting movement was, or one primitive alone (c
  // one-hot). Const: the gate and learning are untouched.
  // \throws std::invalid_argument on sizes or if no coefficient is above min_coefficient.
  primitives::PrimitiveParameters collapse(const Eigen::Ref<const Eigen::VectorXd>& c,
                                           const Eigen::Ref<const Eigen::VectorXd>& y0,
                                           const Eigen::Ref<const Eigen::VectorXd>& goal) const;
  bool moving() const { return movement_.has_value(); }
  // One control step of the mixed movement (cost independent of L; no allocation).
  // \throws std::logic_error before startMovement().
  void step(double dt_s);
  // The mixed movement (collapsed primitive). \throws std::logic_error before startMovement().
  const primitives::Primitive& movement() const;
  primitives::Primitive& movement();

  // Of the current movement: c, γ at its state, how many primitives were blended and the
  // effective number 1/Σc².
  const Eigen::VectorXd& lastCoefficients() const { return c_; }
  const Eigen::VectorXd& lastGamma() const { return gamma_; }
  int mixedCount() const { return mixed_count_; }
  double effectiveMixed() const;

  // Algorithm 1's gating update for the last movement with reward r (finite), then the pruning
  // rule. No-op in untrained mode. Returns the number of primitives pruned now.
  // \throws std::logic_error if no movement was started since the last learn().
  int learn(double reward);
  // Whether a movement was selected since the last learn().
  bool pending() const { return pending_; }

  std::uint64_t movements() const { return movements_; }
  std::uint64_t updates() const { return updates_; }

 private:
  void prepareLibrary();

  std::vector<primitives::PrimitiveParameters> library_;  // as given (serialised)
  std::vector<primitives::PrimitiveParameters> mix_;      // one common demo duration (collapse)
  MompConfig config_;
  GatingNetwork gating_;
  std::optional<primitives::Primitive> movement_;
  Eigen::VectorXd x_, c_, gamma_;
  bool pending_ = false;
  int mixed_count_ = 0;
  std::uint64_t movements_ = 0, updates_ = 0;
};

}  // namespace ttsim::learning
