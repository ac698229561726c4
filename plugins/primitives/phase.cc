#include "plugins/primitives/phase.h"

#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ttsim::primitives {

double alphaZForPhaseEnd(double phase_end) {
  if (!(phase_end > 0.0 && phase_end < 1.0)) {
    throw std::invalid_argument("phase_end: expected 0 < z_end < 1, got " +
                                std::to_string(phase_end));
  }
  return -std::log(phase_end);
}

CanonicalSystem::CanonicalSystem(double alpha_z) : alpha_z_(alpha_z) {
  if (!(alpha_z > 0.0)) {
    throw std::invalid_argument("alpha_z: expected > 0, got " + std::to_string(alpha_z));
  }
}

void CanonicalSystem::reset(double tau_s) {
  setTau(tau_s);
  z_ = 1.0;
  t_ = 0.0;
}

void CanonicalSystem::setTau(double tau_s) {
  if (!(tau_s > 0.0)) {
    throw std::invalid_argument("tau_s: expected > 0, got " + std::to_string(tau_s));
  }
  tau_s_ = tau_s;
}

// Exact solution of Eq. 5 over one step with τ held constant.
void CanonicalSystem::step(double dt_s) {
  z_ = phaseAfter(dt_s);
  t_ += dt_s;
}

double CanonicalSystem::phaseAfter(double dt_s) const {
  return z_ * std::exp(-alpha_z_ * dt_s / tau_s_);
}

double CanonicalSystem::phaseAtTime(double t_s, double tau_s, double alpha_z) {
  return std::exp(-alpha_z * t_s / tau_s);
}

double CanonicalSystem::timeAtPhase(double z, double tau_s, double alpha_z) {
  return -tau_s * std::log(z) / alpha_z;
}

GaussianBasis::GaussianBasis(int count, double alpha_z, double overlap) : overlap_(overlap) {
  if (count < 2) {
    throw std::invalid_argument("basis count: expected >= 2, got " + std::to_string(count));
  }
  if (!(alpha_z > 0.0)) {
    throw std::invalid_argument("alpha_z: expected > 0, got " + std::to_string(alpha_z));
  }
  if (!(overlap > 0.0 && overlap < 1.0)) {
    throw std::invalid_argument("overlap: expected 0 < overlap < 1, got " +
                                std::to_string(overlap));
  }
  centres_.resize(count);
  widths_.resize(count);
  // μ_j: phases of equally spaced times j·T_f/(N−1), i.e. exp(−α_z j/(N−1)).
  for (int j = 0; j < count; ++j) {
    centres_(j) = std::exp(-alpha_z * static_cast<double>(j) / static_cast<double>(count - 1));
  }
  // ρ_j such that ψ_j(μ_{j+1}) = overlap.
  const double log_overlap = -std::log(overlap);
  for (int j = 0; j + 1 < count; ++j) {
    const double d = centres_(j + 1) - centres_(j);
    widths_(j) = log_overlap / (d * d);
  }
  widths_(count - 1) = widths_(count - 2);
}

GaussianBasis::GaussianBasis(const Eigen::Ref<const Eigen::VectorXd>& centres,
                             const Eigen::Ref<const Eigen::VectorXd>& widths, double overlap)
    : centres_(centres), widths_(widths), overlap_(overlap) {
  if (centres.size() < 1) throw std::invalid_argument("basis: expected >= 1 centre, got 0");
  if (widths.size() != centres.size()) {
    throw std::invalid_argument("basis widths: expected " + std::to_string(centres.size()) +
                                ", got " + std::to_string(widths.size()));
  }
  for (Eigen::Index j = 0; j < widths.size(); ++j) {
    if (!(widths(j) > 0.0)) {
      throw std::invalid_argument("basis width " + std::to_string(j) + ": expected > 0, got " +
                                  std::to_string(widths(j)));
    }
  }
}

void GaussianBasis::activations(double z, Eigen::Ref<Eigen::VectorXd> psi) const {
  assert(psi.size() == centres_.size());
  for (Eigen::Index j = 0; j < centres_.size(); ++j) {
    const double d = z - centres_(j);
    psi(j) = std::exp(-widths_(j) * d * d);
  }
}

void GaussianBasis::normalisedActivations(double z, Eigen::Ref<Eigen::VectorXd> psi) const {
  activations(z, psi);
  const double sum = psi.sum();
  // Every ψ underflowing would need |z − μ_j| > ~27/sqrt(ρ_j) for all j: impossible for phases
  // in (0, 1] with the default rule, but defined anyway (f = 0) rather than NaN.
  if (sum > 0.0) {
    psi /= sum;
  } else {
    psi.setZero();
  }
}

}  // namespace ttsim::primitives
