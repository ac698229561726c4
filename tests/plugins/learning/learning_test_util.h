// Fixtures for the learning tests: random vectors from an engine stream and a small movement
// library of random-weight primitives with augmented states.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/rng.h"
#include "plugins/primitives/primitive.h"
#include "tests/plugins/primitives/test_util.h"

namespace ttsim::learning::testing {

inline Eigen::VectorXd uniformVector(RngStream& rng, int n, double lo, double hi) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = rng.uniform(lo, hi);
  return v;
}

// L primitives (7 DoFs, 20 basis functions, demo durations 0.4 … 0.6 s) whose augmented states
// are random hitting points and racket velocities.
inline std::vector<primitives::PrimitiveParameters> randomLibrary(int L, std::uint64_t seed) {
  RngStream rng(seed, "library", "augmented", 0);
  std::vector<primitives::PrimitiveParameters> lib;
  for (int i = 0; i < L; ++i) {
    primitives::PrimitiveParameters p =
        primitives::testing::randomPrimitive(primitives::Formulation::kMuelling2013, 7, 20,
                                             0.4 + 0.2 * i / std::max(1, L - 1), seed * 1000 + i);
    p.name = "p" + std::to_string(i);
    for (int k = 0; k < 3; ++k) p.augmented_state.add_hit_position_m(rng.uniform(-0.5, 0.5));
    for (int k = 0; k < 3; ++k) p.augmented_state.add_racket_velocity_mps(rng.uniform(-1.0, 1.0));
    p.augmented_state.set_time_to_hit_s(rng.uniform(0.3, 0.6));
    lib.push_back(p);
  }
  return lib;
}

}  // namespace ttsim::learning::testing
