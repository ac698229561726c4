#include "plugins/learning/bayesian_regression.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ttsim::learning {

namespace {

void checkPositive(double v, const char* what) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string(what) + ": expected a finite value > 0, got " +
                                std::to_string(v));
  }
}

}  // namespace

BayesianRegression::BayesianRegression(const Eigen::Ref<const Eigen::VectorXd>& prior_mean,
                                       double prior_precision, double noise_precision)
    : prior_mean_(prior_mean), alpha_(prior_precision), beta_(noise_precision) {
  if (prior_mean_.size() < 1)
    throw std::invalid_argument("regression features: expected >= 1, got 0");
  if (!prior_mean_.allFinite())
    throw std::invalid_argument("regression prior_mean: expected finite values");
  checkPositive(alpha_, "prior_precision");
  checkPositive(beta_, "noise_precision");
  const auto p = prior_mean_.size();
  precision_ = alpha_ * Eigen::MatrixXd::Identity(p, p);
  information_ = alpha_ * prior_mean_;
  mean_ = prior_mean_;
}

BayesianRegression::BayesianRegression(const Eigen::Ref<const Eigen::VectorXd>& prior_mean,
                                       double prior_precision, double noise_precision,
                                       const Eigen::Ref<const Eigen::MatrixXd>& precision,
                                       const Eigen::Ref<const Eigen::VectorXd>& information,
                                       double evidence, std::uint64_t updates)
    : BayesianRegression(prior_mean, prior_precision, noise_precision) {
  const auto p = prior_mean_.size();
  if (precision.rows() != p || precision.cols() != p || information.size() != p) {
    throw std::invalid_argument("regression state: expected a " + std::to_string(p) + "x" +
                                std::to_string(p) + " precision and " + std::to_string(p) +
                                " information entries");
  }
  if (!precision.allFinite() || !information.allFinite()) {
    throw std::invalid_argument("regression state: expected finite values");
  }
  precision_ = precision;
  information_ = information;
  evidence_ = evidence;
  updates_ = updates;
  solve();
}

void BayesianRegression::update(const Eigen::Ref<const Eigen::VectorXd>& phi, double weight,
                                double target) {
  if (phi.size() != mean_.size()) {
    throw std::invalid_argument("regression phi: expected " + std::to_string(mean_.size()) +
                                ", got " + std::to_string(phi.size()));
  }
  if (!phi.allFinite() || !std::isfinite(target))
    throw std::invalid_argument("regression: expected finite phi and target");
  if (!(weight >= 0.0) || !std::isfinite(weight)) {
    throw std::invalid_argument("regression weight: expected a finite value >= 0, got " +
                                std::to_string(weight));
  }
  ++updates_;
  if (weight == 0.0) return;
  const double bc = beta_ * weight;
  precision_.noalias() += bc * phi * phi.transpose();
  information_ += (bc * target) * phi;
  evidence_ += weight;
  solve();
}

void BayesianRegression::solve() {
  mean_ = precision_.llt().solve(information_);
}

double BayesianRegression::predictiveStd(const Eigen::Ref<const Eigen::VectorXd>& phi) const {
  if (phi.size() != mean_.size()) {
    throw std::invalid_argument("regression phi: expected " + std::to_string(mean_.size()) +
                                ", got " + std::to_string(phi.size()));
  }
  return std::sqrt(std::max(0.0, phi.dot(precision_.llt().solve(phi))));
}

void BayesianRegression::sample(RngStream& rng, double scale,
                                Eigen::Ref<Eigen::VectorXd> theta) const {
  if (theta.size() != mean_.size()) {
    throw std::invalid_argument("regression sample: expected " + std::to_string(mean_.size()) +
                                " entries, got " + std::to_string(theta.size()));
  }
  if (!(scale >= 0.0) || !std::isfinite(scale)) {
    throw std::invalid_argument("regression sample scale: expected a finite value >= 0, got " +
                                std::to_string(scale));
  }
  Eigen::VectorXd z(mean_.size());
  for (Eigen::Index k = 0; k < z.size(); ++k) z(k) = rng.normal();
  const Eigen::LLT<Eigen::MatrixXd> llt(precision_);
  llt.matrixU().solveInPlace(z);  // U = Lᵀ: z ← L⁻ᵀz
  theta = mean_ + scale * z;
}

Eigen::MatrixXd BayesianRegression::covariance() const {
  return precision_.llt().solve(Eigen::MatrixXd::Identity(precision_.rows(), precision_.cols()));
}

}  // namespace ttsim::learning
