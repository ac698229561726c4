// The WAM's parameters: the embedded data file models/arm/wam7w.pbtxt, parsed and validated.
//
// The numbers live in one place (the .pbtxt, with its sources); this module parses it into
// ttsim::proto::ArmParams (engine/proto/arm.proto) once, at load, and checks every field so
// the hot paths never have to. No Simbody here: planners and the hardware bridge may link it.
#pragma once

#include <stdexcept>
#include <string>

#include "arm.pb.h"

namespace ttsim::arm {

/// ArmParams.schema_version this code reads.
inline constexpr unsigned kArmSchemaVersion = 1;
/// The WAM has seven joints; every per-joint array in this module has this size.
inline constexpr int kDof = 7;

/// Bad arm parameters: the message names the field, the value and what was expected.
class ArmParamsError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The embedded nominal parameters (wam7w.pbtxt), parsed and validated on first use.
/// Thread-safe (function-local static).
const proto::ArmParams& wam7wParams();

/// The embedded file's text, as compiled in.
const char* wam7wParamsText();

/// Parse `text` (protobuf text format, strict: unknown fields are errors) and validate it.
/// `label` names the source in messages.
/// @throws ArmParamsError on a parse error ("label:line:col: ...") or a failed check.
proto::ArmParams parseArmParams(const std::string& text, const std::string& label);

/// Check a parameter message: schema version, exactly 7 joints with every field set and
/// finite, q_min < q_max, positive masses, limits and gains, a unit racket normal,
/// a unit base quaternion, rest posture inside the limits, 49 j2mp entries forming an
/// invertible matrix, 7 positive motor torque limits and 7 non-negative rotor inertias.
/// @throws ArmParamsError naming the first failed field.
void validateArmParams(const proto::ArmParams& params);

}  // namespace ttsim::arm
