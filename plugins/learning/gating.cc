#include "plugins/learning/gating.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace ttsim::learning {

namespace {

void require(bool ok, const std::string& field, double value, const char* expected) {
  if (!ok)
    throw std::invalid_argument("gating." + field + " = " + std::to_string(value) + ": expected " +
                                expected);
}

}  // namespace

void GatingConfig::validate(int dim) const {
  if (length_scale.size() != dim) {
    throw std::invalid_argument("gating.length_scale: expected " + std::to_string(dim) +
                                " entries (one per augmented-state dimension), got " +
                                std::to_string(length_scale.size()));
  }
  for (Eigen::Index m = 0; m < length_scale.size(); ++m) {
    require(length_scale(m) > 0.0 && std::isfinite(length_scale(m)),
            "length_scale[" + std::to_string(m) + "]", length_scale(m), "a finite value > 0");
  }
  require(prior_precision > 0.0 && std::isfinite(prior_precision), "prior_precision",
          prior_precision, "> 0");
  require(noise_precision > 0.0 && std::isfinite(noise_precision), "noise_precision",
          noise_precision, "> 0");
  require(reward_scale > 0.0 && std::isfinite(reward_scale), "reward_scale", reward_scale, "> 0");
  require(std::isfinite(locality_gain), "locality_gain", locality_gain, "a finite value");
  require(prune_ratio > 0.0 && prune_ratio < 1.0, "prune_ratio", prune_ratio, "a value in (0, 1)");
  require(prune_decay >= 0.0 && prune_decay < 1.0, "prune_decay", prune_decay, "a value in [0, 1)");
  require(exploration_scale >= 0.0 && std::isfinite(exploration_scale), "exploration_scale",
          exploration_scale, "a finite value >= 0");
}

Eigen::VectorXd fittedLengthScale(const Eigen::Ref<const Eigen::MatrixXd>& centres, double factor,
                                  const Eigen::Ref<const Eigen::VectorXd>& fallback) {
  if (fallback.size() != centres.cols()) {
    throw std::invalid_argument("fitted length scale: expected " + std::to_string(centres.cols()) +
                                " fallback widths, got " + std::to_string(fallback.size()));
  }
  require(factor > 0.0 && std::isfinite(factor), "length_scale_fit", factor, "a finite value > 0");
  Eigen::VectorXd ell = fallback;
  const auto n = centres.rows();
  if (n < 2) return ell;
  for (Eigen::Index m = 0; m < centres.cols(); ++m) {
    const double mean = centres.col(m).mean();
    const double sd =
        std::sqrt((centres.col(m).array() - mean).square().sum() / static_cast<double>(n - 1));
    if (sd > 0.0) ell(m) = factor * sd;
  }
  return ell;
}

GatingNetwork::GatingNetwork(GatingConfig config, Eigen::MatrixXd centres)
    : config_(std::move(config)), centres_(std::move(centres)) {
  if (centres_.rows() < 1) throw std::invalid_argument("gating: expected >= 1 primitive, got 0");
  if (!centres_.allFinite())
    throw std::invalid_argument("gating: expected finite augmented states");
  config_.validate(dim());
  inv_length2_ = config_.length_scale.array().square().inverse();
  Eigen::VectorXd prior(featureCount());
  const double gain = config_.fixed_locality ? 0.0 : config_.locality_gain;
  if (config_.bias_feature) {
    prior << 0.0, gain;
  } else {
    prior << gain;
  }
  theta_.assign(static_cast<std::size_t>(size()),
                BayesianRegression(prior, config_.prior_precision, config_.noise_precision));
  pruned_.assign(static_cast<std::size_t>(size()), false);
  peak_ = Eigen::VectorXd::Ones(size());
}

GatingNetwork::GatingNetwork(GatingConfig config, Eigen::MatrixXd centres,
                             std::vector<BayesianRegression> theta, std::vector<bool> pruned,
                             Eigen::VectorXd peak, std::uint64_t observations)
    : GatingNetwork(std::move(config), std::move(centres)) {
  const auto L = static_cast<std::size_t>(size());
  if (theta.size() != L || pruned.size() != L || static_cast<std::size_t>(peak.size()) != L) {
    throw std::invalid_argument("gating state: expected " + std::to_string(L) +
                                " regressions, pruned flags and peaks");
  }
  for (const BayesianRegression& t : theta) {
    if (t.features() != featureCount())
      throw std::invalid_argument("gating state: expected " + std::to_string(featureCount()) +
                                  " features per primitive");
  }
  theta_ = std::move(theta);
  pruned_ = std::move(pruned);
  peak_ = std::move(peak);
  observations_ = observations;
}

int GatingNetwork::activeCount() const {
  return static_cast<int>(std::count(pruned_.begin(), pruned_.end(), false));
}

void GatingNetwork::checkX(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != dim()) {
    throw std::invalid_argument("gating x: expected " + std::to_string(dim()) + ", got " +
                                std::to_string(x.size()));
  }
}

