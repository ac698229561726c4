// Online linear Bayesian regression with weighted observations (IJRR 2013 Appendix D, after
// Bishop 2006 §3.3), the update of the gating parameters θ_i in Algorithm 1.
//
// Model: t = θᵀφ(x) + ε, ε ~ N(0, (β w)⁻¹) for an observation of weight w; prior θ ~ N(m₀, α⁻¹ I).
// Algorithm 1's recursion, with w = c_i = γ_i/Σγ_j and t = r:
//   V_{N+1} = (V_N⁻¹ + β φ c φᵀ)⁻¹,   θ_{N+1} = V_{N+1} (V_N⁻¹ θ_N + β φ c t)
// is kept in information form, P = V⁻¹ and b = V⁻¹θ, where one update is a rank-one addition:
//   P ← P + β c φφᵀ,  b ← b + β c t φ,  θ = P⁻¹ b   (Cholesky of the p × p matrix P).
// After N updates from P₀ = αI, b₀ = α m₀ this is the closed form of Appendix D,
//   θ = (αI + βΦᵀWΦ)⁻¹ (α m₀ + βΦᵀW t),
// i.e. for m₀ = 0 the weighted ridge regression solution β V_N Φᵀ W t.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "engine/rng.h"

namespace ttsim::learning {

class BayesianRegression {
 public:
  // p = prior_mean.size() features; α = prior_precision (> 0), β = noise_precision (> 0).
  // \throws std::invalid_argument naming the parameter.
  BayesianRegression(const Eigen::Ref<const Eigen::VectorXd>& prior_mean, double prior_precision,
                     double noise_precision);
  // Restores a state saved with precision() / information() (sizes p × p and p).
  BayesianRegression(const Eigen::Ref<const Eigen::VectorXd>& prior_mean, double prior_precision,
                     double noise_precision, const Eigen::Ref<const Eigen::MatrixXd>& precision,
                     const Eigen::Ref<const Eigen::VectorXd>& information, double evidence,
                     std::uint64_t updates);

  int features() const { return static_cast<int>(mean_.size()); }

  // One weighted observation (φ of size p, weight c >= 0, target t). c = 0 leaves the posterior
  // unchanged. \throws std::invalid_argument on size, negative or non-finite input.
  void update(const Eigen::Ref<const Eigen::VectorXd>& phi, double weight, double target);

  double predict(const Eigen::Ref<const Eigen::VectorXd>& phi) const { return mean_.dot(phi); }
  // Standard deviation of θᵀφ under the posterior, sqrt(φᵀVφ) (the UCB bonus per unit scale).
  // \throws std::invalid_argument on size.
  double predictiveStd(const Eigen::Ref<const Eigen::VectorXd>& phi) const;
  // One draw θ̃ ~ N(θ, s² V) from `rng` (s = scale >= 0) into `theta` (size p): Thompson
  // sampling's parameter draw. With P = LLᵀ (Cholesky of the precision), θ̃ = θ + s L⁻ᵀz for
  // z ~ N(0, I), whose covariance is s² L⁻ᵀL⁻¹ = s² P⁻¹ = s² V. Exactly p normal draws.
  // A scale s is the posterior of the same data under the prior and noise precisions α/s²
  // and β/s² (same mean): a noise level s times the configured one.
  // \throws std::invalid_argument on size or a negative / non-finite scale.
  void sample(RngStream& rng, double scale, Eigen::Ref<Eigen::VectorXd> theta) const;
  const Eigen::VectorXd& mean() const { return mean_; }                // θ
  Eigen::MatrixXd covariance() const;                                  // V = P⁻¹
  const Eigen::MatrixXd& precision() const { return precision_; }      // P
  const Eigen::VectorXd& information() const { return information_; }  // b = Pθ
  const Eigen::VectorXd& priorMean() const { return prior_mean_; }
  double priorPrecision() const { return alpha_; }
  double noisePrecision() const { return beta_; }
  double evidence() const { return evidence_; }  // Σ c over all updates
  std::uint64_t updates() const { return updates_; }

 private:
  void solve();

  Eigen::VectorXd prior_mean_;
  double alpha_, beta_;
  Eigen::MatrixXd precision_;
  Eigen::VectorXd information_;
  Eigen::VectorXd mean_;
  double evidence_ = 0.0;
  std::uint64_t updates_ = 0;
};

}  // namespace ttsim::learning
