// Shared fixtures for the primitive tests: random-weight primitives and a synthetic hit segment.
#pragma once

#include <cstdint>

#include "plugins/primitives/imitation.h"
#include "plugins/primitives/primitive.h"
#include "plugins/primitives/segmentation.h"
#include "plugins/primitives/stroke_synthesis.h"

namespace ttsim::primitives::testing {

// A primitive with `dofs` DoFs, N basis functions, duration T and weights uniform in
// [−weight_scale, weight_scale] from a fixed-seed counter-based generator.
inline PrimitiveParameters randomPrimitive(Formulation f, int dofs, int basis, double duration_s,
                                           uint64_t seed, double weight_scale = 50.0) {
  PrimitiveParameters p;
  p.formulation = f;
  p.duration_s = duration_s;
  p.basis = GaussianBasis(basis, p.alpha_z, 0.5);
  p.weights.resize(dofs, basis);
  const CounterRng rng(seed, 1);
  for (int d = 0; d < dofs; ++d) {
    for (int j = 0; j < basis; ++j) {
      p.weights(d, j) = rng.uniform(static_cast<uint64_t>(d * basis + j), -weight_scale, weight_scale);
    }
  }
  p.start_position.resize(dofs);
  p.start_velocity.resize(dofs);
  p.start_acceleration.resize(dofs);
  p.goal_position.resize(dofs);
  p.goal_velocity.resize(dofs);
  for (int d = 0; d < dofs; ++d) {
    p.start_position(d) = rng.uniform(1000 + d, -1.0, 1.0);
    p.start_velocity(d) = rng.uniform(2000 + d, -0.5, 0.5);
    p.start_acceleration(d) = rng.uniform(3000 + d, -2.0, 2.0);
    p.goal_position(d) = p.start_position(d) + rng.uniform(4000 + d, -1.0, 1.0);
    p.goal_velocity(d) = rng.uniform(5000 + d, -2.0, 2.0);
  }
  p.goal_acceleration = Eigen::VectorXd::Zero(dofs);
  p.amplitude = p.goal_position - p.start_position;
  return p;
}

// The hit segment of synthetic stroke (seed, 0), derivatives from central differences of the
// whole recording.
inline Demonstration hitSegment(uint64_t seed = 1, double noise_std_rad = 0.0) {
  StrokeOptions so;
  so.noise_std_rad = noise_std_rad;
  const SyntheticStroke stroke = synthesizeStroke(seed, 0, so);
  Demonstration rec = stroke.recording;
  rec.velocity.resize(rec.position.rows(), rec.position.cols());
  rec.acceleration.resize(rec.position.rows(), rec.position.cols());
  differentiate(rec.position, rec.sample_period_s, rec.velocity, rec.acceleration);
  const StrokeSegments seg = segmentStroke(rec.velocity, stroke.contact_index);
  return sliceDemonstration(rec, seg[Submovement::kHit].first, seg[Submovement::kHit].last);
}

}  // namespace ttsim::primitives::testing
