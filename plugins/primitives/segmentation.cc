#include "plugins/primitives/segmentation.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ttsim::primitives {

const char* submovementName(Submovement s) {
  switch (s) {
    case Submovement::kPrepare: return "prepare";
    case Submovement::kHit: return "hit";
    case Submovement::kFollowThrough: return "follow_through";
    case Submovement::kReturn: return "return";
  }
  return "unknown";
}

StrokeSegments segmentStroke(const Eigen::Ref<const Eigen::MatrixXd>& velocity, int contact_index,
                             const SegmentationOptions& options) {
  const auto K = static_cast<int>(velocity.cols());
  if (velocity.rows() < 1 || K < 5) {
    throw std::invalid_argument("segmentStroke: expected >= 1 DoF and >= 5 samples, got " +
                                std::to_string(velocity.rows()) + "x" + std::to_string(K));
  }
  if (!(contact_index > 0 && contact_index < K - 1)) {
    throw std::invalid_argument("contact_index: expected in (0, " + std::to_string(K - 1) +
                                "), got " + std::to_string(contact_index));
  }
  const Eigen::VectorXd vc = velocity.col(contact_index);
  const double vc_norm = vc.norm();
  if (!(vc_norm > 0.0)) throw std::invalid_argument("segmentStroke: zero joint velocity at contact");
  const Eigen::VectorXd u = vc / vc_norm;
  const Eigen::VectorXd s = velocity.transpose() * u;  // projected velocity, size K

  auto pick = [&](int a, int b) { return std::abs(s(a)) <= std::abs(s(b)) ? a : b; };
  int hit_start = -1;
  for (int k = contact_index; k > 0; --k) {
    if (s(k - 1) <= 0.0 && s(k) > 0.0) {
      hit_start = pick(k - 1, k);
      break;
    }
  }
  if (hit_start < 0) throw std::invalid_argument("segmentStroke: no change of direction before contact");
  int ft_end = -1;
  for (int k = contact_index; k + 1 < K; ++k) {
    if (s(k) > 0.0 && s(k + 1) <= 0.0) {
      ft_end = pick(k, k + 1);
      break;
    }
  }
  const Eigen::VectorXd speed = velocity.colwise().norm().transpose();
  const double threshold = options.onset_fraction * speed.maxCoeff();
  if (ft_end < 0) {
    // The arm came to (near) rest without reversing along u — e.g. a follow-through that ends
    // at zero velocity and a return that sets off in the same projected direction: the stop is
    // the first local minimum of the joint speed below the rest threshold.
    for (int k = contact_index + 1; k + 1 < K; ++k) {
      if (speed(k) < threshold && speed(k) <= speed(k - 1) && speed(k) <= speed(k + 1)) {
        ft_end = k;
        break;
      }
    }
  }
  if (ft_end < 0) throw std::invalid_argument("segmentStroke: the movement does not stop after contact");
  int onset = 0;
  while (onset < hit_start && !(speed(onset) > threshold)) ++onset;
  int rest = K - 1;
  while (rest > ft_end && !(speed(rest) > threshold)) --rest;
  if (onset >= hit_start) onset = 0;

  StrokeSegments out;
  out.segment[0] = {onset, hit_start};
  out.segment[1] = {hit_start, contact_index};
  out.segment[2] = {contact_index, ft_end};
  out.segment[3] = {ft_end, rest > ft_end ? rest : K - 1};
  return out;
}

}  // namespace ttsim::primitives
