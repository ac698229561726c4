// Segmentation of a recorded stroke into its four submovements (IJRR 2013, §3.3.2): prepare
// (racket moves backwards), hit (forward movement up to ball contact), follow-through (until the
// velocity goes to zero) and return (back to the rest posture). Boundaries are the events the
// paper names: ball contact, zero velocity and change of movement direction.
//
// Multi-DoF rule: the "movement direction" is the sign of the joint velocity projected on the
// hitting direction u = q̇(t_c)/‖q̇(t_c)‖ at contact, s(t) = uᵀq̇(t). Searching outward from the
// contact (where the arm is fast, so noise cannot fake a crossing):
//   hit start        = last sign change of s before contact (backward → forward);
//   follow-through end = first sign change of s after contact (the forward motion stops), or,
//                        if s never reverses, the first local minimum of ‖q̇‖ below the rest
//                        threshold (the arm stops, then moves on in the same direction);
// each at the sample with the smaller |s| of the crossing pair. The prepare segment starts at the
// movement onset (first sample with ‖q̇‖ > onset_fraction · max‖q̇‖) and the return segment ends
// at the last such sample (the arm at rest again).
#pragma once

#include <array>

#include <Eigen/Core>

namespace ttsim::primitives {

enum class Submovement { kPrepare = 0, kHit = 1, kFollowThrough = 2, kReturn = 3 };
const char* submovementName(Submovement s);  // "prepare" | "hit" | "follow_through" | "return"

// Inclusive sample range [first, last]; consecutive segments share their boundary sample.
struct SampleRange {
  int first = 0;
  int last = 0;
};

struct StrokeSegments {
  std::array<SampleRange, 4> segment;  // indexed by Submovement
  const SampleRange& operator[](Submovement s) const { return segment[static_cast<int>(s)]; }
};

struct SegmentationOptions {
  double onset_fraction = 0.02;  // rest threshold, fraction of the peak joint speed
};

// \param velocity       dofs × K joint velocities [rad/s] of the recording.
// \param contact_index  sample of ball contact (0 < contact_index < K − 1).
// \throws std::invalid_argument on a bad index, a zero velocity at contact, or if a boundary
//         (direction change before contact, stop after contact) does not exist.
StrokeSegments segmentStroke(const Eigen::Ref<const Eigen::MatrixXd>& velocity, int contact_index,
                             const SegmentationOptions& options = {});

}  // namespace ttsim::primitives
