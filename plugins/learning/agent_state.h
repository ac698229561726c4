// Snapshot state of the learning agents (engine/proto/learning.proto): what a MoMP/CrKR agent
// returns from Component::saveState() at a trial boundary and restores in loadState(), so that a
// killed study resumes to the same digest.
//
// Exactness: every double is stored as an IEEE double. CrKR is restored by re-appending its
// samples in their original order, which reproduces the incremental Cholesky factor bit for bit
// (a batch refit would differ in the last bits and change every later draw). The regression
// state is stored in information form (P, b) and θ recomputed by the same solve.
#pragma once

#include <string>

#include "learning.pb.h"
#include "plugins/learning/crkr.h"
#include "plugins/learning/gating.h"
#include "plugins/learning/momp.h"

namespace ttsim::learning {

proto::CrkrState toProto(const Crkr& crkr);
// \throws std::runtime_error if the message is not a consistent CrKR state (names the field).
Crkr crkrFromProto(const proto::CrkrState& state);

proto::BayesianRegressionState toProto(const BayesianRegression& regression);
BayesianRegression regressionFromProto(const proto::BayesianRegressionState& state);

// \throws std::invalid_argument for a value that is not a GatingExploration.
GatingExploration explorationFromProto(proto::GatingExploration e);

proto::GatingState toProto(const GatingNetwork& gating);
GatingNetwork gatingFromProto(const proto::GatingState& state);

proto::MompState toProto(const MompPolicy& policy);
MompPolicy mompFromProto(const proto::MompState& state);

// Deterministic binary bytes of a state message (for saveState()).
std::string serialize(const google::protobuf::Message& message);
// \throws std::runtime_error naming `what` if the bytes do not parse.
void parse(const std::string& bytes, google::protobuf::Message& message, const std::string& what);

}  // namespace ttsim::learning
