// log.ttlog: length-delimited, checksummed protobuf records that survive a crash.
//
// File layout: the 8-byte magic "TTLOG\x01\n\0", then records. Each record is
//   u32 marker 0x52435454 ("TTCR" little-endian) | varint length | payload | u32 CRC-32
// where payload is a serialized proto::LogRecord and the CRC covers the payload. The
// marker lets the reader resynchronise after a corrupt stretch.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "log.pb.h"

namespace ttsim {

inline constexpr char kLogMagic[8] = {'T', 'T', 'L', 'O', 'G', '\x01', '\n', '\0'};
inline constexpr std::uint32_t kRecordMarker = 0x52435454u;
inline constexpr std::uint32_t kLogFormatVersion = 1;

/// Appends records; each append is flushed to the OS so a killed process loses at most the
/// record being written.
class LogWriter {
 public:
  /// Create (truncate) `path` and write the magic.
  /// @throws std::runtime_error if the file cannot be written.
  static LogWriter create(const std::string& path);
  /// Open an existing log for appending after truncating it to `valid_bytes` (resume).
  static LogWriter resume(const std::string& path, std::uint64_t valid_bytes);

  LogWriter(LogWriter&& o) noexcept;
  LogWriter& operator=(LogWriter&& o) noexcept;
  ~LogWriter();

  void append(const proto::LogRecord& rec);
  /// Bytes in the file after the last append.
  std::uint64_t size() const { return size_; }

 private:
  LogWriter(std::FILE* f, std::uint64_t size) : f_(f), size_(size) {}
  std::FILE* f_ = nullptr;
  std::uint64_t size_ = 0;
};

/// Encode one framed record (exposed for tests of the reader).
std::string frameRecord(const proto::LogRecord& rec);

/// What a read recovered and what it could not.
struct LogReadResult {
  std::vector<proto::LogRecord> records;
  std::uint64_t valid_prefix_bytes = 0;  ///< end of the last record before any damage
  std::uint64_t bytes_lost = 0;          ///< bytes skipped (corrupt or truncated)
  std::uint32_t corrupt_records = 0;     ///< framed records with a bad checksum or payload
  bool truncated_tail = false;           ///< the file ends inside a record
  bool bad_magic = false;
  std::string report() const;
};

/// Read every complete, intact record of a log; never throws on damaged content.
/// @throws std::runtime_error only if the file cannot be opened.
LogReadResult readLog(const std::string& path);
LogReadResult readLogBytes(const std::string& bytes);

}  // namespace ttsim
