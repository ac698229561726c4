// P6 (IJRR 2013 §3.3.2, Fig. 8): MoMP over a library of demonstrated hitting movements, measured
// by the joint-velocity error at the hitting point. Run from a scenario's
// `primitive_study { kind: PRIMITIVE_STUDY_FIG8_MOMP ... }` block (`ttsim run`).
//
// Protocol. The library is the hit primitive of each of `demonstration.count` synthetic strokes
// (imitation as in Algorithm 3); its augmented state x_i = [q_hit, q̇_hit, T] (joint position and
// velocity at the contact, duration of the hit segment). A situation is the hit segment of a
// held-out stroke (situation_seed): the movement starts from its start state and must reach its
// q_hit with its q̇_hit at its T. The error of a movement is the mean over the last error_dofs
// joints of |q̇(T) − q̇_hit| of the primitive's output (the arm is taken to track the DMP
// exactly), the reward exp(−‖q̇(T) − q̇_hit‖₂) over the same joints (the paper's reward).
// Reported: each primitive alone over the evaluation situations (min and max of the means), MoMP
// with the prior gating ("untrained"), and after train_trials learning trials in mixing mode,
// the same policy choosing only its best primitive ("best") and mixing ("mix"), with the mean
// effective number of mixed primitives 1/Σc²; and the Fig. 8b sweep of the library size.
#pragma once

#include <string>

#include "primitives.pb.h"

namespace ttsim::learning {

// Writes result.json, fig8a.csv, fig8b.csv and train_curve.csv into out_dir.
// \throws std::invalid_argument naming the field on a bad study configuration.
proto::PrimitiveStudyResult runMompVelocityStudy(const proto::PrimitiveStudy& study,
                                                 const std::string& out_dir);

}  // namespace ttsim::learning
