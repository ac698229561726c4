// Cost-regularized Kernel Regression (Kober, Wilhelm, Oztop & Peters 2012; IJRR 2013 §2.2,
// Algorithm 1, Appendix C): a stochastic policy δ ~ N(δ̄(s), Σ(s)) over meta-parameters δ given a
// state s, learned from (s, δ, cost) samples.
//
// Theory (Appendix C), with K_jk = k(s_j, s_k), k(s) = [k(s, s_1) … k(s, s_n)]ᵀ, D the n × d
// matrix of the samples' δᵀ and C = diag(c_1 … c_n) the costs:
//   δ̄(s) = δ₀ + k(s)ᵀ (K + λC)⁻¹ (D − δ₀)
//   σ²(s) = k(s, s) + λ − k(s)ᵀ (K + λC)⁻¹ k(s),      Σ(s) = σ²(s) diag(e²)
// k is the Gaussian kernel exp(−½ Σ_m ((a_m − b_m)/ℓ_m)²), so k(s, s) = 1. δ₀ = 0 is the paper's
// form (the mean then decays to 0 far from data); a prior mean δ₀ makes it decay to δ₀. e is a
// per-output exploration scale (the 15 meta-parameters of §3.2 mix radians, rad/s and seconds;
// e = 1 is the paper's isotropic Σ). A high cost c_j makes sample j a weak, wide-variance
// constraint; a low cost pulls the mean onto it and shrinks the variance around it.
//
// Incremental update (not an O(n³) refit per trial): A = K + λC is kept as its Cholesky factor
// A = L Lᵀ together with W = L⁻¹ (D − δ₀). Appending a sample (s, δ, c) appends one row to both:
//   l = L⁻¹ k_new (forward substitution),  d = sqrt(1 + λc − lᵀl),
//   L ← [L 0; lᵀ d],  W ← [W; (δ − δ₀ − Wᵀl)ᵀ / d]
// which is O(n²); existing rows never change. Prediction: v = L⁻¹ k(s), δ̄ = δ₀ + Wᵀv,
// σ² = 1 + λ − vᵀv (O(n²)).
// Exploration shape: Σ(s) = σ²(s) E. The paper's Σ is isotropic (E = I); E = diag(e²) scales the
// mixed units; a full E (e.g. the covariance of the demonstrations' δ plus a diagonal floor)
// explores along the directions in which hitting configurations vary with the state. batchFactor() recomputes L and W from scratch for tests.
#pragma once

#include <Eigen/Core>

#include "engine/rng.h"

namespace ttsim::learning {

struct CrkrConfig {
  int state_dim = 6;                  // s: e.g. ball position and velocity above the net
  int output_dim = 15;                // δ: e.g. 7 joint positions, 7 joint velocities, timing
  double ridge = 0.5;                 // λ (> 0)
  Eigen::VectorXd length_scale;       // ℓ per state dimension (> 0), size state_dim
  Eigen::VectorXd prior_mean;         // δ₀, size output_dim (empty: zeros)
  // An affine prior mean δ₀(s) = prior_mean + prior_slope (s − prior_state): prior_slope is
  // output_dim × state_dim, prior_state size state_dim (both empty: the constant δ₀).
  Eigen::MatrixXd prior_slope;
  Eigen::VectorXd prior_state;
  // A linear kernel metric: with it (r × state_dim), k(a, b) = exp(−½ |P (a − b)|²) and
  // length_scale is not used (it must still be valid); empty: the diagonal metric 1/ℓ².
  Eigen::MatrixXd kernel_projection;
  Eigen::VectorXd exploration_scale;  // e, size output_dim (empty: ones)
  // E, the shape of Σ(s) = σ²(s) E as a full output_dim × output_dim covariance (symmetric
  // positive definite); empty: E = diag(e²). With it, exploration_scale is not used.
  Eigen::MatrixXd exploration_covariance;

