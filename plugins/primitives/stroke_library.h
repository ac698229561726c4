// A recorded stroke → its four submovement primitives (IJRR 2013, §3.3.2: "We created the
// movement library of DMPs for each movement recorded from the human teacher").
#pragma once

#include <array>

#include "plugins/primitives/imitation.h"
#include "plugins/primitives/segmentation.h"

namespace ttsim::primitives {

struct StrokePrimitives {
  StrokeSegments segments;
  std::array<PrimitiveParameters, 4> primitive;  // indexed by Submovement
};

// Differentiates the recording if needed (imitation.h), segments it at ball contact, the
// direction change and the stop (segmentation.h), and imitates every submovement with `options`.
// Consecutive primitives share their boundary sample, so the goal of one is the start of the next.
// provenance.segment is the submovement's name; augmented_state.time_to_hit_s is the hit
// segment's duration and the joint state at contact is stored with every primitive.
// \throws std::invalid_argument as segmentStroke() and imitate().
StrokePrimitives imitateStroke(const Demonstration& recording, int contact_index,
                               const ImitationOptions& options,
                               const SegmentationOptions& segmentation = {});

}  // namespace ttsim::primitives