void GatingNetwork::features(int i, const Eigen::Ref<const Eigen::VectorXd>& x,
                             Eigen::Ref<Eigen::VectorXd> phi) const {
  checkX(x);
  const double d2 =
      ((x.transpose() - centres_.row(i)).array().square() * inv_length2_.transpose().array()).sum();
  if (config_.bias_feature) {
    phi(0) = 1.0;
    phi(1) = std::exp(-0.5 * d2);
  } else {
    phi(0) = std::exp(-0.5 * d2);
  }
}

double GatingNetwork::scoreWith(const Eigen::Ref<const Eigen::VectorXd>& theta,
                                const Eigen::Ref<const Eigen::VectorXd>& phi) const {
  const double learned = theta.dot(phi);
  if (!config_.fixed_locality) return learned;
  return config_.locality_gain * phi(featureCount() - 1) + learned;
}

double GatingNetwork::score(int i, const Eigen::Ref<const Eigen::VectorXd>& x) const {
  Features phi(featureCount());
  features(i, x, phi);
  return scoreWith(theta_[static_cast<std::size_t>(i)].mean(), phi);
}

void GatingNetwork::normalise(Eigen::Ref<Eigen::VectorXd> gamma) const {
  // Eq. 2 with ξ = 1/Σ exp(s_j): exp(s_i − top)/Σ exp(s_j − top).
  const double top = gamma.maxCoeff();
  double sum = 0.0;
  for (int i = 0; i < size(); ++i) {
    gamma(i) = pruned(i) ? 0.0 : std::exp(gamma(i) - top);
    sum += gamma(i);
  }
  gamma /= sum;
}

void GatingNetwork::exploringWeights(const Eigen::Ref<const Eigen::VectorXd>& x, RngStream& rng,
                                     Eigen::Ref<Eigen::VectorXd> gamma) const {
  if (config_.exploration == GatingExploration::kNone) {
    weights(x, gamma);
    return;
  }
  checkX(x);
  if (gamma.size() != size()) {
    throw std::invalid_argument("gating weights: expected " + std::to_string(size()) + ", got " +
                                std::to_string(gamma.size()));
  }
  Features phi(featureCount()), theta(featureCount());
  for (int i = 0; i < size(); ++i) {
    if (pruned(i)) {
      gamma(i) = -std::numeric_limits<double>::infinity();
      continue;
    }
    features(i, x, phi);
    const BayesianRegression& r = theta_[static_cast<std::size_t>(i)];
    if (config_.exploration == GatingExploration::kThompson) {
      r.sample(rng, config_.exploration_scale, theta);
      gamma(i) = scoreWith(theta, phi);
    } else {
      gamma(i) = scoreWith(r.mean(), phi) + config_.exploration_scale * r.predictiveStd(phi);
    }
  }
  normalise(gamma);
}

void GatingNetwork::weights(const Eigen::Ref<const Eigen::VectorXd>& x,
                            Eigen::Ref<Eigen::VectorXd> gamma) const {
  checkX(x);
  if (gamma.size() != size()) {
    throw std::invalid_argument("gating weights: expected " + std::to_string(size()) + ", got " +
                                std::to_string(gamma.size()));
  }
  for (int i = 0; i < size(); ++i) {
    gamma(i) = pruned(i) ? -std::numeric_limits<double>::infinity() : score(i, x);
  }
  normalise(gamma);
}

void GatingNetwork::update(const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& coefficients, double reward) {
  checkX(x);
  if (coefficients.size() != size()) {
    throw std::invalid_argument("gating coefficients: expected " + std::to_string(size()) +
                                ", got " + std::to_string(coefficients.size()));
  }
  Features phi(featureCount());
  const double target = config_.reward_scale * reward;
  for (int i = 0; i < size(); ++i) {
    if (pruned(i)) continue;
    features(i, x, phi);
    theta_[static_cast<std::size_t>(i)].update(phi, coefficients(i), target);
  }
}

void GatingNetwork::observe(const Eigen::Ref<const Eigen::VectorXd>& gamma) {
  if (gamma.size() != size()) {
    throw std::invalid_argument("gating observe: expected " + std::to_string(size()) + ", got " +
                                std::to_string(gamma.size()));
  }
  const double top = gamma.maxCoeff();
  if (!(top > 0.0)) return;
  for (int i = 0; i < size(); ++i) {
    peak_(i) = std::max(gamma(i) / top, config_.prune_decay * peak_(i));
  }
  ++observations_;
}

int GatingNetwork::prune() {
  if (observations_ < config_.prune_min_observations) return 0;
  int removed = 0;
  for (int i = 0; i < size(); ++i) {
    if (pruned(i) || peak_(i) >= config_.prune_ratio || activeCount() <= 1) continue;
    pruned_[static_cast<std::size_t>(i)] = true;
    ++removed;
  }
  return removed;
}

}  // namespace ttsim::learning
