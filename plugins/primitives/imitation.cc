#include "plugins/primitives/imitation.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ttsim::primitives {

namespace {

std::string dims(Eigen::Index r, Eigen::Index c) {
  return std::to_string(r) + "x" + std::to_string(c);
}

}  // namespace

void differentiate(const Eigen::Ref<const Eigen::MatrixXd>& position, double dt_s,
                   Eigen::Ref<Eigen::MatrixXd> velocity, Eigen::Ref<Eigen::MatrixXd> acceleration) {
  const Eigen::Index n = position.rows(), K = position.cols();
  if (K < 4) throw std::invalid_argument("demonstration samples: expected >= 4, got " + std::to_string(K));
  if (!(dt_s > 0.0)) throw std::invalid_argument("sample_period_s: expected > 0, got " + std::to_string(dt_s));
  if (velocity.rows() != n || velocity.cols() != K) {
    throw std::invalid_argument("velocity: expected " + dims(n, K) + ", got " + dims(velocity.rows(), velocity.cols()));
  }
  if (acceleration.rows() != n || acceleration.cols() != K) {
    throw std::invalid_argument("acceleration: expected " + dims(n, K) + ", got " +
                                dims(acceleration.rows(), acceleration.cols()));
  }
  const double i2h = 1.0 / (2.0 * dt_s);
  const double ih2 = 1.0 / (dt_s * dt_s);
  for (Eigen::Index k = 1; k + 1 < K; ++k) {
    velocity.col(k) = (position.col(k + 1) - position.col(k - 1)) * i2h;
    acceleration.col(k) = (position.col(k + 1) - 2.0 * position.col(k) + position.col(k - 1)) * ih2;
  }
  // Second-order one-sided stencils at the ends.
  velocity.col(0) = (-3.0 * position.col(0) + 4.0 * position.col(1) - position.col(2)) * i2h;
  velocity.col(K - 1) = (3.0 * position.col(K - 1) - 4.0 * position.col(K - 2) + position.col(K - 3)) * i2h;
  acceleration.col(0) =
      (2.0 * position.col(0) - 5.0 * position.col(1) + 4.0 * position.col(2) - position.col(3)) * ih2;
  acceleration.col(K - 1) = (2.0 * position.col(K - 1) - 5.0 * position.col(K - 2) +
                             4.0 * position.col(K - 3) - position.col(K - 4)) * ih2;
}

namespace {

void ensureDerivatives(Demonstration& d) {
  const Eigen::Index n = d.position.rows(), K = d.position.cols();
  const bool have_v = d.velocity.size() != 0, have_a = d.acceleration.size() != 0;
  if (have_v && (d.velocity.rows() != n || d.velocity.cols() != K)) {
    throw std::invalid_argument("demonstration velocity: expected " + dims(n, K) + ", got " +
                                dims(d.velocity.rows(), d.velocity.cols()));
  }
  if (have_a && (d.acceleration.rows() != n || d.acceleration.cols() != K)) {
    throw std::invalid_argument("demonstration acceleration: expected " + dims(n, K) + ", got " +
                                dims(d.acceleration.rows(), d.acceleration.cols()));
  }
  if (have_v && have_a) return;
  Eigen::MatrixXd v(n, K), a(n, K);
  differentiate(d.position, d.sample_period_s, v, a);
  if (!have_v) d.velocity = v;
  if (!have_a) d.acceleration = a;
}

}  // namespace

Demonstration sliceDemonstration(const Demonstration& demo, int first, int last) {
  Demonstration full = demo;
  ensureDerivatives(full);
  const auto K = static_cast<int>(full.position.cols());
  if (!(first >= 0 && first < last && last < K)) {
    throw std::invalid_argument("slice: expected 0 <= first < last < " + std::to_string(K) +
                                ", got [" + std::to_string(first) + ", " + std::to_string(last) + "]");
  }
  Demonstration out;
  out.sample_period_s = full.sample_period_s;
  const int m = last - first + 1;
  out.position = full.position.middleCols(first, m);
  out.velocity = full.velocity.middleCols(first, m);
  out.acceleration = full.acceleration.middleCols(first, m);
  out.dof_names = full.dof_names;
  out.source = full.source;
  out.first_sample = full.first_sample + first;
  return out;
}

