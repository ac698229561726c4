// Imitation learning of one multi-DoF primitive from a recorded joint trajectory
// (IJRR 2013, §2.3.3, Eq. 9–12, Algorithm 3).
//
// Choices (learning.md §4.2, §4.7):
//   * Derivatives of the demonstration: if the recording carries no velocities/accelerations
//     they are computed by second-order finite differences on the uniform grid — central in the
//     interior, second-order one-sided at both ends. Differentiate the WHOLE recording before
//     cutting segments (sliceDemonstration keeps the derivatives), so segment boundaries get
//     central differences too. Unlike backward differences (dfki, bolero) this does not bias the
//     final velocity ġ_f, which the hitting primitive must reproduce.
//   * Boundary values: y0, ẏ0, ÿ0 = θ, θ̇, θ̈ at the first sample; g_f, ġ_f = θ, θ̇ at the last
//     sample; g̈_f = 0 (the paper's boundary condition; bolero and B-Human do the same). The
//     demo's actual final acceleration is absorbed by the forcing term.
//   * τ = T_f = (K − 1)·dt; phase at the samples z_k = exp(−α_z t_k/τ) (Eq. 5, constant τ).
//   * Reference signal (Eq. 9, per formulation, η = 1 on the demonstration):
//       Mülling: f_ref = τ²θ̈ − α_y(β_y(g − θ) + τġ − τθ̇) − τ²g̈   (quintic from the demo start)
//       Kober:   f_ref = τ²θ̈ − (1 − z) α_y(β_y(g − θ) + τġ_f − τθ̇)   (linear target)
//       Ijspeert: f_ref = τ²θ̈ − α_y(β_y(g_f − θ) − τθ̇)
//   * Regression: per-basis locally weighted regression, Eq. 12:
//       w_n = (zᵀΨ_n z)⁻¹ zᵀΨ_n f_ref  with Ψ_n = diag(ψ_n(z_k)) (unnormalised, Eq. 10),
//     w_n = 0 if zᵀΨ_n z underflows (a basis function without data).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "plugins/primitives/primitive.h"

namespace ttsim::primitives {

// A uniformly sampled joint trajectory. Columns are samples k = 0 … K−1 at t_k = k·dt.
struct Demonstration {
  double sample_period_s = 0.002;
  Eigen::MatrixXd position;      // dofs × K [rad]
  Eigen::MatrixXd velocity;      // dofs × K [rad/s], or empty: differentiated by imitate()
  Eigen::MatrixXd acceleration;  // dofs × K [rad/s²], or empty
  std::vector<std::string> dof_names;
  std::string source;            // provenance text
  int first_sample = 0;          // index of column 0 in the original recording
};

// Second-order finite differences (see header comment). position dofs × K with K >= 4;
// velocity and acceleration dofs × K, caller storage.
// \throws std::invalid_argument on sizes or dt_s <= 0.
void differentiate(const Eigen::Ref<const Eigen::MatrixXd>& position, double dt_s,
                   Eigen::Ref<Eigen::MatrixXd> velocity, Eigen::Ref<Eigen::MatrixXd> acceleration);

// Samples [first, last] (inclusive) of a demonstration, with its derivatives (computed first if
// absent). \throws std::invalid_argument unless 0 <= first < last < K.
Demonstration sliceDemonstration(const Demonstration& demo, int first, int last);

struct ImitationOptions {
  Formulation formulation = Formulation::kMuelling2013;
  int basis_count = 30;
  double overlap = 0.5;     // ψ_j(μ_{j+1})
  double alpha_y = 25.0;
  double beta_y = 6.25;
  double phase_end = 0.01;  // z(T_f)
  int substeps = 1;
};

// Algorithm 3 for all DoFs. Requires K >= 4 samples, finite values.
// \throws std::invalid_argument on bad sizes/options (messages name the field).
PrimitiveParameters imitate(const Demonstration& demo, const ImitationOptions& options);

// Root-mean-square position error [rad] per DoF of the primitive executed as demonstrated with
// the demonstration's sample period (columns compared sample by sample). Sizes as imitate().
Eigen::VectorXd reproductionRmse(const PrimitiveParameters& params, const Demonstration& demo);

}  // namespace ttsim::primitives
