// The hw_bridge wire format (PROTOCOL.md "Framing"): every UDP datagram is
//
//   magic u32 LE 'TTHB' | ttsim.hwb.Datagram (protobuf) | CRC-32 u32 LE over the bytes before it
//
// and every TCP control message is `length u32 LE | ControlRequest or ControlReply`. The
// decoder classifies what it refuses (bad magic/CRC/parse, version, type) so the receiver can
// count each class; it never throws on bad bytes.
#pragma once

#include <cstdint>
#include <string>

#include "hw_bridge.pb.h"

namespace ttsim::hwb {

/// Header.protocol_version this code speaks; HELLO refuses any other.
inline constexpr std::uint32_t kProtocolVersion = 1;
/// 'TTHB' little-endian.
inline constexpr std::uint32_t kMagic = 0x42485454u;
/// Largest datagram either side sends or accepts (a STATE is ~600 bytes, a CMD ~1 kB).
inline constexpr std::size_t kMaxDatagram = 2048;
/// Largest control message.
inline constexpr std::size_t kMaxControl = 64 * 1024;

/// CRC-32 (IEEE 802.3, zlib's) of `n` bytes.
std::uint32_t crc32(const void* data, std::size_t n);

/// Frame a datagram: magic, its serialisation, CRC trailer.
std::string encodeDatagram(const Datagram& d);

enum class DecodeStatus : std::uint8_t {
  kOk,
  kCorrupt,     ///< too short or long, bad magic, bad CRC, or unparsable
  kBadVersion,  ///< parsed, but header.protocol_version != kProtocolVersion
  kBadType,     ///< the type does not match the body, or is not expected here
};
const char* decodeStatusName(DecodeStatus s);

/// Unframe `bytes` into `out`. kOk only for a datagram of this protocol version whose header
/// type matches its body (STATE with a state, CMD with a cmd, HEARTBEAT with none).
DecodeStatus decodeDatagram(const std::string& bytes, Datagram& out);

/// Count a refusal into the matching counter.
void countDrop(DecodeStatus s, DropCounters& drops);

/// Length-prefixed control framing.
std::string frameControl(const google::protobuf::MessageLite& m);
/// Take one complete frame's payload off the front of `buffer`; false if incomplete.
/// @throws std::runtime_error if the announced length exceeds kMaxControl.
bool unframeControl(std::string& buffer, std::string& payload);

}  // namespace ttsim::hwb