PrimitiveParameters imitate(const Demonstration& demo_in, const ImitationOptions& options) {
  if (!(options.phase_end > 0.0 && options.phase_end < 1.0)) {
    throw std::invalid_argument("phase_end: expected 0 < z_end < 1, got " + std::to_string(options.phase_end));
  }
  Demonstration demo = demo_in;
  if (demo.position.rows() < 1) throw std::invalid_argument("demonstration: expected >= 1 DoF, got 0");
  if (!demo.position.allFinite()) throw std::invalid_argument("demonstration position: expected finite values");
  const bool differentiated = demo.velocity.size() == 0 || demo.acceleration.size() == 0;
  ensureDerivatives(demo);
  const int n = static_cast<int>(demo.position.rows());
  const int K = static_cast<int>(demo.position.cols());
  const double dt = demo.sample_period_s;
  const double tau = static_cast<double>(K - 1) * dt;

  PrimitiveParameters p;
  p.formulation = options.formulation;
  p.alpha_y = options.alpha_y;
  p.beta_y = options.beta_y;
  p.alpha_z = alphaZForPhaseEnd(options.phase_end);
  p.duration_s = tau;
  p.basis = GaussianBasis(options.basis_count, p.alpha_z, options.overlap);
  p.substeps = options.substeps;
  p.start_position = demo.position.col(0);
  p.start_velocity = demo.velocity.col(0);
  p.start_acceleration = demo.acceleration.col(0);
  p.goal_position = demo.position.col(K - 1);
  p.goal_velocity = demo.velocity.col(K - 1);
  p.goal_acceleration = Eigen::VectorXd::Zero(n);  // g̈_f = 0 (see header)
  p.amplitude = p.goal_position - p.start_position;
  p.dof_names = demo.dof_names;
  p.weights.setZero(n, p.basis.size());
  p.provenance.set_source(demo.source);
  p.provenance.set_sample_period_s(dt);
  p.provenance.set_first_sample(static_cast<uint32_t>(demo.first_sample));
  p.provenance.set_sample_count(static_cast<uint32_t>(K));
  p.provenance.set_derivative_method(differentiated ? "central differences, 2nd order (one-sided at ends)"
                                                    : "recorded");
  p.provenance.set_regression("lwr (Eq. 12)");
  p.provenance.set_software("ttsim_primitives 0.1");
  p.validate();

  // Phase at the samples and the (unnormalised) basis activations ψ_n(z_k), Eq. 10.
  Eigen::VectorXd z(K);
  for (int k = 0; k < K; ++k) z(k) = CanonicalSystem::phaseAtTime(k * dt, tau, p.alpha_z);
  Eigen::MatrixXd psi(p.basis.size(), K);
  for (int k = 0; k < K; ++k) p.basis.activations(z(k), psi.col(k));

  // A primitive started as demonstrated gives the exact reference r(t) the execution will use.
  Primitive reference_source(p);
  reference_source.startAsDemonstrated();
  Eigen::VectorXd r(n), rd(n), rdd(n);
  Eigen::MatrixXd f_ref(n, K);
  const double ab = p.alpha_y * p.beta_y;
  for (int k = 0; k < K; ++k) {
    const double t = k * dt;
    reference_source.reference(t, r, rd, rdd);
    const double gate = p.formulation == Formulation::kKober2010 ? 1.0 - z(k) : 1.0;
    for (int d = 0; d < n; ++d) {
      // Eq. 9 in error coordinates: f_ref = τ²(θ̈ − r̈) + k(z)(α_y β_y (θ − r) + α_y τ (θ̇ − ṙ)).
      const double e = demo.position(d, k) - r(d);
      const double ed = demo.velocity(d, k) - rd(d);
      f_ref(d, k) = tau * tau * (demo.acceleration(d, k) - rdd(d)) +
                    gate * (ab * e + p.alpha_y * tau * ed);
    }
  }
  // Eq. 12 per basis function and DoF (η = 1 on the demonstration).
  for (int j = 0; j < p.basis.size(); ++j) {
    double den = 0.0;
    for (int k = 0; k < K; ++k) den += psi(j, k) * z(k) * z(k);
    for (int d = 0; d < n; ++d) {
      double num = 0.0;
      for (int k = 0; k < K; ++k) num += psi(j, k) * z(k) * f_ref(d, k);
      p.weights(d, j) = den > 1e-300 ? num / den : 0.0;
    }
  }
  return p;
}

Eigen::VectorXd reproductionRmse(const PrimitiveParameters& params, const Demonstration& demo) {
  Primitive prim(params);
  prim.startAsDemonstrated();
  const int K = static_cast<int>(demo.position.cols());
  if (demo.position.rows() != prim.dofs()) {
    throw std::invalid_argument("demonstration DoFs: expected " + std::to_string(prim.dofs()) +
                                ", got " + std::to_string(demo.position.rows()));
  }
  Eigen::MatrixXd y(prim.dofs(), K), yd(prim.dofs(), K), ydd(prim.dofs(), K);
  prim.rollout(demo.sample_period_s, K - 1, y, yd, ydd);
  return ((y - demo.position).array().square().rowwise().sum() / static_cast<double>(K)).sqrt();
}

}  // namespace ttsim::primitives