  // Fills empty prior_mean / exploration_scale and checks sizes and signs.
  // \throws std::invalid_argument naming the field, value and what was expected.
  void validate();
};

class Crkr {
 public:
  // \throws std::invalid_argument if config.validate() fails.
  explicit Crkr(CrkrConfig config);

  const CrkrConfig& config() const { return config_; }
  int size() const { return n_; }

  // Gaussian kernel k(a, b) (sizes state_dim; not checked, hot path).
  double kernel(const Eigen::Ref<const Eigen::VectorXd>& a,
                const Eigen::Ref<const Eigen::VectorXd>& b) const;

  // Appends one sample: state s (size state_dim), meta-parameters δ (size output_dim) and its
  // cost c (> 0, finite). O(n²) time, amortised O(n²) memory traffic.
  // \throws std::invalid_argument on sizes ("expected N, got M"), non-finite values or c <= 0.
  void add(const Eigen::Ref<const Eigen::VectorXd>& state,
           const Eigen::Ref<const Eigen::VectorXd>& delta, double cost);

  // δ̄(s) into `mean` (size output_dim) and returns σ²(s) (>= 0; clamped against rounding).
  // With no samples: δ₀ and 1 + λ. \throws std::invalid_argument on sizes.
  double predict(const Eigen::Ref<const Eigen::VectorXd>& state,
                 Eigen::Ref<Eigen::VectorXd> mean) const;
  double variance(const Eigen::Ref<const Eigen::VectorXd>& state) const;

  // δ ~ N(δ̄(s), σ²(s) E) into `delta` (E = diag(e²) or exploration_covariance), using the
  // stream's own normal transform: δ = δ̄ + σ L z with E = L Lᵀ and z ~ N(0, I).
  void sample(const Eigen::Ref<const Eigen::VectorXd>& state, RngStream& rng,
              Eigen::Ref<Eigen::VectorXd> delta) const;

  // δ₀(s) into `out` (size output_dim).
  void priorMean(const Eigen::Ref<const Eigen::VectorXd>& state, Eigen::Ref<Eigen::VectorXd> out) const;

  // The samples (first size() rows are valid).
  Eigen::Ref<const Eigen::MatrixXd> states() const { return states_.topRows(n_); }
  Eigen::Ref<const Eigen::MatrixXd> deltas() const { return deltas_.topRows(n_); }
  Eigen::Ref<const Eigen::VectorXd> costs() const { return costs_.head(n_); }
  // The incremental factor L (lower triangular, size() × size()) and W = L⁻¹(D − δ₀).
  Eigen::MatrixXd factor() const;
  Eigen::MatrixXd whitenedTargets() const { return w_.topRows(n_); }
  // K + λC, and L, W recomputed from scratch by a dense Cholesky (O(n³); tests, benchmarks).
  Eigen::MatrixXd gram() const;
  void batchFactor(Eigen::MatrixXd& factor, Eigen::MatrixXd& whitened) const;

 private:
  void reserve(int capacity);
  void forwardSolve(const Eigen::VectorXd& rhs, Eigen::VectorXd& out) const;

  CrkrConfig config_;
  Eigen::VectorXd inv_length2_;  // 1/ℓ²
  Eigen::MatrixXd explore_factor_;  // L of E = L Lᵀ (empty: diag(e))
  Eigen::MatrixXd metric_;          // Pᵀ P (empty: diag(1/ℓ²))
  int n_ = 0;
  Eigen::MatrixXd states_;  // capacity × state_dim
  Eigen::MatrixXd deltas_;  // capacity × output_dim
  Eigen::VectorXd costs_;   // capacity
  Eigen::MatrixXd lt_;      // Lᵀ: capacity × capacity, upper triangle of the first n_ columns
  Eigen::MatrixXd w_;       // capacity × output_dim
  mutable Eigen::VectorXd k_, v_;  // scratch
};

}  // namespace ttsim::learning
