#include "engine/recorder.h"

#include <zlib.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

namespace ttsim {
namespace {

void putU32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
std::uint32_t getU32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
std::uint32_t crc(const std::string& payload) {
  return static_cast<std::uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(payload.data()), static_cast<uInt>(payload.size())));
}

}  // namespace

std::string frameRecord(const proto::LogRecord& rec) {
  std::string payload;
  rec.SerializeToString(&payload);
  std::string out;
  putU32(out, kRecordMarker);
  std::uint64_t n = payload.size();
  do {
    unsigned char b = n & 0x7f;
    n >>= 7;
    if (n) b |= 0x80;
    out.push_back(static_cast<char>(b));
  } while (n);
  out += payload;
  putU32(out, crc(payload));
  return out;
}

LogWriter LogWriter::create(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error(path + ": cannot create log");
  if (std::fwrite(kLogMagic, 1, sizeof kLogMagic, f) != sizeof kLogMagic || std::fflush(f) != 0) {
    std::fclose(f);
    throw std::runtime_error(path + ": cannot write log");
  }
  return LogWriter(f, sizeof kLogMagic);
}

LogWriter LogWriter::resume(const std::string& path, std::uint64_t valid_bytes) {
  if (::truncate(path.c_str(), static_cast<off_t>(valid_bytes)) != 0) {
    throw std::runtime_error(path + ": cannot truncate log to " + std::to_string(valid_bytes) +
                             " bytes for resume");
  }
  std::FILE* f = std::fopen(path.c_str(), "ab");
  if (!f) throw std::runtime_error(path + ": cannot open log for appending");
  return LogWriter(f, valid_bytes);
}

LogWriter::LogWriter(LogWriter&& o) noexcept : f_(o.f_), size_(o.size_) { o.f_ = nullptr; }
LogWriter& LogWriter::operator=(LogWriter&& o) noexcept {
  if (this != &o) {
    if (f_) std::fclose(f_);
    f_ = o.f_;
    size_ = o.size_;
    o.f_ = nullptr;
  }
  return *this;
}
LogWriter::~LogWriter() {
  if (f_) std::fclose(f_);
}

void LogWriter::append(const proto::LogRecord& rec) {
  const std::string frame = frameRecord(rec);
  if (std::fwrite(frame.data(), 1, frame.size(), f_) != frame.size() || std::fflush(f_) != 0) {
    throw std::runtime_error("log write failed");
  }
  size_ += frame.size();
}

std::string LogReadResult::report() const {
  std::ostringstream os;
  os << records.size() << " records recovered";
  if (bad_magic) os << "; bad file header";
  if (corrupt_records) os << "; " << corrupt_records << " corrupt records skipped";
  if (truncated_tail) os << "; file ends inside a record";
  if (bytes_lost) os << "; " << bytes_lost << " bytes lost";
  return os.str();
}

LogReadResult readLogBytes(const std::string& bytes) {
  LogReadResult r;
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t n = bytes.size();
  std::size_t pos = 0;
  if (n < sizeof kLogMagic || std::memcmp(p, kLogMagic, sizeof kLogMagic) != 0) {
    r.bad_magic = true;
  } else {
    pos = sizeof kLogMagic;
  }
  r.valid_prefix_bytes = r.bad_magic ? 0 : pos;
  bool damaged = r.bad_magic;
  std::size_t lost_from = pos;  // start of the current unparsed stretch

  auto findMarker = [&](std::size_t from) {
    for (std::size_t i = from; i + 4 <= n; ++i) {
      if (getU32(p + i) == kRecordMarker) return i;
    }
    return n;
  };

  pos = findMarker(pos);
  if (pos == n && lost_from < n && !r.bad_magic) {
    r.truncated_tail = true;
  } else if (pos != lost_from) {
    damaged = true;
  }
  r.bytes_lost += pos - lost_from;
  while (pos < n) {
    // Frame: marker, varint length, payload, crc.
    std::size_t q = pos + 4;
    std::uint64_t len = 0;
    int shift = 0;
    bool ok_len = false;
    while (q < n && shift < 64) {
      const unsigned char b = p[q++];
      len |= static_cast<std::uint64_t>(b & 0x7f) << shift;
      if (!(b & 0x80)) {
        ok_len = true;
        break;
      }
      shift += 7;
    }
    const bool fits = ok_len && len <= n && q + len + 4 <= n;
    if (!fits) {
      // Either the file ends inside this record, or the length is garbage.
      const std::size_t next = findMarker(pos + 1);
      if (next == n) {
        r.truncated_tail = true;
        r.bytes_lost += n - pos;
        break;
      }
      ++r.corrupt_records;
      damaged = true;
      r.bytes_lost += next - pos;
      pos = next;
      continue;
    }
    const std::string payload(bytes.data() + q, len);
    const std::uint32_t want = getU32(p + q + len);
    proto::LogRecord rec;
    if (crc(payload) == want && rec.ParseFromString(payload)) {
      r.records.push_back(std::move(rec));
      pos = q + len + 4;
      if (!damaged) r.valid_prefix_bytes = pos;
      const std::size_t next = findMarker(pos);
      if (next == n && pos < n) {
        // No further record starts: the file ends inside one (a partial marker or frame).
        r.truncated_tail = true;
        r.bytes_lost += n - pos;
      } else if (next != pos) {
        damaged = true;
        r.bytes_lost += next - pos;
      }
      pos = next;
    } else {
      ++r.corrupt_records;
      damaged = true;
      const std::size_t next = findMarker(pos + 1);
      r.bytes_lost += next - pos;
      pos = next;
    }
  }
  return r;
}

LogReadResult readLog(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open log");
  std::ostringstream ss;
  ss << in.rdbuf();
  return readLogBytes(ss.str());
}

}  // namespace ttsim
