// The MoMP gating network (IJRR 2013 §2.1, Eq. 2, Algorithm 1): one weight per primitive,
//   γ_i(x) = ξ exp(θ_iᵀ φ_i(x)),   ξ = 1 / Σ_j exp(θ_jᵀ φ_j(x))   (so Σ γ_i = 1),
// with φ_i(x) = [1, exp(−½ Σ_m ((x_m − x_im)/ℓ_m)²)]: a bias and a Gaussian basis function
// centred at the primitive's augmented state x_i (§2.1: "a Gaussian basis function where the
// center is given by the augmented state x_i proved to be a good choice"). The bias lets the
// regression learn a primitive's overall quality, the Gaussian its quality near its own
// demonstration.
//
// Learning (Algorithm 1): after each trial with reward r, every primitive's θ_i gets one
// linear-Bayesian-regression update (bayesian_regression.h) with weight c_i (the normalised
// weight it had in the executed movement) and target ρ·r. ρ (reward_scale) sets how sharply the
// gate separates primitives with different expected rewards: scores are regressions of ρ·r, and
// γ is exponential in them. The prior θ_i ~ N([0, κ], α⁻¹ I) is the untrained gate: with the
// locality gain κ > 0 it prefers primitives whose demonstration resembles the current state.
//
// Pruning (§3.3.1: "all primitives π_i where γ_i converged to zero were effectively removed"):
// every gated movement updates each primitive's decayed peak of γ_i(x)/max_j γ_j(x),
//   peak_i ← max(γ_i/γ_max, decay · peak_i)   (peak_i starts at 1),
// i.e. roughly the largest relative weight it had over the last 1/(1 − decay) movements. After at
// least min_observations movements, prune() removes primitives whose peak fell below ε: in every
// recent situation some other primitive outweighed them by a factor 1/ε. A pruned primitive's γ
// is exactly 0. The last active primitive is never pruned.
//
// Exploration (opt-in; not in the paper). Algorithm 1 always acts on the posterior mean, so in
// `best` mode a primitive that succeeded once outscores every untried one for good: the gate
// locks onto the first stroke that worked, not the best one. exploringWeights() scores a
// selection instead by
//   Thompson: s̃_i = θ̃_iᵀφ_i(x) with θ̃_i ~ N(θ_i, s² V_i), one draw per primitive from the
//             LBR posterior Algorithm 1 already keeps (V_i = P_i⁻¹), s = exploration_scale;
//   UCB:      s̃_i = θ_iᵀφ_i(x) + s sqrt(φ_iᵀ V_i φ_i)   (deterministic);
// (plus κG_i with fixed_locality). γ and the mode's mixture are then taken from s̃. Scale s is
// the noise level the draws assume relative to noise_precision: the LBR posterior under α/s²,
// β/s² has the same mean and s² times the covariance. weights() stays the posterior mean (the
// gate's learned state, used for pruning and outside learning phases).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/rng.h"
#include "plugins/learning/bayesian_regression.h"

namespace ttsim::learning {

// Values as proto::GatingExploration (learning.proto).
enum class GatingExploration { kNone = 0, kThompson = 1, kUcb = 2 };

struct GatingConfig {
  Eigen::VectorXd length_scale;  // ℓ per dimension of x (> 0)
  double prior_precision = 1.0;  // α
  double noise_precision = 1.0;  // β
  double reward_scale = 10.0;    // ρ (> 0)
  double locality_gain = 3.0;    // κ, prior mean of the Gaussian feature's weight
  double prune_ratio = 1e-3;     // ε in (0, 1)
  double prune_decay = 0.99;     // in [0, 1)
  std::uint64_t prune_min_observations = 100;
  // With the bias feature φ_i = [1, G_i(x)] (the form above); without it φ_i = [G_i(x)]: a
  // primitive's learned quality then only acts near its own augmented state, so a primitive that
  // did well in its own region cannot come to dominate everywhere through its bias (large
  // libraries with local gating, plugins/momp_agent).
  bool bias_feature = true;
  // Fixed locality: the score is s_i(x) = κ G_i(x) + θ_iᵀφ_i(x) with the prior θ_i ~ N(0, α⁻¹ I);
  // θ_iᵀφ_i still regresses ρ·r, the fixed term is not learned. Learning then ADDS the
  // reward-related differences between primitives to the untrained gate: when every primitive
  // mixed at x earns the same reward, their learned terms grow alike and the prior's locality
  // ordering survives, whereas with the literal prior θ_i ~ N([0, κ], α⁻¹ I) they all converge to
  // one score at x and the mixture broadens.
  bool fixed_locality = false;
  // Scores of an exploring selection (exploringWeights(); see above) and their scale s >= 0.
  GatingExploration exploration = GatingExploration::kNone;
  double exploration_scale = 1.0;

