#include "plugins/learning/crkr.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ttsim::learning {

namespace {

std::string sizeMessage(const std::string& what, Eigen::Index expected, Eigen::Index got) {
  return what + ": expected " + std::to_string(expected) + ", got " + std::to_string(got);
}

}  // namespace

void CrkrConfig::validate() {
  if (state_dim < 1)
    throw std::invalid_argument("crkr.state_dim: expected >= 1, got " + std::to_string(state_dim));
  if (output_dim < 1) {
    throw std::invalid_argument("crkr.output_dim: expected >= 1, got " +
                                std::to_string(output_dim));
  }
  if (!(ridge > 0.0) || !std::isfinite(ridge)) {
    throw std::invalid_argument("crkr.ridge: expected a finite value > 0, got " +
                                std::to_string(ridge));
  }
  if (length_scale.size() != state_dim) {
    throw std::invalid_argument(
        sizeMessage("crkr.kernel_length_scale", state_dim, length_scale.size()));
  }
  for (Eigen::Index m = 0; m < length_scale.size(); ++m) {
    if (!(length_scale(m) > 0.0) || !std::isfinite(length_scale(m))) {
      throw std::invalid_argument("crkr.kernel_length_scale[" + std::to_string(m) +
                                  "]: expected a finite value > 0, got " +
                                  std::to_string(length_scale(m)));
    }
  }
  if (prior_mean.size() == 0) prior_mean = Eigen::VectorXd::Zero(output_dim);
  if (exploration_scale.size() == 0) exploration_scale = Eigen::VectorXd::Ones(output_dim);
  if (prior_mean.size() != output_dim) {
    throw std::invalid_argument(sizeMessage("crkr.prior_mean", output_dim, prior_mean.size()));
  }
  if (!prior_mean.allFinite())
    throw std::invalid_argument("crkr.prior_mean: expected finite values");
  if (prior_slope.size() != 0 || prior_state.size() != 0) {
    if (prior_slope.rows() != output_dim || prior_slope.cols() != state_dim) {
      throw std::invalid_argument("crkr.prior_slope: expected " + std::to_string(output_dim) +
                                  " x " + std::to_string(state_dim) + ", got " +
                                  std::to_string(prior_slope.rows()) + " x " +
                                  std::to_string(prior_slope.cols()));
    }
    if (prior_state.size() != state_dim)
      throw std::invalid_argument(sizeMessage("crkr.prior_state", state_dim, prior_state.size()));
    if (!prior_slope.allFinite() || !prior_state.allFinite())
      throw std::invalid_argument("crkr.prior_slope, prior_state: expected finite values");
  }
  if (exploration_scale.size() != output_dim) {
    throw std::invalid_argument(
        sizeMessage("crkr.exploration_scale", output_dim, exploration_scale.size()));
  }
  if (!exploration_scale.allFinite() || (exploration_scale.array() < 0.0).any()) {
    throw std::invalid_argument("crkr.exploration_scale: expected finite values >= 0");
  }
  if (kernel_projection.size() != 0) {
    if (kernel_projection.cols() != state_dim) {
      throw std::invalid_argument(
          sizeMessage("crkr.kernel_projection (columns)", state_dim, kernel_projection.cols()));
    }
    if (!kernel_projection.allFinite())
      throw std::invalid_argument("crkr.kernel_projection: expected finite values");
  }
  if (exploration_covariance.size() != 0) {
    if (exploration_covariance.rows() != output_dim || exploration_covariance.cols() != output_dim) {
      throw std::invalid_argument("crkr.exploration_covariance: expected " +
                                  std::to_string(output_dim) + " x " + std::to_string(output_dim) +
                                  ", got " + std::to_string(exploration_covariance.rows()) + " x " +
                                  std::to_string(exploration_covariance.cols()));
    }
    if (!exploration_covariance.allFinite() ||
        !exploration_covariance.isApprox(exploration_covariance.transpose(), 1e-12)) {
      throw std::invalid_argument("crkr.exploration_covariance: expected a finite symmetric matrix");
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(exploration_covariance);
    if (llt.info() != Eigen::Success) {
      throw std::invalid_argument("crkr.exploration_covariance: expected a positive definite matrix");
    }
  }
}

Crkr::Crkr(CrkrConfig config) : config_(std::move(config)) {
  config_.validate();
  inv_length2_ = config_.length_scale.array().square().inverse();
  if (config_.kernel_projection.size() != 0)
    metric_ = config_.kernel_projection.transpose() * config_.kernel_projection;
  if (config_.exploration_covariance.size() != 0) {
    const Eigen::LLT<Eigen::MatrixXd> llt(config_.exploration_covariance);
    explore_factor_ = llt.matrixL();
  }
  reserve(16);
}

void Crkr::reserve(int capacity) {
  if (capacity <= states_.rows()) return;
  states_.conservativeResize(capacity, config_.state_dim);
  deltas_.conservativeResize(capacity, config_.output_dim);
  costs_.conservativeResize(capacity);
  lt_.conservativeResize(capacity, capacity);
  w_.conservativeResize(capacity, config_.output_dim);
  k_.resize(capacity);
  v_.resize(capacity);
}

double Crkr::kernel(const Eigen::Ref<const Eigen::VectorXd>& a,
                    const Eigen::Ref<const Eigen::VectorXd>& b) const {
  if (metric_.size() != 0) {
    const Eigen::VectorXd d = a - b;
    return std::exp(-0.5 * d.dot(metric_ * d));
  }
  return std::exp(-0.5 * ((a - b).array().square() * inv_length2_.array()).sum());
}

// out = L⁻¹ rhs over the first n_ entries. Row i of L is column i of lt_ (contiguous), so the
// forward substitution is one dot product per row.
void Crkr::forwardSolve(const Eigen::VectorXd& rhs, Eigen::VectorXd& out) const {
  for (int i = 0; i < n_; ++i) {
    out(i) = (rhs(i) - lt_.col(i).head(i).dot(out.head(i))) / lt_(i, i);
  }
}

void Crkr::priorMean(const Eigen::Ref<const Eigen::VectorXd>& state,
                     Eigen::Ref<Eigen::VectorXd> out) const {
  out = config_.prior_mean;
  if (config_.prior_slope.size() != 0)
    out.noalias() += config_.prior_slope * (state - config_.prior_state);
}

void Crkr::add(const Eigen::Ref<const Eigen::VectorXd>& state,
               const Eigen::Ref<const Eigen::VectorXd>& delta, double cost) {
  if (state.size() != config_.state_dim)
    throw std::invalid_argument(sizeMessage("crkr state", config_.state_dim, state.size()));
  if (delta.size() != config_.output_dim) {
    throw std::invalid_argument(sizeMessage("crkr delta", config_.output_dim, delta.size()));
  }
  if (!state.allFinite() || !delta.allFinite())
    throw std::invalid_argument("crkr sample: expected finite state and delta");
  if (!(cost > 0.0) || !std::isfinite(cost)) {
    throw std::invalid_argument("crkr cost: expected a finite value > 0, got " +
                                std::to_string(cost));
  }
  if (n_ == states_.rows()) reserve(2 * n_);
  for (int j = 0; j < n_; ++j) k_(j) = kernel(states_.row(j).transpose(), state);
  forwardSolve(k_, v_);
  const double lsq = v_.head(n_).squaredNorm();
  // 1 + λc − lᵀl is the Schur complement of K + λC; analytically >= λc > 0 (K is PSD).
  const double d2 = std::max(1.0 + config_.ridge * cost - lsq, config_.ridge * cost * 1e-12);
  const double d = std::sqrt(d2);
  lt_.col(n_).head(n_) = v_.head(n_);
  lt_(n_, n_) = d;
  Eigen::VectorXd target(config_.output_dim);
  priorMean(state, target);
  target = delta - target;
  if (n_ > 0) target.noalias() -= w_.topRows(n_).transpose() * v_.head(n_);
  w_.row(n_) = target.transpose() / d;
  states_.row(n_) = state.transpose();
  deltas_.row(n_) = delta.transpose();
  costs_(n_) = cost;
  ++n_;
}

double Crkr::predict(const Eigen::Ref<const Eigen::VectorXd>& state,
                     Eigen::Ref<Eigen::VectorXd> mean) const {
  if (state.size() != config_.state_dim)
    throw std::invalid_argument(sizeMessage("crkr state", config_.state_dim, state.size()));
  if (mean.size() != config_.output_dim) {
    throw std::invalid_argument(sizeMessage("crkr mean", config_.output_dim, mean.size()));
  }
  for (int j = 0; j < n_; ++j) k_(j) = kernel(states_.row(j).transpose(), state);
  forwardSolve(k_, v_);
  priorMean(state, mean);
  if (n_ > 0) mean.noalias() += w_.topRows(n_).transpose() * v_.head(n_);
  return std::max(0.0, 1.0 + config_.ridge - v_.head(n_).squaredNorm());
}

double Crkr::variance(const Eigen::Ref<const Eigen::VectorXd>& state) const {
  Eigen::VectorXd mean(config_.output_dim);
  return predict(state, mean);
}

void Crkr::sample(const Eigen::Ref<const Eigen::VectorXd>& state, RngStream& rng,
                  Eigen::Ref<Eigen::VectorXd> delta) const {
  const double sigma = std::sqrt(predict(state, delta));
  if (explore_factor_.size() == 0) {
    for (int o = 0; o < config_.output_dim; ++o)
      delta(o) += sigma * config_.exploration_scale(o) * rng.normal();
    return;
  }
  Eigen::VectorXd z(config_.output_dim);
  for (int o = 0; o < config_.output_dim; ++o) z(o) = sigma * rng.normal();
  delta.noalias() += explore_factor_.triangularView<Eigen::Lower>() * z;
}

Eigen::MatrixXd Crkr::factor() const {
  Eigen::MatrixXd out = lt_.topLeftCorner(n_, n_).transpose();
  return out.triangularView<Eigen::Lower>();
}

Eigen::MatrixXd Crkr::gram() const {
  Eigen::MatrixXd a(n_, n_);
  for (int i = 0; i < n_; ++i) {
    for (int j = 0; j < n_; ++j)
      a(i, j) = kernel(states_.row(i).transpose(), states_.row(j).transpose());
    a(i, i) += config_.ridge * costs_(i);
  }
  return a;
}

void Crkr::batchFactor(Eigen::MatrixXd& factor, Eigen::MatrixXd& whitened) const {
  const Eigen::LLT<Eigen::MatrixXd> llt(gram());
  factor = llt.matrixL();
  Eigen::MatrixXd centred(n_, config_.output_dim);
  Eigen::VectorXd m(config_.output_dim);
  for (int j = 0; j < n_; ++j) {
    priorMean(states_.row(j).transpose(), m);
    centred.row(j) = deltas_.row(j) - m.transpose();
  }
  whitened = llt.matrixL().solve(centred);
}

}  // namespace ttsim::learning
