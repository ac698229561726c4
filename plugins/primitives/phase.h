// Canonical system (Eq. 5) and Gaussian basis (Eq. 7) of the dynamical-system motor primitives.
//
// Mülling, Kober, Kroemer & Peters, IJRR 2013, §2.3.1:
//   τ ż = −α_z z,   z(0) = 1                                              (Eq. 5)
//   f(z) = Σ_j w_j ψ_j(z) z / Σ_j ψ_j(z),  ψ_j(z) = exp(−ρ_j (z − μ_j)²)    (Eq. 7)
// Conventions (learning.md §0, §4.5):
//   * α_z = −ln(z_end), so that z(T_f) = z_end (default 0.01, α_z = 4.60517…) when τ = T_f.
//   * The phase is integrated online: each step multiplies z by exp(−α_z dt/τ), the exact
//     solution of Eq. 5 for a τ that is constant over the step, so τ may change between steps
//     (the paper's reason for integrating Eq. 5 instead of using exp(−α_z t/τ)).
//   * Centres μ_j are the phases of N equally spaced times 0 … T_f (both ends included):
//     μ_j = exp(−α_z j/(N−1)), independent of T_f. Widths ρ_j = −ln(overlap)/(μ_{j+1} − μ_j)², so
//     neighbouring basis functions cross at the value `overlap`; the last width copies the one
//     before.
#pragma once

#include <Eigen/Core>

namespace ttsim::primitives {

// α_z of Eq. 5 such that z(T_f) = phase_end.
// \throws std::invalid_argument unless 0 < phase_end < 1.
double alphaZForPhaseEnd(double phase_end);

// Eq. 5 integrated online. State: phase z (dimensionless, 1 → 0) and elapsed time t [s].
class CanonicalSystem {
 public:
  // \param alpha_z  α_z > 0. \throws std::invalid_argument otherwise.
  explicit CanonicalSystem(double alpha_z);

  // z = 1, t = 0, time constant τ [s] (> 0, else std::invalid_argument).
  void reset(double tau_s);
  // Changes τ from now on (z stays continuous). \throws std::invalid_argument if tau_s <= 0.
  void setTau(double tau_s);
  // Advances by dt_s (> 0, unchecked in this hot path): z *= exp(−α_z dt/τ), t += dt.
  void step(double dt_s);
  // Phase after a further dt_s from the current state, without changing it.
  double phaseAfter(double dt_s) const;

  double phase() const { return z_; }
  double timeS() const { return t_; }
  double tauS() const { return tau_s_; }
  double alphaZ() const { return alpha_z_; }

  // Phase ↔ time for a constant τ: z = exp(−α_z t/τ), t = −τ ln(z)/α_z (the time used in Eq. 8).
  static double phaseAtTime(double t_s, double tau_s, double alpha_z);
  static double timeAtPhase(double z, double tau_s, double alpha_z);

 private:
  double alpha_z_;
  double tau_s_ = 1.0;
  double z_ = 1.0;
  double t_ = 0.0;
};

// The normalised Gaussian basis of Eq. 7.
class GaussianBasis {
 public:
  // N = count basis functions with the centre/width rule above.
  // \throws std::invalid_argument unless count >= 2, alpha_z > 0 and 0 < overlap < 1.
  GaussianBasis(int count, double alpha_z, double overlap);
  // Explicit centres μ (phase) and widths ρ (> 0), e.g. from a serialised primitive.
  // \throws std::invalid_argument if sizes differ ("expected N, got M"), are < 1, or a width <= 0.
  GaussianBasis(const Eigen::Ref<const Eigen::VectorXd>& centres,
                const Eigen::Ref<const Eigen::VectorXd>& widths, double overlap);

  int size() const { return static_cast<int>(centres_.size()); }
  const Eigen::VectorXd& centres() const { return centres_; }
  const Eigen::VectorXd& widths() const { return widths_; }
  double overlap() const { return overlap_; }

  // ψ_j(z) (unnormalised), size N. No allocation. Size is checked by assertion only (hot path).
  void activations(double z, Eigen::Ref<Eigen::VectorXd> psi) const;
  // ψ_j(z)/Σψ, size N; sums to 1 (all zeros if every ψ underflows). No allocation.
  void normalisedActivations(double z, Eigen::Ref<Eigen::VectorXd> psi) const;

 private:
  Eigen::VectorXd centres_;
  Eigen::VectorXd widths_;
  double overlap_;
};

}  // namespace ttsim::primitives
