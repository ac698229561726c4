#include "hw_bridge/wire.h"

#include <zlib.h>

#include <cstring>
#include <stdexcept>

namespace ttsim::hwb {
namespace {

void putU32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
std::uint32_t getU32(const char* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(p[i])) << (8 * i);
  return v;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t n) {
  return static_cast<std::uint32_t>(
      ::crc32(0L, static_cast<const Bytef*>(data), static_cast<uInt>(n)));
}

std::string encodeDatagram(const Datagram& d) {
  std::string out;
  out.reserve(d.ByteSizeLong() + 8);
  putU32(out, kMagic);
  d.AppendToString(&out);
  putU32(out, crc32(out.data(), out.size()));
  return out;
}

const char* decodeStatusName(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kCorrupt: return "corrupt";
    case DecodeStatus::kBadVersion: return "bad version";
    case DecodeStatus::kBadType: return "bad type";
  }
  return "?";
}

DecodeStatus decodeDatagram(const std::string& bytes, Datagram& out) {
  if (bytes.size() < 8 || bytes.size() > kMaxDatagram) return DecodeStatus::kCorrupt;
  if (getU32(bytes.data()) != kMagic) return DecodeStatus::kCorrupt;
  const std::size_t body = bytes.size() - 4;
  if (getU32(bytes.data() + body) != crc32(bytes.data(), body)) return DecodeStatus::kCorrupt;
  if (!out.ParseFromArray(bytes.data() + 4, static_cast<int>(body - 4))) {
    return DecodeStatus::kCorrupt;
  }
  if (out.header().protocol_version() != kProtocolVersion) return DecodeStatus::kBadVersion;
  switch (out.header().type()) {
    case MSG_STATE:
      return out.has_state() ? DecodeStatus::kOk : DecodeStatus::kBadType;
    case MSG_CMD:
      return out.has_cmd() ? DecodeStatus::kOk : DecodeStatus::kBadType;
    case MSG_HEARTBEAT:
      return out.body_case() == Datagram::BODY_NOT_SET ? DecodeStatus::kOk : DecodeStatus::kBadType;
    default:
      return DecodeStatus::kBadType;
  }
}

void countDrop(DecodeStatus s, DropCounters& drops) {
  switch (s) {
    case DecodeStatus::kOk: break;
    case DecodeStatus::kCorrupt: drops.set_corrupt(drops.corrupt() + 1); break;
    case DecodeStatus::kBadVersion: drops.set_bad_version(drops.bad_version() + 1); break;
    case DecodeStatus::kBadType: drops.set_bad_type(drops.bad_type() + 1); break;
  }
}

std::string frameControl(const google::protobuf::MessageLite& m) {
  std::string out;
  const std::size_t n = m.ByteSizeLong();
  if (n > kMaxControl) throw std::runtime_error("hw_bridge: control message too large");
  putU32(out, static_cast<std::uint32_t>(n));
  m.AppendToString(&out);
  return out;
}

bool unframeControl(std::string& buffer, std::string& payload) {
  if (buffer.size() < 4) return false;
  const std::uint32_t n = getU32(buffer.data());
  if (n > kMaxControl) {
    throw std::runtime_error("hw_bridge: control frame of " + std::to_string(n) +
                             " bytes announced; at most " + std::to_string(kMaxControl));
  }
  if (buffer.size() < 4 + static_cast<std::size_t>(n)) return false;
  payload.assign(buffer, 4, n);
  buffer.erase(0, 4 + static_cast<std::size_t>(n));
  return true;
}

}  // namespace ttsim::hwb