  // \throws std::invalid_argument naming the field, the value and what was expected.
  void validate(int dim) const;
};

// Length scales fitted to a library's spread: ℓ_m = factor · (standard deviation of the centres
// along dimension m), or fallback_m where the centres do not vary (fewer than two primitives or
// one value). centres: L × dim; fallback: dim. \throws std::invalid_argument on sizes or
// factor <= 0.
Eigen::VectorXd fittedLengthScale(const Eigen::Ref<const Eigen::MatrixXd>& centres, double factor,
                                  const Eigen::Ref<const Eigen::VectorXd>& fallback);

class GatingNetwork {
 public:
  static constexpr int kMaxFeatures = 2;
  using Features = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxFeatures, 1>;
  // 2 with the bias feature, else 1.
  int featureCount() const { return config_.bias_feature ? 2 : 1; }

  // centres: L × dim, row i is x_i. \throws std::invalid_argument on L = 0, non-finite centres or
  // a bad config.
  GatingNetwork(GatingConfig config, Eigen::MatrixXd centres);
  // Restores a saved network (one regression, pruned flag and peak per primitive).
  GatingNetwork(GatingConfig config, Eigen::MatrixXd centres, std::vector<BayesianRegression> theta,
                std::vector<bool> pruned, Eigen::VectorXd peak, std::uint64_t observations);

  int size() const { return static_cast<int>(centres_.rows()); }
  int dim() const { return static_cast<int>(centres_.cols()); }
  int activeCount() const;
  const GatingConfig& config() const { return config_; }
  const Eigen::MatrixXd& centres() const { return centres_; }

  // φ_i(x) (size featureCount()) and the score θ_iᵀφ_i(x). x has size dim() (checked).
  void features(int i, const Eigen::Ref<const Eigen::VectorXd>& x,
                Eigen::Ref<Eigen::VectorXd> phi) const;
  double score(int i, const Eigen::Ref<const Eigen::VectorXd>& x) const;

  // Normalised γ(x) into `gamma` (size L): >= 0, sums to 1, 0 for pruned primitives; evaluated
  // as exp(s_i − max_j s_j) so that large scores cannot overflow.
  // \throws std::invalid_argument on sizes.
  void weights(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> gamma) const;
  // γ(x) from the exploring scores s̃ of config().exploration (Thompson: exactly
  // featureCount() normal draws from `rng` per active primitive, in library order; UCB and
  // none: no draws, none = weights()). \throws std::invalid_argument on sizes.
  void exploringWeights(const Eigen::Ref<const Eigen::VectorXd>& x, RngStream& rng,
                        Eigen::Ref<Eigen::VectorXd> gamma) const;

  // Algorithm 1's loop "for all π_i in library update θ_i with LBR": weight c_i, target ρ·r.
  // Pruned primitives are skipped. \throws std::invalid_argument on sizes or c_i < 0.
  void update(const Eigen::Ref<const Eigen::VectorXd>& x,
              const Eigen::Ref<const Eigen::VectorXd>& coefficients, double reward);

  // Records one gated movement's γ (size L) for the pruning rule.
  void observe(const Eigen::Ref<const Eigen::VectorXd>& gamma);
  // Applies the pruning rule; returns how many primitives it pruned now.
  int prune();

  bool pruned(int i) const { return pruned_[static_cast<std::size_t>(i)]; }
  const std::vector<bool>& prunedFlags() const { return pruned_; }
  const Eigen::VectorXd& peaks() const { return peak_; }
  std::uint64_t observations() const { return observations_; }
  const BayesianRegression& regression(int i) const { return theta_[static_cast<std::size_t>(i)]; }

 private:
  void checkX(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  // The score s_i(x) of the parameters θ (the posterior mean or a draw) with features φ.
  double scoreWith(const Eigen::Ref<const Eigen::VectorXd>& theta,
                   const Eigen::Ref<const Eigen::VectorXd>& phi) const;
  // Eq. 2 in place: scores (−∞ for pruned) → normalised weights.
  void normalise(Eigen::Ref<Eigen::VectorXd> gamma) const;

  GatingConfig config_;
  Eigen::MatrixXd centres_;
  Eigen::VectorXd inv_length2_;
  std::vector<BayesianRegression> theta_;
  std::vector<bool> pruned_;
  Eigen::VectorXd peak_;
  std::uint64_t observations_ = 0;
};

}  // namespace ttsim::learning
