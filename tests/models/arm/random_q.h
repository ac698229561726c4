// A configuration drawn uniformly inside the WAM's joint limits, for the arm model tests.
#pragma once

#include <random>

#include "models/arm/arm_interface.h"
#include "models/arm/arm_params.h"

namespace ttsim::arm::testing {

inline Vector7d randomQ(std::mt19937_64& rng) {
  const auto& p = wam7wParams();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Vector7d q;
  for (int i = 0; i < kDof; ++i) {
    q[i] = p.joint(i).q_min_rad() + (p.joint(i).q_max_rad() - p.joint(i).q_min_rad()) * u(rng);
  }
  return q;
}

}  // namespace ttsim::arm::testing
