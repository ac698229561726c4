// The paper's primitive studies, run from a PrimitiveStudy configuration
// (engine/proto/primitives.proto; examples in scenarios/paper/primitives_*.pbtxt).
//
//   FIG4_GOAL_CHANGE     Fig. 4 / P1: one demonstrated hitting movement (the "hit" segment of a
//                        synthetic stroke, see stroke_synthesis.h) is imitated by the three
//                        formulations; the goal is shifted by goal_shift_rad and the final velocity
//                        by goal_velocity_shift_rad_s on every DoF; final position/velocity errors.
//   FIG5_ACCELERATION    Fig. 5 / P2: the same runs; acceleration profiles and peaks.
//   TABLE2_PERTURBATION  Table 2 / P3: `count` demonstrations; per configuration,
//                        samples_per_configuration movements with per-DoF shifts drawn uniformly
//                        from the configured ranges; error per movement = mean over DoFs of
//                        |y(T_f) − g_f| and |ẏ(T_f) − ġ_f|; mean and sample std over movements.
// Outputs in out_dir: result.json (PrimitiveStudyResult as protobuf JSON), CSV tables, SVG plots,
// and optionally library.pb / library.pbtxt (the imitated primitives).
#pragma once

#include <string>

#include "primitives.pb.h"

namespace ttsim::primitives {

// Runs the study and writes its files into out_dir (created if needed). Deterministic: the same
// configuration gives byte-identical files.
// \throws std::invalid_argument for a bad configuration (message names the field),
//         std::runtime_error on I/O failure.
proto::PrimitiveStudyResult runPrimitiveStudy(const proto::PrimitiveStudy& study,
                                              const std::string& out_dir);

// The five simulated configurations of Table 2 with the paper's reported errors.
void addPaperTable2Configurations(proto::PrimitiveStudy& study);

}  // namespace ttsim::primitives
