#include "plugins/primitives/stroke_library.h"

#include <string>

namespace ttsim::primitives {

StrokePrimitives imitateStroke(const Demonstration& recording, int contact_index,
                               const ImitationOptions& options, const SegmentationOptions& segmentation) {
  // Differentiate the whole recording once, so segment boundaries get central differences.
  const Demonstration full = sliceDemonstration(recording, 0, static_cast<int>(recording.position.cols()) - 1);
  StrokePrimitives out;
  out.segments = segmentStroke(full.velocity, contact_index, segmentation);
  const SampleRange hit = out.segments[Submovement::kHit];
  const double time_to_hit = (hit.last - hit.first) * full.sample_period_s;
  for (int i = 0; i < 4; ++i) {
    const auto sub = static_cast<Submovement>(i);
    const SampleRange r = out.segments[sub];
    PrimitiveParameters p = imitate(sliceDemonstration(full, r.first, r.last), options);
    p.name = std::string(submovementName(sub)) + "-" + formulationName(options.formulation);
    p.provenance.set_segment(submovementName(sub));
    p.augmented_state.set_time_to_hit_s(time_to_hit);
    for (Eigen::Index d = 0; d < full.position.rows(); ++d) {
      p.augmented_state.add_joint_position_rad(full.position(d, contact_index));
      p.augmented_state.add_joint_velocity_rad_s(full.velocity(d, contact_index));
    }
    out.primitive[static_cast<size_t>(i)] = std::move(p);
  }
  return out;
}

}  // namespace ttsim::primitives
