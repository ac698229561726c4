// Protobuf serialisation of primitives and movement libraries (engine/proto/primitives.proto).
// Doubles are stored as IEEE doubles (binary wire format) or with round-trip precision (text
// format), so a round trip reproduces every parameter bit for bit and hence the roll-out.
#pragma once

#include <string>
#include <vector>

#include "plugins/primitives/primitive.h"
#include "primitives.pb.h"

namespace ttsim::primitives {

proto::DmpModel toProto(const PrimitiveParameters& params);
// \throws std::invalid_argument naming the field if the message is incomplete or inconsistent
// (e.g. "dof[2].weight: expected 30, got 29").
PrimitiveParameters fromProto(const proto::DmpModel& model);

proto::DmpLibrary toProto(const std::vector<PrimitiveParameters>& library, const std::string& name);
std::vector<PrimitiveParameters> fromProto(const proto::DmpLibrary& library);

// Files: binary wire format (*.pb) or text format (*.pbtxt), chosen by the extension.
// \throws std::runtime_error on I/O or parse errors (message names the path).
void writeLibrary(const proto::DmpLibrary& library, const std::string& path);
proto::DmpLibrary readLibrary(const std::string& path);

}  // namespace ttsim::primitives
